// This file is part of sportpose. Tests of the scene file reader (doc/formats.md).
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/sportpose/floor_calibrator.hpp>
#include <opencv2/sportpose/scene.hpp>

using namespace cv;
using namespace cv::sportpose;
using nlohmann::json;

namespace {

// A scene like the example of doc/formats.md (the scene file).
json contractExample()
{
    return json::parse(R"({
      "format": "sportpose-scene", "version": 1,
      "image_size": [1920, 1080], "fps": 25,
      "video": "clip.mp4",
      "frame_range": [0, 250],
      "camera": {"intrinsics": "fixed", "principal_point": [960, 540], "focal": 2100.0,
                 "keyframes": [{"frame": 0, "fx": 2100, "fy": 2100, "cx": 960, "cy": 540,
                                "rvec": [1.9, 0.1, -0.2], "tvec": [-3.0, 1.2, 25.0]}]},
      "floor": {"rectangle": [40.0, 20.0],
                "keyframes": [{"frame": 0, "corners": [[312,880],[1610,870],[1350,420],[560,425]]}]},
      "players": [{"id": "p1", "stature": 1.80,
                   "keyframes": [{"frame": 0,
                                  "keypoints": {"pelvis": [960, 600], "head": [958, 470], "l_wrist": [1001, 610],
                                                "l_elbow": [990, 560], "r_knee": [950, 700]},
                                  "depth_hints": {"l_elbow": 1, "r_knee": -1},
                                  "contacts": ["l_ankle", "r_ankle"]}]}],
      "balls": [{"id": "ball", "keyframes": [{"frame": 0, "image": [1200, 500], "ground": [1190, 640]}]}]
    })");
}

Scene parse(const json& j)
{
    return parseScene(j.dump(), false, "scene.json");
}

// The message of the exception thrown when parsing `j`, or "" when it parses.
std::string errorOf(const json& j)
{
    try
    {
        parse(j);
    }
    catch (const cv::Exception& e)
    {
        return e.err;
    }
    return "";
}

void expectError(const json& j, const std::string& field, const std::string& problem)
{
    const std::string err = errorOf(j);
    ASSERT_FALSE(err.empty()) << "accepted: " << j.dump();
    EXPECT_NE(err.find("scene.json"), std::string::npos) << err;
    EXPECT_NE(err.find(field), std::string::npos) << "field '" << field << "' not named in: " << err;
    EXPECT_NE(err.find(problem), std::string::npos) << "problem '" << problem << "' not in: " << err;
}

}  // namespace

TEST(Sportpose_Scene, readsTheContractExample)
{
    const Scene s = parse(contractExample());
    EXPECT_EQ(s.image_size, Size(1920, 1080));
    EXPECT_EQ(s.fps, 25);
    EXPECT_EQ(s.video, "clip.mp4");
    EXPECT_EQ(s.frame_range, Vec2i(0, 250));
    EXPECT_EQ(s.intrinsics, Scene::INTRINSICS_FIXED);
    EXPECT_TRUE(s.has_principal_point);
    EXPECT_EQ(s.focal, 2100.0);
    ASSERT_EQ(s.camera_keyframes.size(), 1u);
    EXPECT_EQ(s.camera_keyframes[0].camera.tvec, Vec3d(-3.0, 1.2, 25.0));
    EXPECT_EQ(s.rectangle, Size2d(40, 20));
    ASSERT_EQ(s.floor_keyframes.size(), 1u);
    EXPECT_EQ(s.floor_keyframes[0].corners[2], Point2d(1350, 420));
    ASSERT_EQ(s.players.size(), 1u);
    const ScenePlayerKeyframe& k = s.players[0].keyframes.at(0);
    EXPECT_EQ(k.markedCount(), 5);
    EXPECT_TRUE(k.marked[FEATURE_L_WRIST]);
    EXPECT_FALSE(k.marked[FEATURE_R_WRIST]);
    EXPECT_EQ(k.keypoints[FEATURE_HEAD], Point2d(958, 470));
    EXPECT_EQ(k.depth_hints[FEATURE_L_ELBOW], 1);
    EXPECT_EQ(k.depth_hints[FEATURE_R_KNEE], -1);
    EXPECT_EQ(k.depth_hints[FEATURE_L_WRIST], 0);
    EXPECT_TRUE(k.contacts[FEATURE_L_ANKLE] && k.contacts[FEATURE_R_ANKLE]);
    EXPECT_FALSE(k.isSameDepth(FEATURE_L_WRIST));  // the example has none
    ASSERT_EQ(s.balls.size(), 1u);
    EXPECT_TRUE(s.balls[0].keyframes[0].has_ground);
    EXPECT_EQ(s.balls[0].keyframes[0].ground, Point2d(1190, 640));
}

