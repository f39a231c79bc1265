// This file is part of sportpose. End-to-end tests of `sportpose train-pose-prior` and of the `--pose-prior` option
// of `fit` and `eval-mocap`: a prior trained on the trimmed CMU clips of test/data/bvh, and bad input.
#include <gtest/gtest.h>

#ifdef SPORTPOSE_HAVE_CLI

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/sportpose/pose_prior.hpp>

#include "cli_runner.hpp"
#include "test_files.hpp"

namespace {

// The paths of the files in `dir` (cv::glob).
std::vector<cv::String> listFiles(const std::string& dir)
{
    std::vector<cv::String> files;
    cv::glob(dir + "/*", files, false);
    std::vector<cv::String> hidden;
    cv::glob(dir + "/.*", hidden, false);
    files.insert(files.end(), hidden.begin(), hidden.end());
    return files;
}

}  // namespace

using namespace sportpose_test;
using nlohmann::json;

namespace {

const std::string kWalk = sportpose_test::testDataDir() + "/bvh/13_32_first100.bvh";
const std::string kGolf = sportpose_test::testDataDir() + "/bvh/cmuGolf_first40.bvh";

}  // namespace

TEST(Sportpose_CliTrainPosePrior, writes_a_prior_that_fit_and_eval_mocap_read)
{
    const std::string dir = tempDir("train_pose_prior");
    const std::string prior = dir + "/prior.yml.gz";
    // 13_32 is at 120 fps: every frame (100) and the golf swing's 40 at 0.01 s.
    const CliRun train =
        runCli({"train-pose-prior", "-o", prior, "--components", "4", "--every", "0.008", kWalk, kGolf});
    ASSERT_EQ(train.exit_code, 0) << train.err;
    EXPECT_NE(train.out.find("trained on 140 poses from 2 clip(s)"), std::string::npos) << train.out;
    const cv::Ptr<cv::sportpose::PosePrior> read = cv::Algorithm::load<cv::sportpose::PosePrior>(prior);
    ASSERT_FALSE(read.empty());
    EXPECT_EQ(read->getComponents(), 4);
    EXPECT_EQ(read->getTrainingPoses(), 140);
    // Nothing but the prior is left in its folder (the temporary it was written to is renamed).
    for (const cv::String& left : listFiles(dir))
        EXPECT_EQ(left, prior) << "left behind";

    // eval-mocap solves with it (5 frames, 2 key-frames: a run of seconds) and says so. With hints: automatic mode
    // fits each player three times (its guesses of contacts), which is not what is tested, and under the sanitizers
    // took 190 s against about 60.
    const CliRun eval =
        runCli({"eval-mocap", kWalk, "--frames", "0", "5", "--hints", "--noise", "1", "--pose-prior", prior,
                "--pose-prior-weight", "0.05", "--pose-prior-refinement-weight", "0.25", "--json"});
    ASSERT_EQ(eval.exit_code, 0) << eval.err;
    const json j = json::parse(eval.out);
    EXPECT_EQ(j["setup"]["pose_prior_poses"].get<int>(), 140);
    EXPECT_DOUBLE_EQ(j["setup"]["pose_prior_weight"].get<double>(), 0.05);
    EXPECT_DOUBLE_EQ(j["setup"]["pose_prior_refinement_weight"].get<double>(), 0.25);
    EXPECT_TRUE(std::isfinite(j["rr_mpjpe_mm"].get<double>()));
    const CliRun none = runCli({"eval-mocap", kWalk, "--frames", "0", "5", "--hints", "--json"});
    ASSERT_EQ(none.exit_code, 0) << none.err;
    EXPECT_EQ(json::parse(none.out)["setup"]["pose_prior_poses"].get<int>(), 0);
}

