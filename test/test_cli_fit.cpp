// This file is part of sportpose. End-to-end tests of `sportpose fit` (README.md, "The command line"): synthetic scenes
// written as a user's scene file, the tool run as a user runs it, its outputs, stderr and exit code checked.
#include <gtest/gtest.h>

#ifdef SPORTPOSE_HAVE_CLI

#include <dirent.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/sportpose/bvh.hpp>
#include <opencv2/sportpose/reconstruction_io.hpp>

#include "cli_runner.hpp"
#include "synthetic_pitch_video.hpp"
#include "synthetic_players.hpp"

using namespace cv;
using namespace cv::sportpose;
using namespace sportpose_test;
using nlohmann::json;

namespace {

// The options for exact marks: the priors on the pose, which bias them, off, and no floor contacts guessed for
// the players marked without any (their own tests below).
const std::vector<std::string> kNoPosePriors = {"--upright-prior", "0", "--hip-rotation-prior", "0",
                                                "--shoulder-rotation-prior", "0", "--no-inferred-contacts",
                                                "--no-pose-prior"};

std::vector<std::string> operator+(std::vector<std::string> a, const std::vector<std::string>& b)
{
    a.insert(a.end(), b.begin(), b.end());
    return a;
}

std::vector<std::string> lines(const std::string& text)
{
    std::vector<std::string> out;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);)
        out.push_back(line);
    return out;
}

// The error format (README.md, "The command line"): exactly one line on stderr, beginning `error:`, nothing on stdout.
void expectOneErrorLine(const CliRun& r, const std::string& context)
{
    EXPECT_TRUE(r.out.empty()) << context << ": stdout: " << r.out;
    const std::vector<std::string> l = lines(r.err);
    ASSERT_EQ(l.size(), 1u) << context << ": stderr: " << r.err;
    EXPECT_EQ(l[0].rfind("error: ", 0), 0u) << context << ": " << l[0];
}

json point(const Point2d& p)
{
    return json::array({p.x, p.y});
}

// What was filmed, and the scene file a user would have marked on it.
struct SyntheticScene
{
    PinholeCamera camera;
    std::vector<Vec3d> world_corners;
    std::vector<BodyDimensions> bodies;
    std::vector<std::vector<BodyPose>> poses;  //!< per player, per key-frame
    std::vector<Vec3d> ball;                   //!< per ball key-frame (frames 0 and 20)
    json file;
};

/* A 10 m x 6 m floor rectangle (corners clockwise seen from above) marked noise-free at frame 0 by a camera 30 m
away; players with the given key-frames, stature given, marked noise-free with depth hints and contacts; a ball
0.8 m above the floor at frame 0 (ground marked), on the floor at frame 20. */
SyntheticScene makeScene(std::mt19937& rng, const std::vector<std::vector<int>>& player_frames)
{
    SyntheticScene s;
    const Size image_size(1920, 1080);
    const SyntheticView view = makeView(lookAtCamera(4000, Point2d(959.5, 539.5), Vec3d(5, -25, 12),
                                                     Vec3d(5, -3, 0), -0.01),
                                        image_size, Size2d(10, 6), -1);
    s.camera = view.camera;
    s.world_corners = view.world_corners;
    CV_Assert(insideImage(view.image_corners, image_size, 0.0));
    json& j = s.file;
    j["format"] = "sportpose-scene";
    j["version"] = 1;
    j["image_size"] = {image_size.width, image_size.height};
    j["fps"] = 25;
    j["floor"]["rectangle"] = {view.rect_size.width, view.rect_size.height};
    json corners = json::array();
    for (const Point2d& c : view.image_corners)
        corners.push_back(point(c));
    j["floor"]["keyframes"] = json::array({{{"frame", 0}, {"corners", corners}}});
    j["players"] = json::array();
    const JointLimits limits;
    const Vec2d places[] = {Vec2d(3, -2), Vec2d(7, -4)};
    for (size_t p = 0; p < player_frames.size(); ++p)
    {
        const double stature = uniform(rng, 1.65, 1.95);
        s.bodies.push_back(BodyDimensions(stature));
        s.poses.emplace_back();
        json player = {{"id", "p" + std::to_string(p + 1)}, {"stature", stature}, {"keyframes", json::array()}};
        for (int frame : player_frames[p])
        {
            BodyPose pose = rigidTrunkPose(s.bodies[p], limits, rng, 0.6, 8 * CV_PI / 180);
            pose.root_position[0] = places[p % 2][0] + uniform(rng, -0.5, 0.5);
            pose.root_position[1] = places[p % 2][1] + uniform(rng, -0.5, 0.5);
            s.poses[p].push_back(pose);
            const ScenePlayerKeyframe k = markPlayer(s.bodies[p], pose, s.camera, frame, 0.0, 0.02, 1e-6, rng);
            json kj = {{"frame", frame}, {"keypoints", json::object()}, {"depth_hints", json::object()},
                       {"contacts", json::array()}};
            for (int f = 0; f < FEATURE_COUNT; ++f)
            {
                kj["keypoints"][posingFeatureName(f)] = point(k.keypoints[f]);
                if (k.depth_hints[f])
                    kj["depth_hints"][posingFeatureName(f)] = k.depth_hints[f];
                if (k.contacts[f])
                    kj["contacts"].push_back(posingFeatureName(f));
            }
            player["keyframes"].push_back(kj);
        }
        j["players"].push_back(player);
    }
    s.ball = {Vec3d(4, -3, 0.8), Vec3d(6.5, -2.5, 0)};
    j["balls"] = json::array({{{"id", "ball"},
                               {"keyframes", json::array({{{"frame", 0},
                                                           {"image", point(s.camera.project(s.ball[0]))},
                                                           {"ground", point(s.camera.project(Vec3d(4, -3, 0)))}},
                                                          {{"frame", 20},
                                                           {"image", point(s.camera.project(s.ball[1]))}}})}}});
    return s;
}

