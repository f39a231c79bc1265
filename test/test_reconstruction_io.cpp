// This file is part of sportpose. Tests of the reconstruction file (doc/formats.md): the writer's JSON, the
// reader's exact round trip, atomic writes and the reader's errors on malformed files.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <dirent.h>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <sys/stat.h>

#include <nlohmann/json.hpp>
#include <opencv2/sportpose/reconstruction_io.hpp>

#include "test_files.hpp"

using namespace cv;
using namespace cv::sportpose;
using nlohmann::json;
using namespace sportpose_test;

namespace {

void writeText(const std::string& path, const std::string& text)
{
    std::ofstream(path, std::ios::binary) << text;
}

Vec4d randomQuaternion(std::mt19937& rng)
{
    std::normal_distribution<double> n;
    Vec4d q(n(rng), n(rng), n(rng), n(rng));
    return q / norm(q);
}

Vec3d randomPoint(std::mt19937& rng)
{
    std::uniform_real_distribution<double> u(-20, 20);
    return Vec3d(u(rng), u(rng), u(rng));
}

// Every field filled with awkward numbers (no round values), one non-key-frame player frame, failures everywhere.
Reconstruction makeReconstruction(std::mt19937& rng)
{
    std::uniform_real_distribution<double> u(0, 1);
    Reconstruction r;
    r.image_size = Size(1920, 1080);
    r.fps = 29.97;
    r.frame_range = Vec2i(3, 40);
    r.world_corners = {Vec3d(0, 0, 0), Vec3d(40, 0, 0), Vec3d(40, -20, 0), Vec3d(0, -20, 0)};
    for (int f : {3, 17})
    {
        ReconstructionCamera c;
        c.frame = f;
        c.keyframe = true;
        c.camera.fx = c.camera.fy = 2000 + 1000 * u(rng);
        c.camera.cx = 959.5;
        c.camera.cy = 539.5;
        c.camera.rvec = randomPoint(rng) * 0.1;
        c.camera.tvec = randomPoint(rng);
        r.cameras.push_back(c);
    }
    r.failed_camera_keyframes = {25};
    r.camera_failures = {"floor key-frame 25: the corners are collinear"};
    for (int p = 0; p < 2; ++p)
    {
        ReconstructionPlayer player;
        player.id = p == 0 ? "p1" : "goalkeeper \"1\"";
        std::vector<double> lengths = BodyDimensions(1.6 + 0.3 * u(rng)).toVector();
        for (double& l : lengths)
            l *= 1 + 0.01 * u(rng);
        player.body = BodyDimensions::fromVector(lengths);
        for (int f : {3, 4, 30})
        {
            ReconstructionPlayerFrame frame;
            frame.frame = f;
            frame.keyframe = f != 4;
            for (int i = 0; i < FEATURE_COUNT; ++i)
                frame.joints.push_back(randomPoint(rng));
            frame.pose.root_position = randomPoint(rng);
            frame.pose.rotations.clear();
            for (int j = 0; j < JOINT_COUNT; ++j)
                frame.pose.rotations.push_back(randomQuaternion(rng));
            frame.reprojection_px = frame.keyframe ? 3 * u(rng) : std::numeric_limits<double>::quiet_NaN();
            if (f == 30)  // marked contacts travel with the key-frame
            {
                frame.contacts.assign(FEATURE_COUNT, 0);
                frame.contacts[FEATURE_R_ANKLE] = 1;
                frame.contacts[FEATURE_L_WRIST] = 1;
            }
            player.frames.push_back(frame);
        }
        if (p == 1)
        {
            player.failed_keyframes = {12, 20};
            player.failures = {"no trunk: fewer than 3 trunk points marked", "the trunk fit did not converge"};
        }
        r.players.push_back(player);
    }
    ReconstructionBall ball;
    ball.id = "ball";
    for (int f : {3, 40})
    {
        ReconstructionBallFrame b;
        b.frame = f;
        b.keyframe = true;
        b.position = randomPoint(rng);
        ball.frames.push_back(b);
    }
    ball.failed_keyframes = {9};
    ball.failures = {"the ray does not meet the floor"};
    r.balls.push_back(ball);
    return r;
}

void expectEqual(const Reconstruction& a, const Reconstruction& b)
{
    EXPECT_EQ(a.image_size, b.image_size);
    EXPECT_EQ(a.fps, b.fps);
    EXPECT_EQ(a.frame_range, b.frame_range);
    EXPECT_EQ(a.world_corners, b.world_corners);
    ASSERT_EQ(a.cameras.size(), b.cameras.size());
    for (size_t i = 0; i < a.cameras.size(); ++i)
    {
        EXPECT_EQ(a.cameras[i].frame, b.cameras[i].frame);
        EXPECT_EQ(a.cameras[i].keyframe, b.cameras[i].keyframe);
        EXPECT_EQ(a.cameras[i].camera.fx, b.cameras[i].camera.fx);
        EXPECT_EQ(a.cameras[i].camera.fy, b.cameras[i].camera.fy);
        EXPECT_EQ(a.cameras[i].camera.cx, b.cameras[i].camera.cx);
        EXPECT_EQ(a.cameras[i].camera.cy, b.cameras[i].camera.cy);
        EXPECT_EQ(a.cameras[i].camera.rvec, b.cameras[i].camera.rvec);
        EXPECT_EQ(a.cameras[i].camera.tvec, b.cameras[i].camera.tvec);
    }
    EXPECT_EQ(a.failed_camera_keyframes, b.failed_camera_keyframes);
    EXPECT_EQ(a.camera_failures, b.camera_failures);
    ASSERT_EQ(a.players.size(), b.players.size());
    for (size_t p = 0; p < a.players.size(); ++p)
    {
        const ReconstructionPlayer &pa = a.players[p], &pb = b.players[p];
        EXPECT_EQ(pa.id, pb.id);
        EXPECT_EQ(pa.body.toVector(), pb.body.toVector());
        EXPECT_EQ(pa.failed_keyframes, pb.failed_keyframes);
        EXPECT_EQ(pa.failures, pb.failures);
        ASSERT_EQ(pa.frames.size(), pb.frames.size());
        for (size_t k = 0; k < pa.frames.size(); ++k)
        {
            const ReconstructionPlayerFrame &fa = pa.frames[k], &fb = pb.frames[k];
            EXPECT_EQ(fa.frame, fb.frame);
            EXPECT_EQ(fa.keyframe, fb.keyframe);
            EXPECT_EQ(fa.joints, fb.joints);
            EXPECT_EQ(fa.pose.root_position, fb.pose.root_position);
            for (int j = 0; j < JOINT_COUNT; ++j)
                EXPECT_EQ(fa.pose.rotation(j), fb.pose.rotation(j)) << jointName(j);
            EXPECT_EQ(fa.contacts, fb.contacts);
            if (fa.keyframe)
                EXPECT_EQ(fa.reprojection_px, fb.reprojection_px);
            else
                EXPECT_TRUE(std::isnan(fb.reprojection_px));
        }
    }
    ASSERT_EQ(a.balls.size(), b.balls.size());
    for (size_t i = 0; i < a.balls.size(); ++i)
    {
        EXPECT_EQ(a.balls[i].id, b.balls[i].id);
        EXPECT_EQ(a.balls[i].failed_keyframes, b.balls[i].failed_keyframes);
        EXPECT_EQ(a.balls[i].failures, b.balls[i].failures);
        ASSERT_EQ(a.balls[i].frames.size(), b.balls[i].frames.size());
        for (size_t k = 0; k < a.balls[i].frames.size(); ++k)
        {
            EXPECT_EQ(a.balls[i].frames[k].frame, b.balls[i].frames[k].frame);
            EXPECT_EQ(a.balls[i].frames[k].keyframe, b.balls[i].frames[k].keyframe);
            EXPECT_EQ(a.balls[i].frames[k].position, b.balls[i].frames[k].position);
        }
    }
}

}  // namespace

