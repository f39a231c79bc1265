// This file is part of sportpose. End-to-end tests of `sportpose propose`: a synthetic clip of walking figures
// whose joints are known (test/synthetic_video.hpp) written as an image sequence, a scene marking them on one
// frame each, the marks carried to other frames and compared with the truth there.
#include <gtest/gtest.h>

#ifdef SPORTPOSE_HAVE_CLI

#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/sportpose/scene.hpp>

#include "cli_runner.hpp"
#include "synthetic_video.hpp"

using namespace cv;
using namespace cv::sportpose;
using namespace sportpose_test;
using nlohmann::json;

namespace {

const ScenePlayerKeyframe* keyframeAt(const Scene& s, const std::string& id, int frame)
{
    for (const ScenePlayer& p : s.players)
        if (p.id == id)
            for (const ScenePlayerKeyframe& k : p.keyframes)
                if (k.frame == frame)
                    return &k;
    return nullptr;
}

// Eleven frames of two walking figures as dir/f_0000.png.., and a scene marking figure 0 (p1) on frame 0 and
// figure 1 (p2) on frame 10 with their true joints.
struct Clip
{
    std::string dir, video, scene;
    SyntheticVideo truth;
};

Clip writeClip(const std::string& tag)
{
    Clip c;
    c.dir = tempDir(tag);
    SyntheticVideoSpec spec;
    spec.frames = 11;
    spec.stride_hz = 0.9;
    spec.thigh_swing_deg = 22;
    c.truth = renderSyntheticVideo(spec, 3000);
    for (size_t f = 0; f < c.truth.frames.size(); ++f)
        imwrite(c.dir + format("/f_%04d.png", (int)f), c.truth.frames[f]);
    c.video = c.dir + "/f_%04d.png";
    auto marks = [&](int frame, int figure) {
        json k = json::object();
        for (int j = 0; j < FEATURE_COUNT; ++j)
            k[posingFeatureName(j)] = {c.truth.truth[frame][figure][j].x, c.truth.truth[frame][figure][j].y};
        return json{{"frame", frame}, {"keypoints", k}, {"contacts", {"l_ankle"}}};
    };
    const json scene = {
        {"format", "sportpose-scene"}, {"image_size", {640, 480}}, {"fps", 25}, {"frame_range", {0, 10}},
        {"camera", {{"intrinsics", "fixed"}, {"model", "static"}}},
        {"floor", {{"rectangle", {20, 10}},
                   {"keyframes", {{{"frame", 0}, {"corners", {{100, 400}, {540, 400}, {450, 250}, {190, 250}}}}}}}},
        {"players", {{{"id", "p1"}, {"keyframes", {marks(0, 0)}}}, {{"id", "p2"}, {"keyframes", {marks(10, 1)}}}}}};
    c.scene = c.dir + "/scene.json";
    writeFile(c.scene, scene.dump(1));
    return c;
}

// The share of a proposed key-frame's features within `px` of the truth (an unmarked one counts as missed).
double shareWithin(const ScenePlayerKeyframe& k, const std::vector<Point2f>& truth, double px)
{
    int n = 0;
    for (int j = 0; j < FEATURE_COUNT; ++j)
        n += k.marked[j] && norm(Point2f((float)k.keypoints[j].x, (float)k.keypoints[j].y) - truth[j]) <= px;
    return (double)n / FEATURE_COUNT;
}

TEST(Sportpose_CliPropose, carriesEachPlayersMarksForwardAndBackToTheFramesAskedFor)
{
    const Clip c = writeClip("propose");
    const std::string out = c.dir + "/proposed.json";
    const CliRun r = runCli({"propose", c.scene, "--video", c.video, "--frames", "3,5,10", "-o", out, "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const Scene s = readScene(out);
    // p1 from frame 0 forward, p2 from frame 10 backward; p2's own key-frame at 10 is kept as marked.
    for (int frame : {3, 5})
    {
        const ScenePlayerKeyframe *p1 = keyframeAt(s, "p1", frame), *p2 = keyframeAt(s, "p2", frame);
        ASSERT_TRUE(p1 && p2) << frame;
        EXPECT_TRUE(p1->proposed && p2->proposed);
        EXPECT_GE(shareWithin(*p1, c.truth.truth[frame][0], 3.0), 0.6) << "p1 at " << frame;
        EXPECT_GE(shareWithin(*p2, c.truth.truth[frame][1], 3.0), 0.6) << "p2 at " << frame;
        EXPECT_FALSE(p1->contacts[FEATURE_L_ANKLE]) << "a contact is the user's judgement of that frame";
    }
    ASSERT_TRUE(keyframeAt(s, "p1", 10));
    EXPECT_TRUE(keyframeAt(s, "p1", 10)->proposed);
    EXPECT_FALSE(keyframeAt(s, "p2", 10)->proposed);
    EXPECT_TRUE(keyframeAt(s, "p2", 10)->contacts[FEATURE_L_ANKLE]);
    const json summary = json::parse(r.out);
    ASSERT_EQ(summary["players"].size(), 2u);
    EXPECT_EQ(summary["players"][1]["kept"], 1);
    EXPECT_EQ(summary["players"][1]["proposed"][0]["from"], 10);
    const json& p1 = summary["players"][0]["proposed"][0];
    EXPECT_EQ(p1["carried"].get<int>() + p1["lost"].get<int>(), FEATURE_COUNT);
    EXPECT_EQ(json::parse(readFile(out))["camera"]["model"], "static") << "fields it does not read are kept";

    // Proposing again replaces the proposals, and a proposal never serves as the source of another.
    const std::string again = c.dir + "/again.json";
    const CliRun r2 = runCli({"propose", out, "--video", c.video, "--frames", "5", "-o", again, "--player", "p1",
                              "--per-joint", "--json"});
    ASSERT_EQ(r2.exit_code, 0) << r2.err;
    EXPECT_EQ(json::parse(r2.out)["players"][0]["proposed"][0]["from"], 0);
    EXPECT_EQ(readScene(again).players[1].keyframes.size(), readScene(out).players[1].keyframes.size());
}

TEST(Sportpose_CliPropose, aReconstructionProposesThePointsWhoseTrackIsLost)
{
    const Clip c = writeClip("propose_recon");
    const std::string recon = c.dir + "/recon.json";
    const CliRun fit = runCli({"fit", c.scene, "-o", recon, "--guess-passes", "0"});
    ASSERT_EQ(fit.exit_code, 0) << fit.err;
    const std::string out = c.dir + "/proposed.json";
    const CliRun r = runCli({"propose", c.scene, "--video", c.video, "--frames", "10", "--player", "p1", "--recon",
                             recon, "-o", out, "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json with_recon = json::parse(r.out);
    const json& p = with_recon["players"][0]["proposed"][0];
    EXPECT_EQ(p["carried"].get<int>() + p["from_recon"].get<int>() + p["lost"].get<int>(), FEATURE_COUNT);
    const CliRun without = runCli({"propose", c.scene, "--video", c.video, "--frames", "10", "--player", "p1", "-o",
                                   out, "--json"});
    const json without_recon = json::parse(without.out);
    const json& q = without_recon["players"][0]["proposed"][0];
    ASSERT_GT(q["lost"].get<int>(), 0) << "ten frames of a walk lose some joints";
    EXPECT_EQ(p["from_recon"], q["lost"]) << "each lost one is where the reconstruction projects it";
    EXPECT_EQ(readScene(out).players[0].keyframes.size(), 2u);
}

TEST(Sportpose_CliPropose, badUsageAndUnreadableVideosExitTwoAndWriteNothing)
{
    const Clip c = writeClip("propose_bad");
    const std::string out = c.dir + "/out.json";
    const std::vector<std::vector<std::string>> cases = {
        {"propose", c.scene, "--frames", "5", "-o", out},                                      // no video
        {"propose", c.scene, "--video", c.video, "-o", out},                                   // no frames
        {"propose", c.scene, "--video", c.video, "--frames", "5"},                             // no output
        {"propose", "--video", c.video, "--frames", "5", "-o", out},                           // no scene
        {"propose", c.scene, "--video", c.video, "--frames", "a", "-o", out},
        {"propose", c.scene, "--video", c.video, "--frames", "5,,6", "-o", out},
        {"propose", c.scene, "--video", c.video, "--frames", "7-3", "-o", out},
        {"propose", c.scene, "--video", c.video, "--frames", "1-4:0", "-o", out},
        {"propose", c.scene, "--video", c.video, "--frames", "2.5", "-o", out},
        {"propose", c.scene, "--video", c.video, "--frames", "5", "-o", c.dir + "/out.yml"},
        {"propose", c.scene, "--video", c.video, "--frames", "5", "-o", out, "--player", "p9"},
        {"propose", c.scene, "--video", c.dir + "/none_%04d.png", "--frames", "5", "-o", out},
        {"propose", c.scene, "--video", c.video, "--frames", "5,12", "-o", out},              // past the end
        {"propose", c.scene, "--video", testDataDir() + "/detections/coco_results.json", "--frames", "5", "-o", out},
        {"propose", c.dir + "/none.json", "--video", c.video, "--frames", "5", "-o", out},
        {"propose", c.scene, "--video", c.video, "--frames", "5", "-o", out, "--recon", c.scene},  // not a recon
        {"propose", c.scene, "--video", c.video, "--frames", "5", "-o", out, "--bogus"},
    };
    for (const auto& args : cases)
    {
        std::string line;
        for (const std::string& w : args)
            line += w + " ";
        expectOneErrorLine(runCli(args), 2, line);
        EXPECT_FALSE(exists(out)) << line;
    }
    // A clip of another size than the scene's.
    json scene = json::parse(readFile(c.scene));
    scene["image_size"] = {320, 240};
    for (auto& p : scene["players"])
        for (auto& k : p["keyframes"])
            for (auto& v : k["keypoints"])
                v = {v[0].get<double>() / 2, v[1].get<double>() / 2};
    const std::string small = c.dir + "/small.json";
    writeFile(small, scene.dump());
    const CliRun r = runCli({"propose", small, "--video", c.video, "--frames", "5", "-o", out});
    expectOneErrorLine(r, 2, "size");
    EXPECT_NE(r.err.find("640x480"), std::string::npos) << r.err;
    const CliRun help = runCli({"propose", "--help"});
    EXPECT_EQ(help.exit_code, 0);
    EXPECT_NE(help.out.find("--frames LIST"), std::string::npos);
}

}  // namespace

#endif