// Unmarks a key-frame's trunk so that it cannot be solved.
void removeTrunk(json& keyframe)
{
    for (const char* name : {"pelvis", "l_hip", "r_hip", "head"})
        keyframe["keypoints"].erase(name);
}

double maxError(const std::vector<Vec3d>& a, const std::vector<Vec3d>& b)
{
    double e = 0;
    for (size_t i = 0; i < a.size(); ++i)
        e = std::max(e, norm(a[i] - b[i]));
    return e;
}

// `sportpose fit` of the scene `s` (written at `scene`) with `extra` options and --json: the worst joint error,
// metres, over every player's first frame; `summary`, if given, receives the JSON summary. The run must succeed.
double worstFirstFrameJoint(const SyntheticScene& s, const std::string& scene, const std::vector<std::string>& extra,
                            json* summary = nullptr)
{
    const std::string recon = scene + ".recon.json";
    const CliRun r = runCli(std::vector<std::string>{"fit", scene, "-o", recon, "--json"} + extra);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    if (summary)
        *summary = json::parse(r.out);
    double worst = 0;
    const Reconstruction rec = readReconstruction(recon);
    for (size_t p = 0; p < s.bodies.size(); ++p)
        worst = std::max(worst, maxError(rec.players[p].frames[0].joints, posingFeatures(s.bodies[p], s.poses[p][0])));
    return worst;
}

}  // namespace

