// This file is part of sportpose. Tests of the whole-body refinement's priors on the hips' and shoulders' rotation
// (FitterSettings::hip_rotation_sigma_deg, shoulder_rotation_sigma_deg) on synthetic truth: a small, noisy
// player whose knees and elbows point about where the trunk faces has the trunk's turn told better with them.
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

// The turn about the vertical, degrees in [0, 180], between the fitted and the true line from the right hip to
// the left one.
double hipLineTurnDeg(const std::vector<Vec3d>& fitted, const std::vector<Vec3d>& truth)
{
    const Vec3d a = fitted[FEATURE_L_HIP] - fitted[FEATURE_R_HIP], b = truth[FEATURE_L_HIP] - truth[FEATURE_R_HIP];
    const double turn = std::atan2(a[0] * b[1] - a[1] * b[0], a[0] * b[0] + a[1] * b[1]);
    return std::abs(turn) * 180 / CV_PI;
}

double rootRelativeError(const std::vector<Vec3d>& fitted, const std::vector<Vec3d>& truth)
{
    double sum = 0;
    for (int f = 0; f < FEATURE_COUNT; ++f)
        sum += norm((fitted[f] - fitted[FEATURE_PELVIS]) - (truth[f] - truth[FEATURE_PELVIS]));
    return sum / FEATURE_COUNT;
}

}  // namespace

TEST(Sportpose_PlayerFitter, rotationPriorsTurnThePelvisWithItsKnees)
{
    // Players 150 px tall, marked with 2 px of noise, hints beyond 3 cm and contacts: the hips span about 20 px, so
    // each key-frame's marks tell its pelvis's turn to tens of degrees. The limbs are drawn within 35 % of their
    // ranges, the hips' and shoulders' rotation within +-16 and -28..+25 degrees of neutral, the knees bent up to
    // 52: where a bent knee points says which way its pelvis faces. The key-frames are independent poses, so the
    // motion priors are off in both fits. An accuracy comparison: the Release suite only.
    if (!longTests())
        GTEST_SKIP() << "an accuracy comparison; set SPORTPOSE_LONG_TESTS=1 to run it";
    std::mt19937 rng(74);
    const JointLimits limits;
    FitterSettings with;
    with.root_acceleration_sigma = with.trunk_acceleration_sigma = 0;
    // Some trials mark no contact: guessing them (8.0 against 10.3 degrees, 64.1 against 73.4 mm) costs 2-3 times
    // the time and is not what is tested.
    with.infer_contacts = false;
    ASSERT_GT(with.hip_rotation_sigma_deg, 0);  // on by default
    ASSERT_GT(with.shoulder_rotation_sigma_deg, 0);
    FitterSettings without = with;
    without.hip_rotation_sigma_deg = without.shoulder_rotation_sigma_deg = 0;
    const Ptr<PlayerFitter> fit_with = createFitter(with), fit_without = createFitter(without);
    double turn[2] = {0, 0}, joints[2] = {0, 0};
    int n = 0;
    for (int trial = 0; trial < 10; ++trial)
    {
        SyntheticPlayer s;
        s.body = BodyDimensions(uniform(rng, 1.65, 1.9));
        s.player.id = "p";
        PinholeCamera camera;
        for (int k = 0; k < 5; ++k)
        {
            s.poses.push_back(rigidTrunkPose(s.body, limits, rng, 0.35, 5 * CV_PI / 180));
            if (k == 0)
                camera = cameraOnPlayer(s.poses[0].root_position, s.body.stature(), 150, rng);
            s.player.keyframes.push_back(markPlayer(s.body, s.poses[k], camera, 5 * k, 2.0, 0.03, 0.03, rng));
        }
        KeyframeCamera kc;
        kc.camera = camera;
        s.cameras.cameras.push_back(kc);
        const PlayerFit fits[2] = {fit_with->fit(s.player, s.cameras), fit_without->fit(s.player, s.cameras)};
        for (size_t k = 0; k < s.poses.size(); ++k)
        {
            const std::vector<Vec3d> truth = posingFeatures(s.body, s.poses[k]);
            for (int i = 0; i < 2; ++i)
            {
                ASSERT_TRUE(fits[i].keyframes[k].ok) << fits[i].keyframes[k].failure;
                turn[i] += hipLineTurnDeg(fits[i].keyframes[k].features, truth);
                joints[i] += rootRelativeError(fits[i].keyframes[k].features, truth);
            }
            ++n;
        }
    }
    for (int i = 0; i < 2; ++i)
        turn[i] /= n, joints[i] /= n;
    std::cout << "[ rotation] hips' line turned " << turn[0] << " deg off, joints " << 1000 * joints[0]
              << " mm root-relative (without the priors " << turn[1] << " deg, " << 1000 * joints[1] << " mm)"
              << std::endl;
    // Measured: 7.7 against 9.4 degrees, 67.5 against 72.2 mm (a prior, not a cure: the trials differ a lot).
    EXPECT_LT(turn[0], 0.9 * turn[1]);
    EXPECT_LT(joints[0], 0.97 * joints[1]);
}
