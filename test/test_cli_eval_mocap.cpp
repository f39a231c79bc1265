// This file is part of sportpose. End-to-end tests of `sportpose eval-mocap`: a short regression
// run on the trimmed CMU clip of test/data/bvh (thresholds a little looser than measured, doc/accuracy.md), and
// bad input.
#include <gtest/gtest.h>

#ifdef SPORTPOSE_HAVE_CLI

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/sportpose/scene.hpp>

#include "cli_runner.hpp"
#include "test_budget.hpp"

using namespace sportpose_test;
using nlohmann::json;

namespace {

const std::string kClip = sportpose_test::testDataDir() + "/bvh/13_32_first100.bvh";

/* The regression run: 5 frames at 25 fps (2 key-frames, 3 frames in between), hints and the scene's same-depth
marks, 1 px noise, the default broadcast camera (focal about 5760 px, player 250 px tall). Measured (Release):
rr-MPJPE 142.1 mm, key-frames 89.1, PA-MPJPE 100.9, absolute 123, pelvis 151 mm, bones 4.5 % (without the
same-depth marks, `--no-same-depth`: 153.9, 106.5, 111.1, 122, 133). Two key-frames pin the depth weakly: the
pelvis moves by decimetres between variants of the solver that the 19 clips of doc/accuracy.md tell apart. The
thresholds leave room for noise in the solver's choices, not for a broken harness or solver. */
TEST(Sportpose_CliEvalMocap, cmu_jump_excerpt_scores_within_regression_thresholds)
{
    const std::string dir = tempDir("eval_mocap");
    const std::string scene_path = dir + "/scene.json";
    const CliRun r = runCli({"eval-mocap", kClip, "--frames", "0", "4", "--keyframe-step", "4", "--hints",
                             "--noise", "1", "--seed", "1", "--write-scene", scene_path, "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json j = json::parse(r.out);
    for (const char* key : {"frames", "keyframes", "rr_mpjpe_mm", "keyframe_rr_mpjpe_mm", "pa_mpjpe_mm", "mpjpe_mm",
                            "root_error_mm", "bone_length_error_pct", "focal_error_pct", "seconds"})
        ASSERT_TRUE(j.contains(key) && j[key].is_number()) << key << " in " << r.out;
    EXPECT_EQ(j["frames"].get<int>(), 5);
    EXPECT_EQ(j["keyframes"].get<int>(), 2);
    EXPECT_LT(j["rr_mpjpe_mm"].get<double>(), 155.0);
    EXPECT_LT(j["keyframe_rr_mpjpe_mm"].get<double>(), 110.0);
    EXPECT_LT(j["pa_mpjpe_mm"].get<double>(), 115.0);
    EXPECT_LT(j["mpjpe_mm"].get<double>(), 450.0);
    EXPECT_LT(j["root_error_mm"].get<double>(), 450.0);
    EXPECT_LT(j["bone_length_error_pct"].get<double>(), 10.0);
    EXPECT_LT(j["focal_error_pct"].get<double>(), 1.5);
    // Scores are consistent with one another: PA aligns more freely than the root alone, absolute not at all.
    EXPECT_LE(j["pa_mpjpe_mm"].get<double>(), j["rr_mpjpe_mm"].get<double>() + 1e-9);
    EXPECT_GE(j["mpjpe_mm"].get<double>(), 0.5 * j["root_error_mm"].get<double>());
    EXPECT_EQ(j["setup"]["upright_prior_deg"].get<double>(), 18.0);  // the solver's default, as `sportpose fit`
    EXPECT_EQ(j["setup"]["motion_prior_ms2"].get<double>(), 5.0);
    EXPECT_EQ(j["setup"]["hip_rotation_prior_deg"].get<double>(), 17.0);
    EXPECT_EQ(j["setup"]["shoulder_rotation_prior_deg"].get<double>(), 23.0);
    EXPECT_FALSE(j["setup"]["inferred_contacts"].get<bool>());  // the contacts are marked

    // The scene the solver saw is a scene file `sportpose fit` reads: what a user marks, and nothing else.
    const cv::sportpose::Scene scene = cv::sportpose::readScene(scene_path);
    EXPECT_EQ(scene.frame_range, cv::Vec2i(0, 4));
    ASSERT_EQ(scene.players.size(), 1u);
    ASSERT_EQ(scene.players[0].keyframes.size(), 2u);
    EXPECT_EQ(scene.players[0].keyframes[1].frame, 4);
    EXPECT_EQ(scene.players[0].keyframes[0].markedCount(), 14);
    EXPECT_EQ(scene.players[0].stature, 0.0);
    EXPECT_EQ(scene.floor_keyframes.size(), 2u);
    EXPECT_EQ(scene.focal, 0.0);
    EXPECT_TRUE(scene.camera_keyframes.empty());
    const json s = json::parse(readFile(scene_path));
    EXPECT_TRUE(s["players"][0]["keyframes"][0].contains("depth_hints"));
    // With hints every joint that may carry one is answered: nearer, farther, or at its parent's depth.
    for (const cv::sportpose::ScenePlayerKeyframe& k : scene.players[0].keyframes)
        for (int f = 0; f < cv::sportpose::FEATURE_COUNT; ++f)
            if (cv::sportpose::depthHintParent(f) >= 0)
            {
                EXPECT_NE(k.depth_hints[f] != 0, k.isSameDepth(f)) << cv::sportpose::posingFeatureName(f);
            }
}

/* Automatic mode on the same excerpt (no hints, no contacts): the solver takes each key-frame's lower ankle as
on the floor (FitterSettings::infer_contacts), which pins the player's depth. Without the guess the depth is
loosely held and where it ends swings with the marks' noise (from 0.26 to 3.2 m off over seeds 1-6), so the
comparison is of means over three seeds. Measured (seeds 1-3): pelvis 181 mm off and rr-MPJPE 163 mm with the
guess; 505 mm and 237 mm without it (--no-inferred-contacts). Release suite only: six fits of about a second. */
TEST(Sportpose_CliEvalMocap, automatic_mode_guesses_the_contacts_that_pin_the_depth)
{
    if (!longTests())
        GTEST_SKIP() << "six automatic-mode fits; set SPORTPOSE_LONG_TESTS=1 to run them";
    double root_with = 0, root_without = 0, rr_with = 0, rr_without = 0;
    for (const char* seed : {"1", "2", "3"})
    {
        const std::vector<std::string> run = {"eval-mocap", kClip, "--frames", "0", "4", "--keyframe-step", "4",
                                              "--noise", "1", "--seed", seed, "--json"};
        const CliRun with = runCli(run);
        std::vector<std::string> off = run;
        off.push_back("--no-inferred-contacts");
        const CliRun without = runCli(off);
        ASSERT_EQ(with.exit_code, 0) << with.err;
        ASSERT_EQ(without.exit_code, 0) << without.err;
        const json a = json::parse(with.out), b = json::parse(without.out);
        EXPECT_TRUE(a["setup"]["inferred_contacts"].get<bool>());
        EXPECT_FALSE(b["setup"]["inferred_contacts"].get<bool>());
        EXPECT_EQ(a["setup"]["guess_passes"].get<int>(), 1);  // the solver's default, echoed
        EXPECT_LT(a["root_error_mm"].get<double>(), 250.0) << "seed " << seed;
        root_with += a["root_error_mm"].get<double>() / 3;
        root_without += b["root_error_mm"].get<double>() / 3;
        rr_with += a["rr_mpjpe_mm"].get<double>() / 3;
        rr_without += b["rr_mpjpe_mm"].get<double>() / 3;
    }
    EXPECT_LT(root_with, 0.5 * root_without);
    EXPECT_LT(rr_with, rr_without);
}

/* The same run with the capture's standing height given (--stature): a stature the user knows must not make the
fit worse than an unknown one. Regression: the fit started from the table's proportions at the given stature,
whose trunk is too long for the CMU capture, and the choices made there trapped it: rr-MPJPE 174.6 mm, key-frames
171.2 mm (unknown: 140.9 / 111.6). Starting from the stature search about the given stature: 137.6 / 97.5 mm;
with the trunk's proportions at 20 % as well (Params::given_stature_trunk_sigma): 128.9 / 91.2 mm, PA 96.6 mm,
pelvis 156 mm, bones 6.2 %, fitted stature 1.659 m against 1.656 m given. An accuracy comparison, so it runs in
the Release suite only (scripts/test sets SPORTPOSE_LONG_TESTS there). */
TEST(Sportpose_CliEvalMocap, cmu_jump_excerpt_with_the_stature_given)
{
    if (!longTests())
        GTEST_SKIP() << "an accuracy comparison; set SPORTPOSE_LONG_TESTS=1 to run it";
    const std::string dir = tempDir("eval_mocap_stature");
    const std::string scene_path = dir + "/scene.json";
    const CliRun r = runCli({"eval-mocap", kClip, "--frames", "0", "4", "--keyframe-step", "4", "--hints", "--noise",
                             "1", "--seed", "1", "--stature", "--write-scene", scene_path, "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json j = json::parse(r.out);
    EXPECT_LT(j["rr_mpjpe_mm"].get<double>(), 150.0);
    EXPECT_LT(j["keyframe_rr_mpjpe_mm"].get<double>(), 115.0);
    EXPECT_LT(j["root_error_mm"].get<double>(), 450.0);
    const double given = j["standing_height_true_m"].get<double>();
    EXPECT_NEAR(cv::sportpose::readScene(scene_path).players.at(0).stature, given, 1e-9);
    EXPECT_NEAR(j["stature_m"].get<double>(), given, 0.03 * given);
}

// --outliers moves the chosen marks by exactly their distance and leaves the others' noise as it was; --proposed
// flags every key-frame as a tool's proposal.
TEST(Sportpose_CliEvalMocap, wrong_clicks_and_proposals_are_marked_as_asked)
{
    const std::string dir = tempDir("eval_mocap_outliers");
    auto marks = [&](const std::vector<std::string>& extra, const std::string& name) {
        std::vector<std::string> args = {"eval-mocap", kClip, "--frames", "0", "8", "--keyframe-step", "4", "--noise",
                                         "1", "--seed", "3", "--write-scene", dir + "/" + name, "--json"};
        args.insert(args.end(), extra.begin(), extra.end());
        const CliRun r = runCli(args);
        EXPECT_EQ(r.exit_code, 0) << r.err;
        std::ifstream in(dir + "/" + name);
        return json::parse(in)["players"][0]["keyframes"];
    };
    const json plain = marks({}, "plain.json");
    const json wrong = marks({"--outliers", "0.5", "30", "--proposed"}, "wrong.json");
    ASSERT_EQ(plain.size(), 3u);
    ASSERT_EQ(wrong.size(), plain.size());
    int moved = 0, kept = 0;
    for (size_t k = 0; k < plain.size(); ++k)
    {
        EXPECT_FALSE(plain[k].contains("proposed"));
        EXPECT_TRUE(wrong[k].value("proposed", false));
        for (auto it = plain[k]["keypoints"].begin(); it != plain[k]["keypoints"].end(); ++it)
        {
            const json& a = it.value();
            const json& b = wrong[k]["keypoints"][it.key()];
            const double d = std::hypot(b[0].get<double>() - a[0].get<double>(), b[1].get<double>() - a[1].get<double>());
            if (d < 1e-9)
                ++kept;
            else
            {
                EXPECT_NEAR(d, 30.0, 1e-3) << it.key();
                ++moved;
            }
        }
    }
    EXPECT_GT(moved, 0);
    EXPECT_GT(kept, 0);
}

TEST(Sportpose_CliEvalMocap, bad_input_exits_2_with_one_error_line)
{
    const std::string dir = tempDir("eval_mocap_bad");
    writeFile(dir + "/not.bvh", "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n");
    struct Case
    {
        std::vector<std::string> args;
        const char* what;
    } cases[] = {
        {{"eval-mocap"}, "no clip"},
        {{"eval-mocap", dir + "/missing.bvh"}, "missing clip"},
        {{"eval-mocap", dir + "/not.bvh"}, "malformed clip"},
        {{"eval-mocap", kClip, "--bogus"}, "unknown option"},
        {{"eval-mocap", kClip, "--noise"}, "option without its value"},
        {{"eval-mocap", kClip, "--noise", "-1"}, "negative noise"},
        {{"eval-mocap", kClip, "--keyframe-step", "0"}, "zero key-frame step"},
        {{"eval-mocap", kClip, "--keyframe-step", "2.5"}, "fractional key-frame step"},
        {{"eval-mocap", kClip, "--player-height-px", "nan"}, "NaN height"},
        {{"eval-mocap", kClip, "--frames", "500", "600"}, "frames outside the clip"},
        {{"eval-mocap", kClip, "--player-height-px", "3000"}, "player too large for the picture"},
        {{"eval-mocap", kClip, kClip}, "two clips"},
        {{"eval-mocap", kClip, "--upright-prior", "90"}, "upright prior of 90 degrees"},
        {{"eval-mocap", kClip, "--hip-rotation-prior", "-3"}, "negative hip rotation prior"},
        {{"eval-mocap", kClip, "--shoulder-rotation-prior", "x"}, "shoulder rotation prior not a number"},
        {{"eval-mocap", kClip, "--motion-prior", "-5"}, "negative motion prior"},
        {{"eval-mocap", kClip, "--trunk-spike", "180"}, "trunk spike of 180 degrees"},
        {{"eval-mocap", kClip, "--trunk-motion-prior", "nan"}, "NaN trunk motion prior"},
        {{"eval-mocap", kClip, "--guess-passes", "2.5"}, "fractional guess passes"},
        {{"eval-mocap", kClip, "--guess-passes", "1", "--no-inferred-contacts"}, "guess passes, nothing to guess"},
        {{"eval-mocap", kClip, "--outliers", "1.5", "30"}, "a share of wrong clicks above 1"},
        {{"eval-mocap", kClip, "--outliers", "0.1", "-30"}, "wrong clicks a negative distance off"},
        {{"eval-mocap", kClip, "--outliers", "0.1"}, "wrong clicks without their distance"},
    };
    for (const Case& c : cases)
        expectOneErrorLine(runCli(c.args), 2, c.what);
    // No scene is left behind by a run that failed before solving.
    const CliRun r = runCli({"eval-mocap", dir + "/missing.bvh", "--write-scene", dir + "/scene.json"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_FALSE(exists(dir + "/scene.json"));
}

TEST(Sportpose_CliEvalMocap, help_exits_0_and_is_listed)
{
    const CliRun help = runCli({"eval-mocap", "--help"});
    EXPECT_EQ(help.exit_code, 0);
    EXPECT_NE(help.out.find("--keyframe-step"), std::string::npos);
    EXPECT_NE(help.out.find("--upright-prior"), std::string::npos);
    EXPECT_NE(help.out.find("--hip-rotation-prior"), std::string::npos);
    EXPECT_NE(help.out.find("--shoulder-rotation-prior"), std::string::npos);
    EXPECT_NE(help.out.find("--no-inferred-contacts"), std::string::npos);
    EXPECT_NE(help.out.find("--guess-passes"), std::string::npos);
    EXPECT_NE(help.out.find("--motion-prior"), std::string::npos);
    EXPECT_NE(help.out.find("--trunk-spike"), std::string::npos);
    EXPECT_NE(help.out.find("--trunk-motion-prior"), std::string::npos);
    const CliRun top = runCli({"--help"});
    EXPECT_NE(top.out.find("eval-mocap"), std::string::npos);
}

}  // namespace

#endif
