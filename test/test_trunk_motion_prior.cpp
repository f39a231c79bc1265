// This file is part of sportpose. Tests of the whole-body refinement's prior on the trunk's motion between
// key-frames (FitterSettings::trunk_acceleration_sigma) on synthetic truth: a steady turn is left nearly
// alone, and the turn of a small player's noisy trunk is held in line with its neighbours'.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <vector>

#include <opencv2/sportpose/player_fitter.hpp>

#include "synthetic_players.hpp"
#include "test_budget.hpp"

using namespace cv;
using namespace cv::sportpose;
using namespace sportpose_test;

namespace {

// A player turning about the vertical at `turn_rate` (rad/s) while walking on at 1.5 m/s, its limbs as `start`
// has them, at key-frames `frames` (25 fps); the camera `height_px` on the player at the first; marks with
// `noise_px`, hints beyond 3 cm, the ankles within 3 cm of their sole height as contacts.
SyntheticPlayer turningClip(std::mt19937& rng, const BodyDimensions& body, const BodyPose& start,
                            const std::vector<int>& frames, double turn_rate, double height_px, double noise_px)
{
    SyntheticPlayer c;
    c.body = body;
    c.player.id = "p";
    for (int frame : frames)
    {
        const double t = frame / 25.0;
        BodyPose pose = start;
        pose.setRootOrientation(quaternionProduct(axisAngleQuaternion(Vec3d(0, 0, 1), turn_rate * t),
                                                  start.rootOrientation()));
        pose.root_position += Vec3d(1.5 * t, 0, 0);
        standOnFloor(body, pose);
        c.poses.push_back(pose);
    }
    KeyframeCamera kc;
    kc.camera = cameraOnPlayer(c.poses[0].root_position, body.stature(), height_px, rng);
    c.cameras.cameras.push_back(kc);
    c.cameras.fps = 25;
    for (size_t k = 0; k < frames.size(); ++k)
        c.player.keyframes.push_back(markPlayer(body, c.poses[k], kc.camera, frames[k], noise_px, 0.03, 0.03, rng));
    return c;
}

// The mean distance (metres) of the shoulders and hips from their truth, relative to the pelvis (the prior's
// points but the head, whose neck the marks hold apart), over the key-frames.
double trunkError(const PlayerFit& fit, const SyntheticPlayer& c)
{
    double sum = 0;
    int n = 0;
    for (size_t k = 0; k < c.poses.size(); ++k)
    {
        EXPECT_TRUE(fit.keyframes[k].ok) << fit.keyframes[k].failure;
        if (!fit.keyframes[k].ok)
            continue;
        const std::vector<Vec3d> truth = posingFeatures(c.body, c.poses[k]);
        const std::vector<Vec3d>& fitted = fit.keyframes[k].features;
        for (int f : {FEATURE_L_SHOULDER, FEATURE_R_SHOULDER, FEATURE_L_HIP, FEATURE_R_HIP})
        {
            sum += norm((fitted[f] - fitted[FEATURE_PELVIS]) - (truth[f] - truth[FEATURE_PELVIS]));
            ++n;
        }
    }
    return n ? sum / n : 1e9;
}

// The mean distance (metres) of the second differences over consecutive key-frames of the shoulders and hips
// relative to the pelvis from their truth's: how far the fitted trunk's motion is from a steady turn's, which is what
// the prior holds (the trunk's position at each key-frame is what its own marks hold).
double trunkAccelerationError(const PlayerFit& fit, const SyntheticPlayer& c)
{
    std::vector<std::vector<Vec3d> > fitted, truth;
    for (size_t k = 0; k < c.poses.size(); ++k)
    {
        if (!fit.keyframes[k].ok)
            return 1e9;
        const std::vector<Vec3d> t = posingFeatures(c.body, c.poses[k]);
        const std::vector<Vec3d>& f = fit.keyframes[k].features;
        std::vector<Vec3d> a, b;
        for (int q : {FEATURE_L_SHOULDER, FEATURE_R_SHOULDER, FEATURE_L_HIP, FEATURE_R_HIP})
        {
            a.push_back(f[q] - f[FEATURE_PELVIS]);
            b.push_back(t[q] - t[FEATURE_PELVIS]);
        }
        fitted.push_back(a);
        truth.push_back(b);
    }
    double sum = 0;
    int n = 0;
    for (size_t k = 1; k + 1 < fitted.size(); ++k)
        for (size_t q = 0; q < fitted[k].size(); ++q)
        {
            sum += norm((fitted[k + 1][q] - 2 * fitted[k][q] + fitted[k - 1][q]) -
                        (truth[k + 1][q] - 2 * truth[k][q] + truth[k - 1][q]));
            ++n;
        }
    return n ? sum / n : 1e9;
}

}  // namespace