TEST(Sportpose_ReconstructionIO, roundTripIsExact)
{
    std::mt19937 rng(51);
    const std::string dir = tempDir("recon"), path = dir + "/recon.json";
    for (int trial = 0; trial < 3; ++trial)
    {
        const Reconstruction r = makeReconstruction(rng);
        writeReconstruction(path, r);
        expectEqual(r, readReconstruction(path));
        // Writing what was read gives the same bytes.
        const std::string first = readFile(path);
        writeReconstruction(path, readReconstruction(path));
        EXPECT_EQ(readFile(path), first);
    }
    // No floor rectangle: an empty corner list, read back empty; no camera inside the frame range: none listed.
    Reconstruction r = makeReconstruction(rng);
    r.world_corners.clear();
    r.cameras.clear();
    writeReconstruction(path, r);
    expectEqual(r, readReconstruction(path));
    EXPECT_EQ(listDir(dir), std::vector<std::string>{"recon.json"});  // no temporary file left beside it
}

TEST(Sportpose_ReconstructionIO, writesTheContractFields)
{
    std::mt19937 rng(52);
    const Reconstruction r = makeReconstruction(rng);
    const json j = json::parse(formatReconstruction(r));
    EXPECT_EQ(j.at("format"), "sportpose-recon");
    EXPECT_EQ(j.at("version"), 1);
    EXPECT_EQ(j.at("image_size"), json({1920, 1080}));
    EXPECT_EQ(j.at("fps"), 29.97);
    EXPECT_EQ(j.at("frame_range"), json({3, 40}));
    ASSERT_EQ(j.at("floor").at("world_corners").size(), 4u);
    EXPECT_EQ(j["floor"]["world_corners"][2], json({40.0, -20.0, 0.0}));
    const json& cam = j.at("cameras").at(1);
    for (const char* key : {"frame", "keyframe", "fx", "fy", "cx", "cy", "rvec", "tvec"})
        EXPECT_TRUE(cam.contains(key)) << key;
    EXPECT_EQ(cam["frame"], 17);
    EXPECT_EQ(cam["keyframe"], true);
    EXPECT_EQ(cam["rvec"].size(), 3u);
    const json& player = j.at("players").at(1);
    EXPECT_EQ(player.at("id"), "goalkeeper \"1\"");
    EXPECT_EQ(player.at("failed_keyframes"), json({12, 20}));
    const std::vector<String> segment_names = BodyDimensions::segmentNames();
    EXPECT_EQ(player.at("segments").size(), segment_names.size());
    EXPECT_EQ(player["segments"].at("thigh"), r.players[1].body.thigh);
    const json& frames = player.at("frames");
    ASSERT_EQ(frames.size(), 3u);
    for (size_t k = 0; k < frames.size(); ++k)
    {
        const json& f = frames[k];
        EXPECT_EQ(f.at("frame"), r.players[1].frames[k].frame);
        EXPECT_EQ(f.at("joints").size(), (size_t)FEATURE_COUNT);
        for (int i = 0; i < FEATURE_COUNT; ++i)
            EXPECT_EQ(f["joints"].at(posingFeatureName(i)).size(), 3u);
        EXPECT_EQ(f.at("root").at("position").size(), 3u);
        const Vec4d q = r.players[1].frames[k].pose.rootOrientation();
        EXPECT_EQ(f["root"].at("orientation"), json({q[0], q[1], q[2], q[3]}));
        // Every joint but the root has its local rotation.
        EXPECT_EQ(f.at("rotations").size(), (size_t)JOINT_COUNT - 1);
        EXPECT_FALSE(f["rotations"].contains("pelvis"));
        for (int jt = 1; jt < JOINT_COUNT; ++jt)
            EXPECT_EQ(f["rotations"].at(jointName(jt)).size(), 4u);
        // reprojection_px on key-frames only.
        EXPECT_EQ(f.contains("reprojection_px"), r.players[1].frames[k].keyframe) << "frame " << k;
    }
    const json& ball = j.at("balls").at(0);
    EXPECT_EQ(ball.at("id"), "ball");
    EXPECT_EQ(ball.at("frames").at(1).at("frame"), 40);
    EXPECT_EQ(ball["frames"][1].at("position").size(), 3u);
}