TEST(Sportpose_Scene, defaultsAndSorting)
{
    json j = contractExample();
    j.erase("frame_range");
    j.erase("fps");
    j.erase("camera");
    j["players"][0]["keyframes"].push_back({{"frame", 40}, {"keypoints", {{"pelvis", {900, 600}}}}});
    j["players"][0]["keyframes"].push_back({{"frame", 12}, {"keypoints", {{"pelvis", {930, 600}}}}});
    j["balls"][0]["keyframes"].push_back({{"frame", 7}, {"image", {1000, 900}}});
    j["unknown_field"] = {{"anything", 1}};  // ignored
    const Scene s = parse(j);
    EXPECT_EQ(s.fps, 25.0);
    EXPECT_EQ(s.frame_range, Vec2i(0, 40));  // first to last key-frame of any track
    ASSERT_EQ(s.players[0].keyframes.size(), 3u);
    EXPECT_EQ(s.players[0].keyframes[1].frame, 12);
    EXPECT_FALSE(s.balls[0].keyframes[1].has_ground);
    EXPECT_EQ(s.intrinsics, Scene::INTRINSICS_FIXED);
    EXPECT_EQ(s.interpolation, Scene::INTERPOLATION_LINEAR);
    EXPECT_FALSE(s.has_principal_point);
    // Key-frames of every track, each frame once, sorted: floor 0, player 0/12/40, ball 0/7.
    EXPECT_EQ(sceneKeyframeFrames(s), (std::vector<int>{0, 7, 12, 40}));
}

TEST(Sportpose_Scene, readsTheInterpolationMode)
{
    json j = contractExample();
    j["interpolation"] = "smooth";
    EXPECT_EQ(parse(j).interpolation, Scene::INTERPOLATION_SMOOTH);
    j["interpolation"] = "linear";
    EXPECT_EQ(parse(j).interpolation, Scene::INTERPOLATION_LINEAR);
    j["interpolation"] = "cubic";
    expectError(j, "interpolation", "smooth");
    j["interpolation"] = 1;
    expectError(j, "interpolation", "");
}

TEST(Sportpose_Scene, aFloorMarkedOnSeveralKeyframesIsABroadcastCameraOnItsHead)
{
    json j = contractExample();
    Scene s = parse(j);
    EXPECT_EQ(s.camera_model, Scene::CAMERA_MODEL_DEFAULT);
    EXPECT_EQ(sceneCameraModel(s), Scene::CAMERA_MODEL_INDEPENDENT);  // one floor key-frame: nothing to tie
    j["floor"]["keyframes"].push_back({{"frame", 10}, {"corners", j["floor"]["keyframes"][0]["corners"]}});
    s = parse(j);
    EXPECT_EQ(s.camera_model, Scene::CAMERA_MODEL_DEFAULT);
    EXPECT_EQ(sceneCameraModel(s), CAMERA_MODEL_PTZ);
    for (const auto& [name, model] : {std::pair<std::string, int>{"independent", Scene::CAMERA_MODEL_INDEPENDENT},
                                      {"static", CAMERA_MODEL_STATIC}, {"free", CAMERA_MODEL_FREE},
                                      {"ptz", CAMERA_MODEL_PTZ}})
    {
        j["camera"]["model"] = name;
        s = parse(j);
        EXPECT_EQ(s.camera_model, model) << name;
        EXPECT_EQ(sceneCameraModel(s), model) << name;
    }
    j["camera"]["model"] = "tripod";
    expectError(j, "camera.model", "\"independent\"");
}