TEST(Sportpose_PlayerFitter, trunkMotionPriorLeavesASteadyTurnNearlyAlone)
{
    // A trunk turning at 90 deg/s accelerates its shoulders towards the spine axis by r w^2 (0.4 m/s^2, a fifth of
    // the default spread): on exact marks the prior may pull the fit by a millimetre or two, not more, and not at
    // all without the turn.
    std::mt19937 rng(71);
    FitterSettings strict = exactMarksParams(), none = strict;
    none.trunk_acceleration_sigma = 0;
    const Ptr<PlayerFitter> fit_strict = createFitter(strict), fit_none = createFitter(none);
    const JointLimits limits;
    for (int trial = 0; trial < trials(2); ++trial)
    {
        const BodyDimensions body(uniform(rng, 1.65, 1.9));
        const BodyPose start = rigidTrunkPose(body, limits, rng, 0.3, 5 * CV_PI / 180);
        // The still trunk in the Release suite only (the sanitizer build's budget).
        const std::vector<double> turn_rates = longTests() ? std::vector<double>{0.0, CV_PI / 2}
                                                           : std::vector<double>{CV_PI / 2};
        for (double turn_rate : turn_rates)
        {
            SyntheticPlayer c = turningClip(rng, body, start, {0, 5, 10, 15}, turn_rate, 250, 0.0);
            c.player.stature = body.stature();
            const PlayerFit with = fit_strict->fit(c.player, c.cameras), without = fit_none->fit(c.player, c.cameras);
            const double e_with = trunkError(with, c), e_without = trunkError(without, c);
            EXPECT_LT(e_with, e_without + (turn_rate > 0 ? 0.005 : 0.001)) << "trial " << trial << " turn " << turn_rate;
            for (const PlayerKeyframeFit& k : with.keyframes)
                EXPECT_LT(k.reprojection_px, turn_rate > 0 ? 0.5 : 0.05) << "trial " << trial << " frame " << k.frame;
        }
    }
}

TEST(Sportpose_PlayerFitter, trunkMotionPriorHoldsANoisyTurnInLine)
{
    // Seven key-frames 0.2 s apart of a player 150 px tall turning at 60 deg/s, marked with 2 px of noise: its
    // hips span about 20 px and its shoulders 35, so each key-frame alone sees the trunk's turn within tens of
    // degrees, while the turn is steady. With the prior the fitted trunk moves from key-frame to key-frame as the
    // steady turn does (its second differences near the truth's); where it stands at each key-frame is what that
    // key-frame's noisy marks say, with or without the prior (over 16 trials 54.0 against 53.9 mm; the prior's
    // gain in accuracy is measured on motion capture, doc/accuracy.md). An accuracy comparison: the Release suite
    // only.
    if (!longTests())
        GTEST_SKIP() << "an accuracy comparison; set SPORTPOSE_LONG_TESTS=1 to run it";
    std::mt19937 rng(72);
    const JointLimits limits;
    FitterSettings with = FitterSettings();
    ASSERT_GT(with.trunk_acceleration_sigma, 0);  // on by default
    // The clip marks no contacts; guessing them doubles the time and is not what is tested.
    with.infer_contacts = false;
    FitterSettings without = with;
    without.trunk_acceleration_sigma = 0;
    const Ptr<PlayerFitter> fit_with = createFitter(with), fit_without = createFitter(without);
    double motion_with = 0, motion_without = 0, error_with = 0, error_without = 0;
    const int n = 4;
    for (int trial = 0; trial < n; ++trial)
    {
        const BodyDimensions body(uniform(rng, 1.65, 1.9));
        const BodyPose start = rigidTrunkPose(body, limits, rng, 0.3, 5 * CV_PI / 180);
        const SyntheticPlayer c = turningClip(rng, body, start, {0, 5, 10, 15, 20, 25, 30}, CV_PI / 3, 150, 2.0);
        const PlayerFit a = fit_with->fit(c.player, c.cameras), b = fit_without->fit(c.player, c.cameras);
        motion_with += trunkAccelerationError(a, c) / n;
        motion_without += trunkAccelerationError(b, c) / n;
        error_with += trunkError(a, c) / n;
        error_without += trunkError(b, c) / n;
    }
    std::cout << "[ turn    ] the trunk's second differences off by " << 1000 * motion_with << " mm (without the prior "
              << 1000 * motion_without << "); shoulders and hips relative to the pelvis off by " << 1000 * error_with
              << " mm (without " << 1000 * error_without << ")" << std::endl;
    // Measured: 31 mm against 79 (and 41 against 97 over 16 trials, lower on each).
    EXPECT_LT(motion_with, 0.6 * motion_without);
}
