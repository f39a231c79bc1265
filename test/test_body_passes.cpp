// This file is part of sportpose. The body's second passes (the sequence solved again with the refined body, and
// refined): a pass that ends far above the cost it started from is not kept.
#include <gtest/gtest.h>

#ifdef SPORTPOSE_HAVE_CLI

#include <fstream>
#include <string>

#include <opencv2/sportpose/keyframe_cameras.hpp>
#include <opencv2/sportpose/scene.hpp>

#include "cli_runner.hpp"
#include "synthetic_players.hpp"
#include "test_budget.hpp"
#include "test_paths.hpp"

using namespace cv;
using namespace cv::sportpose;
using namespace sportpose_test;

namespace {

/* A case where a body pass falls into a worse minimum: the middle 51 frames of Bandai's kick, marked as
`sportpose eval-mocap --hints` marks them (2 px of noise, seed 2, a key-frame every 5th frame), fitted with the
trunk's IK capped at 20 iterations a phase. Solved again with the body of the first refinement, three key-frames
land on another side and drag the body with them: the pelvis half as wide, the marks 3.2 px off on average against
1.4 before the pass. Kept, that pass made these key-frames 120-170 mm off; not kept, the fit stays within the
marks' noise. */
TEST(Sportpose_PlayerFitter, aBodyPassThatEndsFarAboveItsStartIsNotKept)
{
    if (!longTests())
        GTEST_SKIP() << "a whole fit of a motion-capture window; set SPORTPOSE_LONG_TESTS=1 to run it";
    const std::string clip = sharedDataDir() + "/mocap/bandai/dataset-1_kick_normal_001.bvh";
    if (!std::ifstream(clip).good())
        GTEST_SKIP() << "Bandai data (CC BY-NC, not shipped) not found at " << clip;
    const std::string scene_path = tempDir("body_passes") + "/scene.json";
    const CliRun r = runCli({"eval-mocap", clip, "--frames", "123", "173", "--seed", "2", "--hints", "--noise", "2",
                             "--keyframe-step", "5", "--player-height-px", "250", "--write-scene", scene_path});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const Scene scene = readScene(scene_path);
    ASSERT_EQ(scene.players.size(), 1u);
    FitterSettings settings;
    settings.ik_trunk_iterations = 20;
    const PlayerFit fit = createFitter(settings)->fit(scene.players[0], solveKeyframeCameras(scene));
    double sum = 0;
    int n = 0;
    for (const PlayerKeyframeFit& k : fit.keyframes)
    {
        ASSERT_TRUE(k.ok) << "key-frame " << k.frame << ": " << k.failure;
        sum += k.reprojection_px;
        ++n;
    }
    std::printf("[ body passes] marks %.2f px off on average, pelvis %.3f m wide\n", sum / n, fit.body.pelvis_width);
    // Measured: 1.29 px (3.15 with the pass kept), pelvis 0.146 m (0.079).
    EXPECT_LT(sum / n, 2.0);
    EXPECT_GT(fit.body.pelvis_width, 0.12);
}

}  // namespace

#endif