TEST(Sportpose_Scene, readsWhetherAKeyframeWasProposedByATool)
{
    json j = contractExample();
    EXPECT_FALSE(parse(j).players[0].keyframes[0].proposed);  // marks are the user's unless said otherwise
    j["players"][0]["keyframes"][0]["proposed"] = true;
    EXPECT_TRUE(parse(j).players[0].keyframes[0].proposed);
    j["players"][0]["keyframes"][0]["proposed"] = false;
    EXPECT_FALSE(parse(j).players[0].keyframes[0].proposed);
    j["players"][0]["keyframes"][0]["proposed"] = 1;
    expectError(j, "players[0].keyframes[0].proposed", "true or false");
}

TEST(Sportpose_Scene, yamlReadsLikeJson)
{
    const std::string yaml =
        "format: sportpose-scene\n"
        "image_size: [1920, 1080]\n"
        "camera:\n  intrinsics: per_keyframe\n"
        "floor:\n  rectangle: [40.0, 20.0]\n"
        "  keyframes:\n    - { frame: 3, corners: [[312, 880], [1610, 870], [1350, 420], [560, 425]] }\n"
        "players:\n  - id: p1\n    keyframes:\n"
        "      - frame: 3\n        keypoints: { pelvis: [960, 600], l_elbow: [990, 560], r_knee: [950, 700] }\n"
        "        depth_hints: { l_elbow: -1 }\n        contacts: [r_ankle]\n        same_depth: [r_knee]\n";
    const Scene s = parseScene(yaml, true, "scene.yml");
    EXPECT_EQ(s.intrinsics, Scene::INTRINSICS_PER_KEYFRAME);
    EXPECT_EQ(s.frame_range, Vec2i(3, 3));
    ASSERT_EQ(s.players.size(), 1u);
    EXPECT_EQ(s.players[0].keyframes[0].depth_hints[FEATURE_L_ELBOW], -1);
    EXPECT_TRUE(s.players[0].keyframes[0].contacts[FEATURE_R_ANKLE]);
    EXPECT_TRUE(s.players[0].keyframes[0].isSameDepth(FEATURE_R_KNEE));
    EXPECT_FALSE(s.players[0].keyframes[0].isSameDepth(FEATURE_L_ELBOW));
    EXPECT_EQ(s.floor_keyframes[0].corners[1], Point2d(1610, 870));
}

TEST(Sportpose_Scene, readsFilesByExtension)
{
    const std::string path = "sportpose_test_scene.json";
    {
        std::ofstream(path) << contractExample().dump(2);
    }
    EXPECT_EQ(readScene(path).players.size(), 1u);
    std::remove(path.c_str());
    try
    {
        readScene("no/such/scene.json");
        FAIL() << "a missing file was read";
    }
    catch (const cv::Exception& e)
    {
        EXPECT_NE(e.err.find("no/such/scene.json"), std::string::npos) << e.err;
    }
}

TEST(Sportpose_Scene, rejectsSyntaxErrors)
{
    try
    {
        parseScene("{\"image_size\": [1920, 1080],, }", false, "broken.json");
        FAIL();
    }
    catch (const cv::Exception& e)
    {
        EXPECT_NE(e.err.find("broken.json"), std::string::npos);
        EXPECT_NE(e.err.find("line 1"), std::string::npos) << e.err;
    }
    EXPECT_THROW(parseScene("", false, "empty.json"), cv::Exception);
    EXPECT_THROW(parseScene("[1, 2, 3]", false, "array.json"), cv::Exception);
    EXPECT_THROW(parseScene(std::string(10000, '[') + std::string(10000, ']'), false, "deep.json"), cv::Exception);
    EXPECT_THROW(parseScene("image_size: [1920, 1080\nplayers: {", true, "broken.yml"), cv::Exception);
}