TEST(Sportpose_CliTrainPosePrior, bad_input_exits_2_with_one_error_line)
{
    const std::string dir = tempDir("train_pose_prior_bad");
    writeFile(dir + "/not.bvh", "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n");
    writeFile(dir + "/not_a_prior.yml", "%YAML:1.0\n---\nsportpose_PosePrior:\n   components: 3\n");
    const std::string out = dir + "/prior.yml";
    struct Case
    {
        std::vector<std::string> args;
        const char* what;
    } cases[] = {
        {{"train-pose-prior", kWalk}, "no -o"},
        {{"train-pose-prior", "-o", out}, "no clip"},
        {{"train-pose-prior", "-o", out, dir + "/missing.bvh"}, "missing clip"},
        {{"train-pose-prior", "-o", out, dir + "/not.bvh"}, "malformed clip"},
        {{"train-pose-prior", "-o", out, "--components", "0", kWalk}, "no components"},
        {{"train-pose-prior", "-o", out, "--components", "2.5", kWalk}, "fractional components"},
        {{"train-pose-prior", "-o", out, "--every", "-1", kWalk}, "negative step"},
        {{"train-pose-prior", "-o", out, "--bogus", kWalk}, "unknown option"},
        {{"train-pose-prior", "-o", out, kGolf}, "too few poses (the golf clip alone, 0.1 s apart)"},
        {{"eval-mocap", kWalk, "--pose-prior", dir + "/missing.yml"}, "missing prior"},
        {{"eval-mocap", kWalk, "--pose-prior", dir + "/not_a_prior.yml"}, "a file that is no prior"},
        {{"eval-mocap", kWalk, "--pose-prior", kWalk}, "a BVH clip as the prior"},
        {{"eval-mocap", kWalk, "--pose-prior-weight", "-1"}, "negative prior weight"},
        {{"eval-mocap", kWalk, "--pose-prior-weight", "inf"}, "infinite prior weight"},
        {{"eval-mocap", kWalk, "--pose-prior-refinement-weight", "-0.5"}, "negative refinement weight"},
        {{"eval-mocap", kWalk, "--pose-prior-refinement-weight", "nan"}, "refinement weight not a number"},
        {{"train-pose-prior", "-o", dir + "/no/such/dir/p.yml", "--every", "0.008", kWalk}, "unwritable output"},
        {{"fit", dir + "/scene.json", "-o", dir + "/r.json", "--pose-prior", dir + "/missing.yml"},
         "fit, missing prior"},
    };
    for (const Case& c : cases)
        expectOneErrorLine(runCli(c.args), 2, c.what);
    EXPECT_FALSE(exists(out));
}

TEST(Sportpose_CliTrainPosePrior, a_priors_weight_without_a_prior_is_refused)
{
    // Where no prior is weighed (eval-mocap without --pose-prior, any command with --no-pose-prior) the weights
    // would be ignored without a word: the user meant a prior and got none.
    const std::string dir = tempDir("weight_without_prior");
    const std::vector<std::vector<std::string> > cases = {
        {"eval-mocap", kWalk, "--frames", "0", "5", "--pose-prior-weight", "0.2"},
        {"eval-mocap", kWalk, "--frames", "0", "5", "--pose-prior-refinement-weight", "1"},
        {"fit", dir + "/scene.json", "-o", dir + "/r.json", "--no-pose-prior", "--pose-prior-weight", "0.2"},
        {"fit", dir + "/scene.json", "-o", dir + "/r.json", "--no-pose-prior", "--pose-prior-refinement-weight", "0"},
    };
    for (const std::vector<std::string>& args : cases)
    {
        const CliRun r = runCli(args);
        expectOneErrorLine(r, 2, args[0] + " " + args[args.size() - 2]);
        EXPECT_NE(r.err.find(args[args.size() - 2] + ": needs a pose prior"), std::string::npos) << r.err;
    }
    EXPECT_FALSE(exists(dir + "/r.json"));
}

TEST(Sportpose_CliTrainPosePrior, help_exits_0_and_is_listed)
{
    const CliRun help = runCli({"train-pose-prior", "--help"});
    EXPECT_EQ(help.exit_code, 0);
    EXPECT_NE(help.out.find("--components"), std::string::npos);
    EXPECT_NE(runCli({"--help"}).out.find("train-pose-prior"), std::string::npos);
    EXPECT_NE(runCli({"fit", "--help"}).out.find("--pose-prior"), std::string::npos);
    EXPECT_NE(runCli({"eval-mocap", "--help"}).out.find("--pose-prior-weight"), std::string::npos);
    EXPECT_NE(runCli({"eval-mocap", "--help"}).out.find("--pose-prior-refinement-weight"), std::string::npos);
    EXPECT_NE(runCli({"fit", "--help"}).out.find("--pose-prior-refinement-weight"), std::string::npos);
}

#endif