TEST(Sportpose_CliFit, fitsASceneAndPrintsOneJsonObject)
{
    std::mt19937 rng(61);
    const SyntheticScene s = makeScene(rng, {{0}, {5}});
    const std::string dir = tempDir("cli_fit"), scene = dir + "/scene.json", recon = dir + "/recon.json";
    writeFile(scene, s.file.dump(2));
    // Exact marks: the priors on the pose, which bias them, off (uprightPriorReachesTheSolver below).
    const CliRun r = runCli(std::vector<std::string>{"fit", scene, "-o", recon, "--json"} + kNoPosePriors);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(r.err.empty()) << r.err;
    // One JSON object and nothing else: the whole of stdout parses as one value.
    json summary;
    ASSERT_NO_THROW(summary = json::parse(r.out)) << r.out;
    ASSERT_TRUE(summary.is_object());
    EXPECT_EQ(lines(r.out).size(), 1u);
    std::set<std::string> keys;
    for (auto it = summary.begin(); it != summary.end(); ++it)
        keys.insert(it.key());
    EXPECT_EQ(keys, (std::set<std::string>{"frames", "keyframes", "players", "cameras", "seconds"}));
    EXPECT_EQ(summary["frames"], 21);    // frame range 0..20 by default: first to last key-frame
    EXPECT_EQ(summary["keyframes"], 3);  // frames 0 (floor, p1, ball), 5 (p2), 20 (ball)
    EXPECT_GT(summary["seconds"].get<double>(), 0.0);
    ASSERT_EQ(summary["players"].size(), 2u);
    for (int p = 0; p < 2; ++p)
    {
        const json& pj = summary["players"][p];
        EXPECT_EQ(pj.at("id"), "p" + std::to_string(p + 1));
        EXPECT_LT(pj.at("reprojection_px_mean").get<double>(), 1e-3);
        EXPECT_LE(pj.at("reprojection_px_mean").get<double>(), pj.at("reprojection_px_max").get<double>());
        EXPECT_EQ(pj.at("failed_keyframes"), json::array());
    }

    // The reconstruction: the truth within a millimetre.
    const Reconstruction rec = readReconstruction(recon);
    EXPECT_EQ(rec.frame_range, Vec2i(0, 20));
    EXPECT_LT(maxError(rec.world_corners, s.world_corners), 1e-9);
    // One entry per frame of the range in every list (doc/formats.md); the one camera key-frame is held.
    ASSERT_EQ(rec.cameras.size(), 21u);
    for (int i = 0; i <= 20; ++i)
    {
        EXPECT_EQ(rec.cameras[i].frame, i);
        EXPECT_EQ(rec.cameras[i].keyframe, i == 0);
        EXPECT_LT(norm(rec.cameras[i].camera.position() - s.camera.position()), 1e-6);
    }
    ASSERT_EQ(rec.players.size(), 2u);
    // The summary's reprojection figures are over the key-frames (a bug once averaged over every frame).
    for (int p = 0; p < 2; ++p)
    {
        double sum = 0, max = 0;
        int n = 0;
        for (const ReconstructionPlayerFrame& f : rec.players[p].frames)
            if (f.keyframe)
                sum += f.reprojection_px, max = std::max(max, f.reprojection_px), ++n;
        ASSERT_EQ(n, 1);
        EXPECT_DOUBLE_EQ(summary["players"][p]["reprojection_px_mean"].get<double>(), sum / n);
        EXPECT_DOUBLE_EQ(summary["players"][p]["reprojection_px_max"].get<double>(), max);
    }
    const int player_key[2] = {0, 5};
    for (int p = 0; p < 2; ++p)
    {
        ASSERT_EQ(rec.players[p].frames.size(), 21u);
        for (int i = 0; i <= 20; ++i)
        {
            const ReconstructionPlayerFrame& f = rec.players[p].frames[i];
            EXPECT_EQ(f.frame, i);
            EXPECT_EQ(f.keyframe, i == player_key[p]);
            // A single key-frame is held over the whole range; the file omits reprojection_px off key-frames.
            EXPECT_LT(maxError(f.joints, posingFeatures(s.bodies[p], s.poses[p][0])), 1e-3);
            EXPECT_EQ(std::isnan(f.reprojection_px), !f.keyframe);
        }
    }
    ASSERT_EQ(rec.balls.size(), 1u);
    ASSERT_EQ(rec.balls[0].frames.size(), 21u);
    EXPECT_LT(norm(rec.balls[0].frames[0].position - s.ball[0]), 1e-3);
    EXPECT_LT(norm(rec.balls[0].frames[20].position - s.ball[1]), 1e-3);
    EXPECT_TRUE(rec.balls[0].frames[0].keyframe && rec.balls[0].frames[20].keyframe);
    EXPECT_FALSE(rec.balls[0].frames[10].keyframe);
    EXPECT_LT(norm(rec.balls[0].frames[10].position - 0.5 * (s.ball[0] + s.ball[1])), 1e-3);
    EXPECT_EQ(listDir(dir), (std::vector<std::string>{"recon.json", "scene.json"}));
}