TEST(Sportpose_Scene, rejectsBadImageSizeAndHeader)
{
    json j = contractExample();
    j.erase("image_size");
    expectError(j, "image_size", "is required");
    j["image_size"] = {-1920, 1080};
    expectError(j, "image_size", "positive whole numbers");
    j["image_size"] = {1920.5, 1080};
    expectError(j, "image_size", "positive whole numbers");
    j["image_size"] = {1920};
    expectError(j, "image_size", "must hold 2 numbers");
    j = contractExample();
    j["format"] = "sportpose-recon";
    expectError(j, "format", "sportpose-scene");
    j = contractExample();
    j["version"] = 2;
    expectError(j, "version", "newer");
    j = contractExample();
    j["fps"] = 0;
    expectError(j, "fps", "positive");
}

TEST(Sportpose_Scene, rejectsBadFloor)
{
    json j = contractExample();
    j["floor"]["rectangle"] = {40.0, 0.0};
    expectError(j, "floor.rectangle", "positive");
    j = contractExample();
    j["floor"]["keyframes"][0]["corners"].erase(3);
    expectError(j, "floor.keyframes[0].corners", "4 corners");
    j = contractExample();
    j["floor"]["keyframes"][0]["corners"][1][0] = "1610";
    expectError(j, "floor.keyframes[0].corners[1][0]", "must be a number, not string");
    j = contractExample();
    j["floor"]["keyframes"][0]["corners"][2][1] = 1e300;
    expectError(j, "floor.keyframes[0].corners[2]", "far outside");
    j = contractExample();
    j["floor"]["keyframes"].push_back(j["floor"]["keyframes"][0]);
    expectError(j, "floor.keyframes[1].frame", "given twice");
    j = contractExample();
    j["floor"]["keyframes"][0]["frame"] = -3;
    expectError(j, "floor.keyframes[0].frame", "between");
    j = contractExample();
    j["floor"]["keyframes"][0]["frame"] = 2.5;
    expectError(j, "floor.keyframes[0].frame", "whole number");
}

TEST(Sportpose_Scene, rejectsNonFiniteNumbers)
{
    // JSON has no NaN: a NaN written by a careless exporter is a syntax error; YAML's .nan is a number.
    const std::string text = contractExample().dump();
    std::string with_nan = text;
    with_nan.replace(with_nan.find("2100.0"), 6, "NaN");
    EXPECT_THROW(parseScene(with_nan, false, "nan.json"), cv::Exception);
    const std::string yaml =
        "image_size: [1920, 1080]\nfloor:\n  rectangle: [.nan, 20]\n"
        "  keyframes:\n    - { frame: 0, corners: [[312, 880], [1610, 870], [1350, 420], [560, 425]] }\n"
        "balls:\n  - { id: b, keyframes: [ { frame: 0, image: [1, 2] } ] }\n";
    try
    {
        parseScene(yaml, true, "nan.yml");
        FAIL();
    }
    catch (const cv::Exception& e)
    {
        EXPECT_NE(e.err.find("floor.rectangle[0]"), std::string::npos) << e.err;
        EXPECT_NE(e.err.find("finite"), std::string::npos) << e.err;
    }
}