TEST(Sportpose_ReconstructionIO, notFiniteIsRefusedAndNothingIsWritten)
{
    std::mt19937 rng(53);
    const std::string dir = tempDir("recon"), path = dir + "/recon.json";
    writeText(path, "previous contents");
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const std::vector<std::pair<std::string, std::function<void(Reconstruction&)>>> spoilers = {
        {"players[0].frames[2].joints.l_knee", [&](Reconstruction& r) { r.players[0].frames[2].joints[FEATURE_L_KNEE][1] = nan; }},
        {"players[1].frames[0].reprojection_px", [&](Reconstruction& r) { r.players[1].frames[0].reprojection_px = nan; }},
        {"players[0].frames[1].rotations.l_elbow", [&](Reconstruction& r) { r.players[0].frames[1].pose.rotations[JOINT_L_ELBOW][0] = nan; }},
        {"cameras[1].tvec", [&](Reconstruction& r) { r.cameras[1].camera.tvec[2] = std::numeric_limits<double>::infinity(); }},
        {"balls[0].frames[0].position", [&](Reconstruction& r) { r.balls[0].frames[0].position[0] = nan; }},
        {"floor.world_corners[3]", [&](Reconstruction& r) { r.world_corners[3][0] = nan; }},
    };
    for (const auto& s : spoilers)
    {
        Reconstruction r = makeReconstruction(rng);
        s.second(r);
        try
        {
            writeReconstruction(path, r);
            ADD_FAILURE() << s.first << ": a reconstruction with a NaN was written";
        }
        catch (const cv::Exception& e)
        {
            EXPECT_NE(e.err.find(s.first), std::string::npos) << e.err;
        }
        EXPECT_EQ(readFile(path), "previous contents");
        EXPECT_EQ(listDir(dir), std::vector<std::string>{"recon.json"});
    }
    // A folder that does not exist: an error naming the file, nothing created.
    EXPECT_THROW(writeReconstruction(dir + "/missing/recon.json", makeReconstruction(rng)), cv::Exception);
    EXPECT_EQ(listDir(dir), std::vector<std::string>{"recon.json"});
}