TEST(Sportpose_CliFit, unsolvableKeyframeIsWarnedAndTheRestSolved)
{
    std::mt19937 rng(62);
    SyntheticScene s = makeScene(rng, {{0, 12}});
    removeTrunk(s.file["players"][0]["keyframes"][1]);
    const std::string dir = tempDir("cli_fit"), scene = dir + "/scene.json", recon = dir + "/recon.json";
    writeFile(scene, s.file.dump());

    // No contacts are marked: none guessed either, the scene's player stands on a toe or a heel, not on its sole;
    // and no learned pose prior: the synthetic limbs are random, not the motion it learned.
    const CliRun r = runCli({"fit", scene, "-o", recon, "--no-inferred-contacts", "--no-pose-prior"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::vector<std::string> warnings = lines(r.err);
    ASSERT_EQ(warnings.size(), 1u) << r.err;
    EXPECT_EQ(warnings[0].rfind("warning: player p1, key-frame 12: ", 0), 0u) << warnings[0];
    EXPECT_NE(warnings[0].find("trunk"), std::string::npos) << warnings[0];
    // A human summary, not JSON.
    EXPECT_NE(r.out.find("p1"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find(recon), std::string::npos) << r.out;
    EXPECT_NE(r.out[0], '{');
    const Reconstruction rec = readReconstruction(recon);
    ASSERT_EQ(rec.players.size(), 1u);
    EXPECT_EQ(rec.players[0].failed_keyframes, std::vector<int>{12});
    ASSERT_EQ(rec.players[0].frames.size(), 21u);  // frame 0, the only solved key-frame, held
    EXPECT_TRUE(rec.players[0].frames[0].keyframe);
    EXPECT_FALSE(rec.players[0].frames[12].keyframe);
    // Hints are marked where a user would see one (over 2 cm, the solver's reading of a hint): a joint nearer its
    // parent's depth may take the other root, a few cm off.
    EXPECT_LT(maxError(rec.players[0].frames[0].joints, posingFeatures(s.bodies[0], s.poses[0][0])), 0.05);
    EXPECT_LT(maxError(rec.players[0].frames[12].joints, rec.players[0].frames[0].joints), 1e-12);

    const CliRun j = runCli({"fit", scene, "-o", recon, "--json", "--no-inferred-contacts", "--no-pose-prior"});
    ASSERT_EQ(j.exit_code, 0) << j.err;
    EXPECT_EQ(lines(j.err), warnings);
    const json summary = json::parse(j.out);
    EXPECT_EQ(summary["players"][0]["failed_keyframes"], json::array({12}));
    EXPECT_EQ(summary["keyframes"], 3);  // 0, 12, 20
}

TEST(Sportpose_CliFit, badUsageAndBadScenesExitTwo)
{
    std::mt19937 rng(63);
    const SyntheticScene s = makeScene(rng, {{0}});
    const std::string dir = tempDir("cli_fit"), good = dir + "/good.json", recon = dir + "/recon.json";
    writeFile(good, s.file.dump());
    const std::string prior = tempDir("cli_fit_prior") + "/prior.yml";
    cv::sportpose::PosePrior::createDefault()->save(prior);
    struct Case
    {
        std::string name;
        std::string text;                // the scene file ("" : none written)
        std::vector<std::string> args;   // after "fit"; SCENE stands for the scene's path
        std::string message;             // what the error line must name
    };
    json typo = s.file, no_camera = s.file, nothing = s.file, bad_size = s.file, bad_hint = s.file;
    typo["players"][0]["keyframes"][0]["keypoints"]["l_wirst"] = {900, 500};
    no_camera.erase("floor");
    nothing.erase("players");
    nothing.erase("balls");
    bad_size["image_size"] = {1920, "1080"};
    bad_hint["players"][0]["keyframes"][0]["depth_hints"]["l_elbow"] = 2;
    const std::vector<Case> cases = {
        {"no arguments", "", {}, "SCENE"},
        {"no -o", s.file.dump(), {"SCENE"}, "-o"},
        {"-o without a value", s.file.dump(), {"SCENE", "-o"}, "-o"},
        {"unknown option", s.file.dump(), {"SCENE", "-o", recon, "--fast"}, "--fast"},
        {"two scenes", s.file.dump(), {"SCENE", good, "-o", recon}, "more than one"},
        {"--bvh to a missing folder", s.file.dump(), {"SCENE", "-o", recon, "--bvh", dir + "/none"}, "--bvh"},
        {"--bvh without a value", s.file.dump(), {"SCENE", "-o", recon, "--bvh"}, "--bvh"},
        {"missing scene", "", {dir + "/none.json", "-o", recon}, "none.json"},
        {"not JSON", "{\"format\": ", {"SCENE", "-o", recon}, "scene.json"},
        {"unknown key-point", typo.dump(), {"SCENE", "-o", recon}, "l_wirst"},
        {"no camera source", no_camera.dump(), {"SCENE", "-o", recon}, "camera"},
        {"nothing to solve", nothing.dump(), {"SCENE", "-o", recon}, "nothing to solve"},
        {"string for a number", bad_size.dump(), {"SCENE", "-o", recon}, "image_size"},
        {"bad depth hint", bad_hint.dump(), {"SCENE", "-o", recon}, "l_elbow"},
        {"output folder missing", s.file.dump(), {"SCENE", "-o", dir + "/missing/recon.json"}, "missing"},
        {"upright prior of 90 degrees", s.file.dump(), {"SCENE", "-o", recon, "--upright-prior", "90"}, "[0, 90)"},
        {"negative upright prior", s.file.dump(), {"SCENE", "-o", recon, "--upright-prior", "-1"}, "--upright-prior"},
        {"upright prior not a number", s.file.dump(), {"SCENE", "-o", recon, "--upright-prior", "x"}, "upright"},
        {"hip rotation prior of 90 degrees", s.file.dump(), {"SCENE", "-o", recon, "--hip-rotation-prior", "90"},
         "[0, 90)"},
        {"negative shoulder rotation prior", s.file.dump(),
         {"SCENE", "-o", recon, "--shoulder-rotation-prior", "-1"}, "--shoulder-rotation-prior"},
        {"hip rotation prior missing", s.file.dump(), {"SCENE", "-o", recon, "--hip-rotation-prior"},
         "--hip-rotation-prior"},
        {"negative motion prior", s.file.dump(), {"SCENE", "-o", recon, "--motion-prior", "-1"}, "--motion-prior"},
        {"infinite motion prior", s.file.dump(), {"SCENE", "-o", recon, "--motion-prior", "inf"}, "--motion-prior"},
        {"negative trunk spike", s.file.dump(), {"SCENE", "-o", recon, "--trunk-spike", "-1"}, "--trunk-spike"},
        {"trunk spike of 180 degrees", s.file.dump(), {"SCENE", "-o", recon, "--trunk-spike", "180"}, "[0, 180)"},
        {"negative trunk motion prior", s.file.dump(), {"SCENE", "-o", recon, "--trunk-motion-prior", "-2"},
         "--trunk-motion-prior"},
        {"negative guess passes", s.file.dump(), {"SCENE", "-o", recon, "--guess-passes", "-1"}, "[0, 10]"},
        {"fractional guess passes", s.file.dump(), {"SCENE", "-o", recon, "--guess-passes", "1.5"}, "integer"},
        {"too many guess passes", s.file.dump(), {"SCENE", "-o", recon, "--guess-passes", "11"}, "[0, 10]"},
        {"guess passes without a value", s.file.dump(), {"SCENE", "-o", recon, "--guess-passes"}, "--guess-passes"},
        {"guess passes with nothing to guess", s.file.dump(),
         {"SCENE", "-o", recon, "--no-inferred-contacts", "--no-pose-prior", "--guess-passes", "1"},
         "nothing is guessed"},
        {"a pose prior and none", s.file.dump(),
         {"SCENE", "-o", recon, "--pose-prior", prior, "--no-pose-prior"}, "--no-pose-prior"},
    };
    const std::string scene = dir + "/scene.json";
    for (const Case& c : cases)
    {
        std::remove(scene.c_str());
        if (!c.text.empty())
            writeFile(scene, c.text);
        std::vector<std::string> args = {"fit"};
        for (const std::string& a : c.args)
            args.push_back(a == "SCENE" ? scene : a);
        const CliRun r = runCli(args);
        EXPECT_EQ(r.exit_code, 2) << c.name << ": " << r.err;
        expectOneErrorLine(r, c.name);
        EXPECT_NE(r.err.find(c.message), std::string::npos) << c.name << ": " << r.err;
        EXPECT_FALSE(exists(recon)) << c.name;
    }
    EXPECT_EQ(listDir(dir), (std::vector<std::string>{"good.json", "scene.json"}));
}

// `fit --bvh` (doc/bvh.md): one BVH per player, every frame of the range, whose import gives back the reconstruction.
TEST(Sportpose_CliFit, bvhExportHoldsEveryFrameAndGivesBackTheReconstructedJoints)
{
    std::mt19937 rng(65);
    SyntheticScene s = makeScene(rng, {{0, 8}, {5}});
    s.file["fps"] = 30;
    const std::string dir = tempDir("cli_fit_bvh"), scene = dir + "/scene.json", recon = dir + "/recon.json";
    const std::string bvh_dir = dir + "/bvh";
    ASSERT_EQ(::mkdir(bvh_dir.c_str(), 0755), 0);
    writeFile(scene, s.file.dump(2));
    // Without the guesses of contacts: the export is what is tested, and they would fit each player three times.
    const CliRun r = runCli({"fit", scene, "-o", recon, "--bvh", bvh_dir, "--no-inferred-contacts"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find(bvh_dir + "/p1.bvh"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("nan"), std::string::npos) << r.out;  // the summary is over key-frames only
    EXPECT_EQ(listDir(bvh_dir), (std::vector<std::string>{"p1.bvh", "p2.bvh"}));
    const Reconstruction rec = readReconstruction(recon);
    for (const ReconstructionPlayer& p : rec.players)
    {
        SCOPED_TRACE(p.id);
        const BvhClip clip = readBvh(bvh_dir + "/" + p.id + ".bvh");
        ASSERT_EQ(clip.frameCount(), rec.frame_range[1] - rec.frame_range[0] + 1);
        ASSERT_EQ(clip.frameCount(), (int)p.frames.size());
        EXPECT_NEAR(clip.frame_time, 1.0 / 30, 1e-12);
        const BvhFeatureMap map = bvhFeatureMap(clip);
        double worst = 0;
        for (int f = 0; f < clip.frameCount(); ++f)
        {
            const std::vector<Vec3d> joints = bvhPosingFeatures(clip, f, map);
            for (int j = 0; j < FEATURE_COUNT; ++j)
                worst = std::max(worst, norm(joints[j] - p.frames[f].joints[j]));
        }
        EXPECT_LT(worst, 1e-4);  // 0.1 mm
    }
}

TEST(Sportpose_CliFit, nothingSolvableExitsThreeAndLeavesTheOutputAlone)
{
    std::mt19937 rng(64);
    SyntheticScene s = makeScene(rng, {{0}});
    removeTrunk(s.file["players"][0]["keyframes"][0]);
    s.file.erase("balls");
    const std::string dir = tempDir("cli_fit"), scene = dir + "/scene.json", recon = dir + "/recon.json";
    writeFile(scene, s.file.dump());
    writeFile(recon, "an older reconstruction");
    for (const bool as_json : {false, true})
    {
        std::vector<std::string> args = {"fit", scene, "-o", recon};
        if (as_json)
            args.push_back("--json");
        const CliRun r = runCli(args);
        EXPECT_EQ(r.exit_code, 3) << r.err;
        expectOneErrorLine(r, as_json ? "--json" : "plain");
        EXPECT_NE(r.err.find("p1"), std::string::npos) << r.err;
        EXPECT_EQ(readFile(recon), "an older reconstruction");
        EXPECT_EQ(listDir(dir), (std::vector<std::string>{"recon.json", "scene.json"}));
    }
}

TEST(Sportpose_CliFit, uprightPriorReachesTheSolver)
{
    // The default prior (18 degrees) on exact marks of tilted trunks: the marks are still explained, the trunks
    // are pulled a little towards upright; with --upright-prior 0 the fit is exact. So the option reaches the
    // solver, and the default is the prior. The rotation priors and the learned pose prior, which bias exact marks
    // too, are off.
    std::mt19937 rng(61);
    const SyntheticScene s = makeScene(rng, {{0}, {5}});
    const std::string dir = tempDir("cli_fit"), scene = dir + "/scene.json";
    writeFile(scene, s.file.dump(2));
    auto worstJoint = [&](const std::vector<std::string>& extra) {
        json summary;
        const double worst = worstFirstFrameJoint(
            s, scene,
            std::vector<std::string>{"--hip-rotation-prior", "0", "--shoulder-rotation-prior", "0",
                                     "--no-inferred-contacts", "--no-pose-prior"} + extra,
            &summary);
        for (int p = 0; p < 2; ++p)
            EXPECT_LT(summary["players"][p]["reprojection_px_max"].get<double>(), 0.05);
        return worst;
    };
    EXPECT_LT(worstJoint({"--upright-prior", "0"}), 1e-3);
    const double with_default = worstJoint({}), with_18 = worstJoint({"--upright-prior", "18"});
    EXPECT_GT(with_default, 2e-3);
    EXPECT_LT(with_default, 0.1);
    EXPECT_EQ(with_default, with_18);
}

TEST(Sportpose_CliFit, rotationPriorsReachTheSolver)
{
    // Exact marks of limbs turned about their bones as far as a third of their range: with every prior on the pose
    // off the fit is exact; each rotation prior alone at its default pulls the hips' or the shoulders' rotation
    // towards neutral and moves the joints off. So each option reaches the solver, and the default is the prior.
    std::mt19937 rng(61);
    const SyntheticScene s = makeScene(rng, {{0}, {5}});
    const std::string dir = tempDir("cli_fit"), scene = dir + "/scene.json";
    writeFile(scene, s.file.dump(2));
    auto worstJoint = [&](const std::vector<std::string>& extra) {
        return worstFirstFrameJoint(s, scene, kNoPosePriors + extra);
    };
    EXPECT_LT(worstJoint({}), 1e-3);
    // The last occurrence of an option counts: kNoPosePriors first, then the default written out or nothing.
    const double hips = worstJoint({"--hip-rotation-prior", "17"});
    const double shoulders = worstJoint({"--shoulder-rotation-prior", "23"});
    EXPECT_GT(hips, 5e-3);
    EXPECT_GT(shoulders, 5e-3);
    std::cout << "[ priors  ] exact marks off by " << 1000 * hips << " mm with the hips' rotation prior, "
              << 1000 * shoulders << " mm with the shoulders'" << std::endl;
    // The defaults are those values: the run without the options off equals the one with them given.
    // Without the guesses of contacts, which would fit each player three times for nothing this test looks at.
    const CliRun a = runCli({"fit", scene, "-o", dir + "/a.json", "--upright-prior", "0", "--no-inferred-contacts"});
    const CliRun b = runCli({"fit", scene, "-o", dir + "/b.json", "--upright-prior", "0", "--hip-rotation-prior", "17",
                             "--shoulder-rotation-prior", "23", "--no-inferred-contacts"});
    ASSERT_EQ(a.exit_code, 0) << a.err;
    ASSERT_EQ(b.exit_code, 0) << b.err;
    EXPECT_EQ(readFile(dir + "/a.json"), readFile(dir + "/b.json"));
}

TEST(Sportpose_CliFit, motionPriorReachesTheSolver)
{
    // Three exact key-frames of one player 1/25 s apart whose root jumps about by decimetres (accelerations of
    // hundreds of m/s^2): with --motion-prior 0 the fit is as exact as three key-frames make it; the default prior
    // (5 m/s^2) pulls the roots towards a steadier motion and moves the joints off by metres. So the option reaches the solver, and the default is the
    // prior. The priors on the pose, which bias exact marks too, are off throughout. The trunks turn about as much as
    // the roots jump, so the trunk's motion prior (--trunk-motion-prior) pulls them too: off for the root's
    // checks, and checked the same way.
    std::mt19937 rng(62);
    const SyntheticScene s = makeScene(rng, {{0, 1, 2}});
    const std::string dir = tempDir("cli_fit"), scene = dir + "/scene.json";
    writeFile(scene, s.file.dump(2));
    auto worstJoint = [&](const std::vector<std::string>& extra) {
        const CliRun r = runCli(std::vector<std::string>{"fit", scene, "-o", dir + "/recon.json"} + kNoPosePriors + extra);
        EXPECT_EQ(r.exit_code, 0) << r.err;
        double worst = 0;
        const Reconstruction rec = readReconstruction(dir + "/recon.json");
        for (int k = 0; k < 3; ++k)
            worst = std::max(worst, maxError(rec.players[0].frames[k].joints, posingFeatures(s.bodies[0], s.poses[0][k])));
        return worst;
    };
    const std::string no_trunk[] = {"--trunk-motion-prior", "0"};
    const double with_default = worstJoint({no_trunk[0], no_trunk[1]});
    const double with_5 = worstJoint({no_trunk[0], no_trunk[1], "--motion-prior", "5"});
    // 12 mm: three key-frames leave a shallow valley in depth
    EXPECT_LT(worstJoint({no_trunk[0], no_trunk[1], "--motion-prior", "0"}), 0.05);
    EXPECT_GT(with_default, 0.3);  // 3.2 m when measured
    EXPECT_EQ(with_default, with_5);
    const double trunk_default = worstJoint({"--motion-prior", "0"});
    EXPECT_GT(trunk_default, 0.1);  // 1.0 m when measured
    EXPECT_EQ(trunk_default, worstJoint({"--motion-prior", "0", "--trunk-motion-prior", "2"}));
}

TEST(Sportpose_CliFit, guessPassesReachTheSolver)
{
    // A player marked without contacts on one key-frame: by default the solver guesses them. With --guess-passes 0
    // it fits the marks as they are, which is what --no-inferred-contacts does; one pass guesses the contacts once,
    // from the fit without them, and moves the player. (That the default is 1 the eval-mocap tests read from its
    // setup.)
    std::mt19937 rng(66);
    const SyntheticScene s = makeScene(rng, {{0}});
    const std::string dir = tempDir("cli_fit_passes"), scene = dir + "/scene.json";
    writeFile(scene, s.file.dump(2));
    auto fitted = [&](const std::string& name, const std::vector<std::string>& extra) {
        const std::string recon = dir + "/" + name + ".json";
        const CliRun r = runCli(std::vector<std::string>{"fit", scene, "-o", recon} + extra);
        EXPECT_EQ(r.exit_code, 0) << name << ": " << r.err;
        return readFile(recon);
    };
    const std::string none = fitted("none", {"--guess-passes", "0"});
    EXPECT_EQ(none, fitted("off", {"--no-inferred-contacts"}));
    EXPECT_NE(fitted("one", {"--guess-passes", "1"}), none);
}

TEST(Sportpose_CliFit, tracksTheFloorThroughTheScenesVideoAndSaysHowEveryCameraWasHad)
{
    PitchClip clip;
    pitchClipCameras(clip);
    const std::string dir = tempDir("cli_fit_tracking"), scene = dir + "/scene.json", recon = dir + "/recon.json";
    ASSERT_TRUE(writePitchClip(clip, dir + "/clip.mp4"));
    // The video relative to the scene's folder; a ball rolling across the floor, placed at its frame's camera.
    json s = pitchClipScene(clip, {0, clip.frames - 1}, "clip.mp4",
                            testDataDir() + "/../../samples/data/fields/soccer.json");
    const Point2d ball = clip.cameras[20].project(Vec3d(50, 30, 0));
    s["balls"] = json::array({{{"id", "ball"}, {"keyframes", {{{"frame", 20}, {"image", {ball.x, ball.y}}}}}}});
    s["players"] = json::array();
    writeFile(scene, s.dump(2));
    const CliRun r = runCli({"fit", scene, "-o", recon, "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json summary = json::parse(r.out);
    EXPECT_EQ(summary["cameras"]["marked"], 2);
    EXPECT_EQ(summary["cameras"]["tracked"], clip.frames - 2);
    EXPECT_EQ(summary["cameras"]["interpolated"], 0);
    EXPECT_LT(summary["cameras"]["tracking_residual_px_max"].get<double>(), 0.5);
    const Reconstruction rec = readReconstruction(recon);
    ASSERT_EQ(rec.cameras.size(), (size_t)clip.frames);
    EXPECT_EQ(rec.cameras[20].source, CAMERA_SOURCE_TRACKED);
    EXPECT_TRUE(std::isfinite(rec.cameras[20].tracking_residual_px));
    EXPECT_LT(floorGridMaxError(clip.cameras[20], rec.cameras[20].camera, clip.size), 1.0);
    // The ball is placed by the tracked camera of its own frame.
    ASSERT_EQ(rec.balls.size(), 1u);
    EXPECT_LT(norm(rec.balls[0].frames[20].position - Vec3d(50, 30, 0)), 0.2);

    const CliRun off = runCli({"fit", scene, "-o", recon, "--json", "--no-tracking"});
    ASSERT_EQ(off.exit_code, 0) << off.err;
    EXPECT_EQ(json::parse(off.out)["cameras"]["interpolated"], clip.frames - 2);
    EXPECT_TRUE(json::parse(off.out)["cameras"]["tracking_residual_px_max"].is_null());

    // A video the scene names but that is not there: bad input, named, nothing written.
    s["video"] = "elsewhere.mp4";
    writeFile(scene, s.dump(2));
    std::remove(recon.c_str());
    const CliRun missing = runCli({"fit", scene, "-o", recon});
    EXPECT_EQ(missing.exit_code, 2);
    expectOneErrorLine(missing, "missing video");
    EXPECT_NE(missing.err.find("elsewhere.mp4"), std::string::npos) << missing.err;
    EXPECT_NE(missing.err.find("--no-tracking"), std::string::npos) << missing.err;
    EXPECT_FALSE(exists(recon));
    // --video gives it instead.
    const CliRun given = runCli({"fit", scene, "-o", recon, "--json", "--video", dir + "/clip.mp4"});
    ASSERT_EQ(given.exit_code, 0) << given.err;
    EXPECT_EQ(json::parse(given.out)["cameras"]["tracked"], clip.frames - 2);
}

TEST(Sportpose_CliFit, helpDescribesTheCommand)
{
    const CliRun r = runCli({"fit", "--help"});
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_TRUE(r.err.empty()) << r.err;
    for (const char* word : {"usage: sportpose fit SCENE -o RECON", "--bvh", "--json", "\"frames\"", "\"keyframes\"",
                             "reprojection_px_mean", "failed_keyframes", "seconds", "--upright-prior", "--motion-prior", "--trunk-spike",
                             "--trunk-motion-prior", "--hip-rotation-prior", "--shoulder-rotation-prior", "--no-inferred-contacts", "--guess-passes",
                             "exit codes"})
        EXPECT_NE(r.out.find(word), std::string::npos) << word;
    const CliRun top = runCli({"--help"});
    EXPECT_EQ(top.exit_code, 0);
    EXPECT_NE(top.out.find("  fit "), std::string::npos) << top.out;
}

#endif  // SPORTPOSE_HAVE_CLI
