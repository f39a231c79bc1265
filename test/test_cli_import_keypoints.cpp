// This file is part of sportpose. End-to-end tests of `sportpose import-keypoints`: hand-written detector files
// of each format (test/data/detections/, written from each format's documentation) imported into a scene of two
// players, the mapping to the 14 features, who gets which detection, and every kind of bad file.
#include <gtest/gtest.h>

#ifdef SPORTPOSE_HAVE_CLI

#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/sportpose/scene.hpp>

#include "cli_runner.hpp"

using namespace cv;
using namespace cv::sportpose;
using namespace sportpose_test;
using nlohmann::json;

namespace {

std::string data(const std::string& name) { return testDataDir() + "/detections/" + name; }

const ScenePlayerKeyframe* keyframeAt(const Scene& s, const std::string& id, int frame)
{
    for (const ScenePlayer& p : s.players)
        if (p.id == id)
            for (const ScenePlayerKeyframe& k : p.keyframes)
                if (k.frame == frame)
                    return &k;
    return nullptr;
}

// Runs an import into the two players' scene and reads the scene it wrote.
Scene import(const std::vector<std::string>& args, const std::string& dir, CliRun* run = nullptr)
{
    const std::string out = dir + "/imported.json";
    std::vector<std::string> a = {"import-keypoints"};
    a.insert(a.end(), args.begin(), args.end());
    a.insert(a.end(), {"-s", data("scene_two_players.json"), "-o", out});
    const CliRun r = runCli(a);
    if (run)
        *run = r;
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return readScene(out);
}

TEST(Sportpose_CliImportKeypoints, cocoResultsGoToTheNearestPlayerAndTheUsersMarksStay)
{
    const std::string dir = tempDir("import_coco");
    CliRun r;
    const Scene s = import({"--format", "coco", data("coco_results.json")}, dir, &r);
    ASSERT_EQ(s.players.size(), 2u);
    // Frame 1 lists p2's detection first: it still goes to p2, the one marked nearest it.
    const ScenePlayerKeyframe* p1 = keyframeAt(s, "p1", 1);
    const ScenePlayerKeyframe* p2 = keyframeAt(s, "p2", 2);
    ASSERT_TRUE(p1 && p2);
    EXPECT_TRUE(p1->proposed);
    EXPECT_EQ(p1->keypoints[FEATURE_PELVIS], Point2d(205, 250));  // the hips' midpoint
    EXPECT_EQ(p1->keypoints[FEATURE_HEAD], Point2d(205, 178));    // the ears' midpoint
    EXPECT_EQ(p1->keypoints[FEATURE_L_WRIST], Point2d(227, 250));
    EXPECT_FALSE(p1->marked[FEATURE_R_WRIST]) << "scored 0.1, under the default --min-score 0.3";
    EXPECT_EQ(p1->markedCount(), 13);
    EXPECT_EQ(p2->keypoints[FEATURE_PELVIS], Point2d(410, 250));
    EXPECT_EQ(p2->markedCount(), 14);
    // The user's marks stay as they were (p1 and p2 at frame 0, p2 at frame 1), proposed: false; p1's proposed
    // key-frame at frame 2 is replaced by the detection.
    const ScenePlayerKeyframe* user = keyframeAt(s, "p2", 1);
    ASSERT_TRUE(user);
    EXPECT_FALSE(user->proposed);
    EXPECT_EQ(user->keypoints[FEATURE_PELVIS], Point2d(416, 251));
    EXPECT_EQ(user->markedCount(), 4);
    EXPECT_TRUE(keyframeAt(s, "p1", 0)->contacts[FEATURE_L_ANKLE]);
    EXPECT_EQ(keyframeAt(s, "p1", 2)->keypoints[FEATURE_PELVIS], Point2d(210, 250));
    EXPECT_TRUE(keyframeAt(s, "p1", 2)->proposed);
    // A field this version does not read is written back as it was.
    const json written = json::parse(readFile(dir + "/imported.json"));
    EXPECT_EQ(written["camera"]["model"], "static");
    EXPECT_NE(r.out.find("p2: 1 proposed key-frame, 2 frames kept as marked"), std::string::npos) << r.out;
}

TEST(Sportpose_CliImportKeypoints, cocoTrackIdsHoldThroughACrossingAndImagesNameTheFrames)
{
    const std::string dir = tempDir("import_coco_tracks");
    CliRun r;
    const Scene s = import({"--format", "coco", data("coco_annotations.json"), "--json"}, dir, &r);
    // Track 7 starts on p1's marks and crosses p2 at frame 1 (both at x = 310): the id keeps it p1's.
    ASSERT_TRUE(keyframeAt(s, "p1", 2));
    EXPECT_EQ(keyframeAt(s, "p1", 2)->keypoints[FEATURE_PELVIS], Point2d(420, 250));
    EXPECT_EQ(keyframeAt(s, "p2", 2)->keypoints[FEATURE_PELVIS], Point2d(200, 250));
    // p2's track faces away from the camera: its left side is on the image's left.
    EXPECT_EQ(keyframeAt(s, "p2", 2)->keypoints[FEATURE_L_SHOULDER], Point2d(184, 200));
    const json summary = json::parse(r.out);
    EXPECT_EQ(summary["detections"], 6) << "the annotation of category 2 is no person";
    EXPECT_EQ(summary["tracks"], 2);
}

TEST(Sportpose_CliImportKeypoints, openPoseFolderGivesMidHipAsPelvisAndOneEarAsHead)
{
    const std::string dir = tempDir("import_openpose");
    const Scene s = import({"--format", "openpose", data("openpose")}, dir);
    const ScenePlayerKeyframe* k = keyframeAt(s, "p1", 2);
    ASSERT_TRUE(k);
    EXPECT_EQ(k->markedCount(), 14);
    EXPECT_EQ(k->keypoints[FEATURE_PELVIS], Point2d(210, 248)) << "MidHip, not the hips' midpoint (210, 250)";
    EXPECT_EQ(k->keypoints[FEATURE_HEAD], Point2d(202, 178)) << "the right ear alone: the left one is 0, 0, 0";
    EXPECT_EQ(k->keypoints[FEATURE_R_ANKLE], Point2d(198, 330));
    EXPECT_EQ(keyframeAt(s, "p2", 2)->keypoints[FEATURE_L_KNEE], Point2d(421, 290));
    // The files one by one are the same as their folder.
    const std::string out = dir + "/files.json";
    const CliRun r = runCli({"import-keypoints", "--format", "openpose",
                             data("openpose/clip_000000000000_keypoints.json"),
                             data("openpose/clip_000000000002_keypoints.json"), "-s",
                             data("scene_two_players.json"), "-o", out});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const Scene files = readScene(out);
    ASSERT_TRUE(keyframeAt(files, "p1", 2));
    EXPECT_EQ(keyframeAt(files, "p1", 2)->keypoints, k->keypoints);
    EXPECT_EQ(keyframeAt(files, "p1", 1), nullptr);
}

TEST(Sportpose_CliImportKeypoints, mediaPipeLandmarksAreScaledByTheImageSizeAndTimedByTheFps)
{
    const std::string dir = tempDir("import_mediapipe");
    const Scene s = import({"--format", "mediapipe", data("mediapipe_pose.json")}, dir);
    // timestamp_ms 100 at the scene's 10 fps is frame 1; x = (u + 0.5) / 640 gives u back.
    const ScenePlayerKeyframe* k = keyframeAt(s, "p1", 1);
    ASSERT_TRUE(k);
    EXPECT_NEAR(k->keypoints[FEATURE_L_KNEE].x, 216, 0.01);
    EXPECT_NEAR(k->keypoints[FEATURE_L_KNEE].y, 290, 0.01);
    EXPECT_NEAR(k->keypoints[FEATURE_HEAD].x, 205, 0.01);
    EXPECT_NEAR(k->keypoints[FEATURE_PELVIS].y, 250, 0.01);
    EXPECT_FALSE(k->marked[FEATURE_L_WRIST]) << "visibility 0.2";
    EXPECT_EQ(k->markedCount(), 13);
    // A stricter threshold leaves more unmarked; none at all marks the low one too.
    const Scene strict = import({"--format", "mediapipe", data("mediapipe_pose.json"), "--min-score", "0.96"}, dir);
    EXPECT_EQ(keyframeAt(strict, "p1", 1), nullptr) << "every landmark is scored 0.95: nothing left to import";
    const Scene all = import({"--format", "mediapipe", data("mediapipe_pose.json"), "--min-score", "0"}, dir);
    EXPECT_EQ(keyframeAt(all, "p1", 1)->markedCount(), 14);
}

TEST(Sportpose_CliImportKeypoints, theThreeFormatsMapOnePersonToTheSameFeatures)
{
    const std::string dir = tempDir("import_same");
    const Scene coco = import({"--format", "coco", data("coco_results.json"), "--min-score", "0"}, dir);
    const Scene openpose = import({"--format", "openpose", data("openpose")}, dir);
    const Scene mediapipe = import({"--format", "mediapipe", data("mediapipe_pose.json"), "--min-score", "0"}, dir);
    const ScenePlayerKeyframe *a = keyframeAt(coco, "p1", 1), *b = keyframeAt(openpose, "p1", 1),
                              *c = keyframeAt(mediapipe, "p1", 1);
    ASSERT_TRUE(a && b && c);
    for (int f = 0; f < FEATURE_COUNT; ++f)
    {
        ASSERT_TRUE(a->marked[f] && b->marked[f] && c->marked[f]) << posingFeatureName(f);
        EXPECT_LT(norm(a->keypoints[f] - c->keypoints[f]), 0.01) << posingFeatureName(f);
        if (f != FEATURE_PELVIS)  // OpenPose's MidHip is its own point
        {
            EXPECT_EQ(a->keypoints[f], b->keypoints[f]) << posingFeatureName(f);
        }
    }
}

TEST(Sportpose_CliImportKeypoints, playerOptionTakesOnePlayerOrAddsANewOne)
{
    const std::string dir = tempDir("import_player");
    const Scene only = import({"--format", "coco", data("coco_results.json"), "--player", "p2"}, dir);
    EXPECT_TRUE(keyframeAt(only, "p2", 2));
    EXPECT_EQ(keyframeAt(only, "p1", 1), nullptr);
    // One person in the files: a player not in the scene is added with it.
    const std::string one = dir + "/one.json";
    std::vector<double> nose_only(51, 0.0);
    nose_only[0] = 300, nose_only[1] = 200, nose_only[2] = 1;
    writeFile(one, R"([{"image_id": 3, "keypoints": )" + json(nose_only).dump() + "}]");
    const Scene added = import({"--format", "coco", one, "--player", "p3", "--min-score", "0.5"}, dir);
    const ScenePlayerKeyframe* k = keyframeAt(added, "p3", 3);
    ASSERT_TRUE(k);
    EXPECT_EQ(k->keypoints[FEATURE_HEAD], Point2d(300, 200)) << "the nose alone";
    EXPECT_EQ(k->markedCount(), 1);
    // Two people and no marks to tell them apart: refused.
    const CliRun r = runCli({"import-keypoints", "--format", "coco", data("coco_results.json"), "--player", "p3",
                             "-s", data("scene_two_players.json"), "-o", dir + "/refused.json"});
    expectOneErrorLine(r, 2, "two tracks for a new player");
    EXPECT_NE(r.err.find("p3"), std::string::npos) << r.err;
    EXPECT_FALSE(exists(dir + "/refused.json"));
}

TEST(Sportpose_CliImportKeypoints, framesAreOffsetAndThoseOutsideTheFrameRangeLeftOut)
{
    const std::string dir = tempDir("import_offset");
    CliRun r;
    // With --frame-offset 8 the detections are on frames 8..10, too far from the marks at frame 0 to be told
    // apart: no track is given to anyone. With the marks at frame 7 and --frame-offset 9 they are on frames
    // 9..11, of which 11 is past the scene's frame_range [0, 10].
    Scene s = import({"--format", "coco", data("coco_results.json"), "--frame-offset", "8", "--json"}, dir, &r);
    EXPECT_EQ(keyframeAt(s, "p1", 8), nullptr);
    const std::string scene = dir + "/near.json";
    json j = json::parse(readFile(data("scene_two_players.json")));
    j["players"][0]["keyframes"][0]["frame"] = 7;
    j["players"][1]["keyframes"][0]["frame"] = 7;
    j["players"][1]["keyframes"].erase(1);
    writeFile(scene, j.dump());
    const CliRun near = runCli({"import-keypoints", "--format", "coco", data("coco_results.json"), "--frame-offset",
                                "9", "-s", scene, "-o", dir + "/offset.json", "--json"});
    ASSERT_EQ(near.exit_code, 0) << near.err;
    s = readScene(dir + "/offset.json");
    EXPECT_TRUE(keyframeAt(s, "p1", 9));
    EXPECT_TRUE(keyframeAt(s, "p1", 10));
    EXPECT_EQ(keyframeAt(s, "p1", 11), nullptr);
    EXPECT_EQ(json::parse(near.out)["players"][0]["outside"], 1);
}

// A file that is not what its format says: exit 2, one error line that names the file and the field, nothing
// written.
struct BadFile
{
    std::string format, name, text, says;
};

TEST(Sportpose_CliImportKeypoints, everyBadFileExitsTwoNamingTheFileAndTheFieldAndWritesNothing)
{
    const std::string dir = tempDir("import_bad");
    const std::string k51 = json(std::vector<double>(51, 1.0)).dump();
    const std::string k75 = json(std::vector<double>(75, 1.0)).dump();
    auto landmarks = [](bool first_without_x) {
        std::string l = "[";
        for (int i = 0; i < 33; ++i)
            l += std::string(i ? ", " : "") + (i == 0 && first_without_x ? R"({"y": 0.5})" : R"({"x": 0.5, "y": 0.5})");
        return l + "]";
    };
    const std::vector<BadFile> bad = {
        {"coco", "syntax.json", "[{\"image_id\": 0,", "not JSON"},
        {"coco", "nan.json", "[{\"image_id\": 0, \"keypoints\": [NaN]}]", "not JSON"},
        {"coco", "root.json", "\"results\"", "top level: expected a list of results"},
        {"coco", "object.json", "{\"results\": []}", "top level: expected a list of results"},
        {"coco", "entry.json", "[3]", "[0]: must be an object"},
        {"coco", "no_keypoints.json", "[{\"image_id\": 0}]", "[0].keypoints: is required"},
        {"coco", "short.json", "[{\"image_id\": 0, \"keypoints\": [1, 2, 3]}]", "[0].keypoints: must hold 51 numbers"},
        {"coco", "string.json", "[{\"image_id\": 0, \"keypoints\": [\"1\"" + k51.substr(4) + "}]",
         "[0].keypoints[0]: must be a number"},
        {"coco", "no_image.json", "[{\"keypoints\": " + k51 + "}]", "[0].image_id: is required"},
        {"coco", "fraction.json", "[{\"image_id\": 1.5, \"keypoints\": " + k51 + "}]", "[0].image_id: must be a whole"},
        {"coco", "name.json", "[{\"image_id\": \"left.png\", \"keypoints\": " + k51 + "}]",
         "[0].image_id: \"left.png\" is neither a frame number"},
        {"coco", "images.json", "{\"images\": [{\"id\": 1, \"file_name\": \"a.png\"}], \"annotations\": []}",
         "images[0].file_name: \"a.png\" does not end in a frame number"},
        {"coco", "unknown_image.json",
         "{\"images\": [{\"id\": 1, \"file_name\": \"a_1.png\"}], \"annotations\": [{\"image_id\": 2, \"keypoints\": " +
             k51 + "}]}",
         "annotations[0].image_id: image id 2 is not in \"images\""},
        {"coco", "twice.json",
         "[{\"image_id\": 0, \"track_id\": 4, \"keypoints\": " + k51 + "}, {\"image_id\": 0, \"track_id\": 4, "
         "\"keypoints\": " + k51 + "}]",
         "[1]: track 4 is also found at"},
        {"openpose", "nodigits_keypoints.json", "{\"people\": []}", "the file name does not end in a frame number"},
        {"openpose", "a_0_keypoints.json", "{\"people\": 3}", "people: must be an array"},
        {"openpose", "b_0_keypoints.json", "{\"version\": 1.3}", "people: is required"},
        {"openpose", "c_0_keypoints.json", "{\"people\": [{\"pose_keypoints_2d\": " +
                                                json(std::vector<double>(54, 1.0)).dump() + "}]}",
         "people[0].pose_keypoints_2d: holds 54 numbers, the 18 points of OpenPose's COCO model"},
        {"openpose", "d_0_keypoints.json", "{\"people\": [{\"pose_keypoints_2d\": [1, 2]}]}",
         "people[0].pose_keypoints_2d: must hold 75 numbers"},
        {"openpose", "e_0_keypoints.json", "{\"people\": [{\"person_id\": [\"x\", 1], \"pose_keypoints_2d\": " + k75 +
                                                "}], \"extra\": 1}",
         ""},  // a string id is an id: not an error (checked below: this one must pass)
        {"mediapipe", "few.json", "{\"frame\": 0, \"pose_landmarks\": [[{\"x\": 0.5, \"y\": 0.5}]]}",
         "pose_landmarks[0]: must hold the 33 landmarks"},
        {"mediapipe", "no_x.json", "{\"frame\": 0, \"landmarks\": " + landmarks(true) + "}",
         "landmarks[0].x: is required"},
        {"mediapipe", "no_frame.json", "{\"landmarks\": " + landmarks(false) + "}",
         "top level: no \"frame\" or \"timestamp_ms\""},
        {"mediapipe", "no_pose_7.json", "{\"frame\": 7}", "has neither \"pose_landmarks\""},
        {"mediapipe", "negative.json", "[{\"timestamp_ms\": -5, \"landmarks\": " + landmarks(false) + "}]",
         "[0].timestamp_ms: must be >= 0"},
        {"mediapipe", "frames.json", "{\"frames\": {}}", "frames: must be an array"},
    };
    for (const BadFile& b : bad)
    {
        const std::string path = dir + "/" + b.name, out = dir + "/out_" + b.name;
        writeFile(path, b.text);
        const CliRun r = runCli({"import-keypoints", "--format", b.format, path, "-s", data("scene_two_players.json"),
                                 "-o", out});
        if (b.says.empty())
        {
            EXPECT_EQ(r.exit_code, 0) << b.name << ": " << r.err;
            continue;
        }
        expectOneErrorLine(r, 2, b.name);
        EXPECT_NE(r.err.find(path), std::string::npos) << b.name << ": " << r.err;
        EXPECT_NE(r.err.find(b.says), std::string::npos) << b.name << ": " << r.err;
        EXPECT_FALSE(exists(out)) << b.name;
    }
    // A good file beside a bad one writes nothing either; a negative frame after --frame-offset is refused.
    const std::string out = dir + "/mixed.json";
    CliRun r = runCli({"import-keypoints", "--format", "coco", data("coco_results.json"), dir + "/short.json", "-s",
                       data("scene_two_players.json"), "-o", out});
    expectOneErrorLine(r, 2, "good and bad");
    EXPECT_FALSE(exists(out));
    r = runCli({"import-keypoints", "--format", "coco", data("coco_results.json"), "--frame-offset", "-1", "-s",
                data("scene_two_players.json"), "-o", out});
    expectOneErrorLine(r, 2, "offset");
    EXPECT_NE(r.err.find("[0].image_id: frame 0 with --frame-offset -1 is before frame 0"), std::string::npos) << r.err;
    EXPECT_FALSE(exists(out));
}

TEST(Sportpose_CliImportKeypoints, badUsageExitsTwo)
{
    const std::string dir = tempDir("import_usage");
    const std::string scene = data("scene_two_players.json"), coco = data("coco_results.json");
    const std::vector<std::vector<std::string>> cases = {
        {"import-keypoints", coco, "-s", scene, "-o", dir + "/a.json"},                         // no --format
        {"import-keypoints", "--format", "alphapose", coco, "-s", scene, "-o", dir + "/a.json"},
        {"import-keypoints", "--format", "coco", "-s", scene, "-o", dir + "/a.json"},           // no file
        {"import-keypoints", "--format", "coco", coco, "-o", dir + "/a.json"},                  // no scene
        {"import-keypoints", "--format", "coco", coco, "-s", scene},                            // no output
        {"import-keypoints", "--format", "coco", coco, "-s", scene, "-o", dir + "/a.yml"},      // writes JSON
        {"import-keypoints", "--format", "coco", coco, "-s", scene, "-o", dir + "/no/a.json"},  // no folder
        {"import-keypoints", "--format", "coco", coco, "-s", dir + "/none.json", "-o", dir + "/a.json"},
        {"import-keypoints", "--format", "coco", dir + "/none.json", "-s", scene, "-o", dir + "/a.json"},
        {"import-keypoints", "--format", "openpose", dir, "-s", scene, "-o", dir + "/a.json"},  // empty folder
        {"import-keypoints", "--format", "coco", coco, "-s", scene, "-o", dir + "/a.json", "--min-score", "-1"},
        {"import-keypoints", "--format", "coco", coco, "-s", scene, "-o", dir + "/a.json", "--frame-offset", "0.5"},
        {"import-keypoints", "--format", "coco", coco, "-s", scene, "-o", dir + "/a.json", "--bogus"},
    };
    for (const auto& c : cases)
    {
        const CliRun r = runCli(c);
        std::string line;
        for (const std::string& w : c)
            line += w + " ";
        expectOneErrorLine(r, 2, line);
    }
    const CliRun help = runCli({"import-keypoints", "--help"});
    EXPECT_EQ(help.exit_code, 0);
    EXPECT_NE(help.out.find("--min-score"), std::string::npos);
    EXPECT_NE(runCli({"--help"}).out.find("import-keypoints"), std::string::npos);
}

}  // namespace

#endif