TEST(Sportpose_ReconstructionIO, malformedFilesNameTheFileAndTheField)
{
    std::mt19937 rng(54);
    const json good = json::parse(formatReconstruction(makeReconstruction(rng)));
    ASSERT_NO_THROW(parseReconstruction(good.dump(), "good.json"));
    struct Case
    {
        std::string field;  // what the message must name
        std::function<void(json&)> spoil;
    };
    const std::vector<Case> cases = {
        {"format", [](json& j) { j["format"] = "sportpose-scene"; }},
        {"format", [](json& j) { j.erase("format"); }},
        {"version", [](json& j) { j["version"] = 2; }},
        {"image_size", [](json& j) { j["image_size"] = {1920}; }},
        {"image_size", [](json& j) { j["image_size"] = {1920, -1}; }},
        {"fps", [](json& j) { j["fps"] = "25"; }},
        {"frame_range", [](json& j) { j["frame_range"] = {40, 3}; }},
        {"floor.world_corners", [](json& j) { j["floor"]["world_corners"].erase(0); }},
        {"floor.world_corners[1][2]", [](json& j) { j["floor"]["world_corners"][1][2] = nullptr; }},
        {"cameras", [](json& j) { j["cameras"] = json::object(); }},
        {"cameras[0].fx", [](json& j) { j["cameras"][0]["fx"] = -1; }},
        {"cameras[1].rvec", [](json& j) { j["cameras"][1]["rvec"] = {1, 2}; }},
        {"cameras[1].frame", [](json& j) { j["cameras"][1]["frame"] = 3; }},
        {"cameras[0].keyframe", [](json& j) { j["cameras"][0]["keyframe"] = 1; }},
        {"camera_failures", [](json& j) { j["camera_failures"].push_back("extra"); }},
        {"players", [](json& j) { j.erase("players"); }},
        {"players[1].id", [](json& j) { j["players"][1]["id"] = "p1"; }},
        {"players[0].segments.thigh", [](json& j) { j["players"][0]["segments"].erase("thigh"); }},
        {"players[0].segments.shank", [](json& j) { j["players"][0]["segments"]["shank"] = 0; }},
        {"players[0].failed_keyframes", [](json& j) { j["players"][0].erase("failed_keyframes"); }},
        {"players[0].frames[1].joints.l_knee", [](json& j) { j["players"][0]["frames"][1]["joints"]["l_knee"] = "x"; }},
        {"players[0].frames[1].joints.r_wrist", [](json& j) { j["players"][0]["frames"][1]["joints"].erase("r_wrist"); }},
        {"players[1].frames[2].root.orientation", [](json& j) { j["players"][1]["frames"][2]["root"]["orientation"] = {1, 1, 0, 0}; }},
        {"players[1].frames[0].rotations.r_knee", [](json& j) { j["players"][1]["frames"][0]["rotations"].erase("r_knee"); }},
        {"players[1].frames[0].reprojection_px", [](json& j) { j["players"][1]["frames"][0].erase("reprojection_px"); }},
        {"players[1].frames[2].frame", [](json& j) { j["players"][1]["frames"][2]["frame"] = 41; }},
        {"players[1].frames[1].frame", [](json& j) { j["players"][1]["frames"][1]["frame"] = 3; }},
        {"balls[0].frames[0].position", [](json& j) { j["balls"][0]["frames"][0]["position"] = {1, 2, 3, 4}; }},
        {"balls[0].frames[1].frame", [](json& j) { j["balls"][0]["frames"][1]["frame"] = 2.5; }},
        {"balls[0].id", [](json& j) { j["balls"][0].erase("id"); }},
    };
    for (const Case& c : cases)
    {
        json bad = good;
        c.spoil(bad);
        try
        {
            parseReconstruction(bad.dump(), "bad.json");
            ADD_FAILURE() << c.field << ": a malformed reconstruction was read";
        }
        catch (const cv::Exception& e)
        {
            EXPECT_EQ(e.err.rfind("bad.json: ", 0), 0u) << e.err;
            EXPECT_NE(e.err.find(": " + c.field + ": "), std::string::npos) << c.field << " | " << e.err;
        }
    }
    // Not JSON at all, and a missing file: the error names the file.
    for (const std::string text : {"", "{\"format\": ", "[1, 2]", "{\"format\": \"sportpose-recon\", NaN}"})
        try
        {
            parseReconstruction(text, "bad.json");
            ADD_FAILURE() << "'" << text << "' was read";
        }
        catch (const cv::Exception& e)
        {
            EXPECT_EQ(e.err.rfind("bad.json: ", 0), 0u) << e.err;
        }
    const std::string missing = tempDir("recon") + "/none.json";
    try
    {
        readReconstruction(missing);
        ADD_FAILURE() << "a missing file was read";
    }
    catch (const cv::Exception& e)
    {
        EXPECT_NE(e.err.find(missing), std::string::npos) << e.err;
    }
}