TEST(Sportpose_Scene, rejectsBadPlayers)
{
    json j = contractExample();
    j["players"][0]["keyframes"][0]["keypoints"]["l_wirst"] = {1000, 600};
    expectError(j, "players[0].keyframes[0].keypoints.l_wirst", "unknown key-point name \"l_wirst\"");
    j = contractExample();
    j["players"][0]["keyframes"][0]["depth_hints"]["l_elbow"] = 2;
    expectError(j, "players[0].keyframes[0].depth_hints.l_elbow", "+1");
    j = contractExample();
    j["players"][0]["keyframes"][0]["depth_hints"]["head"] = 1;
    expectError(j, "depth_hints.head", "no parent");
    j = contractExample();
    j["players"][0]["keyframes"][0]["depth_hints"]["r_wrist"] = 1;
    expectError(j, "depth_hints.r_wrist", "not marked");
    j = contractExample();
    j["players"][0]["keyframes"][0]["contacts"] = {"l_ankle", "l_toe"};
    expectError(j, "contacts[1]", "unknown key-point name");
    j = contractExample();
    j["players"][0]["keyframes"][0]["same_depth"] = {"l_wirst"};
    expectError(j, "same_depth[0]", "unknown key-point name");
    j = contractExample();
    j["players"][0]["keyframes"][0]["same_depth"] = {"l_wrist", "head"};
    expectError(j, "same_depth[1]", "no parent");
    j = contractExample();
    j["players"][0]["keyframes"][0]["same_depth"] = {"r_wrist"};
    expectError(j, "same_depth[0]", "not marked");
    j = contractExample();
    j["players"][0]["keyframes"][0]["same_depth"] = {"l_elbow"};
    expectError(j, "same_depth[0]", "depth hint too");
    j = contractExample();
    j["players"][0]["keyframes"][0]["same_depth"] = {"l_wrist", "l_wrist"};
    expectError(j, "same_depth[1]", "twice");
    j = contractExample();
    j["players"][0]["keyframes"].push_back(j["players"][0]["keyframes"][0]);
    expectError(j, "players[0].keyframes[1].frame", "given twice");
    j = contractExample();
    j["players"].push_back(j["players"][0]);
    expectError(j, "players[1].id", "used twice");
    j = contractExample();
    j["players"][0]["keyframes"][0]["keypoints"] = json::object();
    expectError(j, "players[0].keyframes[0].keypoints", "no key-point");
    j = contractExample();
    j["players"][0]["stature"] = 18.0;
    expectError(j, "players[0].stature", "not a human stature");
    j = contractExample();
    j["players"][0]["keyframes"] = json::array();
    expectError(j, "players[0].keyframes", "no key-frames");
}

TEST(Sportpose_Scene, rejectsBadCamerasAndBalls)
{
    json j = contractExample();
    j["camera"]["intrinsics"] = "zoom";
    expectError(j, "camera.intrinsics", "per_keyframe");
    j = contractExample();
    j["camera"]["keyframes"][0]["fx"] = 0;
    expectError(j, "camera.keyframes[0].fx", "positive");
    j = contractExample();
    j["camera"]["keyframes"][0]["rvec"] = {1, 2};
    expectError(j, "camera.keyframes[0].rvec", "3 numbers");
    j = contractExample();
    j["balls"][0]["keyframes"][0].erase("image");
    expectError(j, "balls[0].keyframes[0].image", "is required");
}

TEST(Sportpose_Scene, rejectsNothingToSolve)
{
    json j = contractExample();
    j.erase("players");
    j.erase("balls");
    expectError(j, "top level", "nothing to solve");
    j = contractExample();
    j.erase("floor");
    j.erase("camera");
    expectError(j, "top level", "no camera source");
    j = contractExample();
    j["frame_range"] = {10, 5};
    expectError(j, "frame_range", "after last");
}

TEST(Sportpose_Scene, depthHintParentsFollowTheContract)
{
    EXPECT_EQ(depthHintParent(FEATURE_L_ELBOW), FEATURE_L_SHOULDER);
    EXPECT_EQ(depthHintParent(FEATURE_R_WRIST), FEATURE_R_ELBOW);
    EXPECT_EQ(depthHintParent(FEATURE_L_KNEE), FEATURE_L_HIP);
    EXPECT_EQ(depthHintParent(FEATURE_R_ANKLE), FEATURE_R_KNEE);
    EXPECT_EQ(depthHintParent(FEATURE_PELVIS), -1);
    EXPECT_EQ(depthHintParent(FEATURE_L_SHOULDER), -1);
}
