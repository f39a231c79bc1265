// This file is part of sportpose. Tests of the whole-body refinement's prior on the root's motion between
// key-frames (FitterSettings::root_acceleration_sigma) on synthetic truth: it leaves a steady motion alone,
// however unevenly the key-frames are spaced, and it holds key-frames without floor contacts (a jump) in line.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <opencv2/sportpose/player_fitter.hpp>

#include "synthetic_players.hpp"
#include "test_budget.hpp"

using namespace cv;
using namespace cv::sportpose;
using namespace sportpose_test;

namespace {

// Key-frames at `frames` (25 fps) of `body` in `poses`, whose roots are moved on by `velocity` (m/s) from where
// they are and raised by `lifts` (m); a camera 250 px on the player at the first; the marks with `noise_px`,
// hints beyond `hint_m` and the ankles within `contact_m` of their sole height as contacts.
SyntheticPlayer makeClip(std::mt19937& rng, const BodyDimensions& body, const std::vector<int>& frames,
                         const std::vector<BodyPose>& poses, const std::vector<double>& lifts,
                         const Vec3d& velocity, double noise_px, double hint_m, double contact_m)
{
    SyntheticPlayer c;
    c.body = body;
    c.player.id = "p";
    for (size_t k = 0; k < frames.size(); ++k)
    {
        BodyPose pose = poses[k];
        pose.root_position += velocity * (frames[k] / 25.0) + Vec3d(0, 0, lifts[k]);
        c.poses.push_back(pose);
    }
    KeyframeCamera kc;
    kc.camera = cameraOnPlayer(c.poses[0].root_position, body.stature(), 250, rng);
    c.cameras.cameras.push_back(kc);
    c.cameras.fps = 25;
    for (size_t k = 0; k < frames.size(); ++k)
        c.player.keyframes.push_back(
            markPlayer(body, c.poses[k], kc.camera, frames[k], noise_px, hint_m, contact_m, rng));
    return c;
}

// Five key-frames 0.2 s apart of a player of 1.65-1.9 m running at 3 m/s in a random direction, each pose's lower
// ankle 1 cm above its sole height (a contact on the ground) and then raised by `lifts`; 2 px of noise, hints
// beyond 3 cm, contacts within 3 cm.
SyntheticPlayer runningClip(std::mt19937& rng, const JointLimits& limits, const std::vector<double>& lifts)
{
    const BodyDimensions body(uniform(rng, 1.65, 1.9));
    std::vector<BodyPose> poses;
    for (int k = 0; k < 5; ++k)
    {
        BodyPose pose = rigidTrunkPose(body, limits, rng, 0.3, 5 * CV_PI / 180);
        const std::vector<Vec3d> features = posingFeatures(body, pose);
        const double ankle = std::min(features[FEATURE_L_ANKLE][2], features[FEATURE_R_ANKLE][2]);
        pose.root_position = Vec3d(0, 0, pose.root_position[2] + body.ankle_height + 0.01 - ankle);
        poses.push_back(pose);
    }
    const double heading = uniform(rng, -CV_PI, CV_PI);
    return makeClip(rng, body, {0, 5, 10, 15, 20}, poses, lifts,
                    3.0 * Vec3d(std::cos(heading), std::sin(heading), 0), 2.0, 0.03, 0.03);
}

}  // namespace

TEST(Sportpose_PlayerFitter, rootMotionPriorLeavesASteadyMotionAlone)
{
    // A steady motion has no acceleration: on exact marks the prior is zero at the truth, so a strict prior leaves
    // the fit as exact as none does, on key-frames spaced 3, 8 and 1 frames apart (the divided differences weigh
    // the spacing; weighed as if even, this motion would read as 125 m/s^2 and be pulled off by decimetres).
    std::mt19937 rng(61);
    FitterSettings strict = exactMarksParams(), none = strict;
    strict.root_acceleration_sigma = 1.0;
    none.root_acceleration_sigma = 0;
    const Ptr<PlayerFitter> fit_strict = createFitter(strict), fit_none = createFitter(none);
    const JointLimits limits;
    const std::vector<int> frames = {0, 3, 11, 12};
    for (int trial = 0; trial < trials(2); ++trial)
    {
        const BodyDimensions body(uniform(rng, 1.65, 1.9));
        const BodyPose start = rigidTrunkPose(body, limits, rng, 0.4, 8 * CV_PI / 180);
        SyntheticPlayer c = makeClip(rng, body, frames, std::vector<BodyPose>(4, start), std::vector<double>(4, 0.0),
                          Vec3d(2.5, -1.5, 0), 0.0, 1e-6, 0.03);
        c.player.stature = body.stature();
        const PlayerFit with = fit_strict->fit(c.player, c.cameras), without = fit_none->fit(c.player, c.cameras);
        for (size_t k = 0; k < frames.size(); ++k)
        {
            ASSERT_TRUE(with.keyframes[k].ok && without.keyframes[k].ok) << with.keyframes[k].failure;
            const Vec3d truth = posingFeatures(body, c.poses[k])[FEATURE_PELVIS];
            const double e_with = norm(with.keyframes[k].features[FEATURE_PELVIS] - truth);
            const double e_without = norm(without.keyframes[k].features[FEATURE_PELVIS] - truth);
            EXPECT_LT(e_with, e_without + 0.005) << "trial " << trial << " key-frame " << k;
            EXPECT_LT(with.keyframes[k].reprojection_px, without.keyframes[k].reprojection_px + 0.01)
                << "trial " << trial << " key-frame " << k;
            EXPECT_LT(with.keyframes[k].reprojection_px, 0.05) << "trial " << trial << " key-frame " << k;
        }
    }
}

TEST(Sportpose_PlayerFitter, rootMotionPriorHoldsAJumpInLine)
{
    // Five key-frames 0.2 s apart of a player running at 3 m/s through a jump (0.45 m high at the middle one, in
    // the air for 0.6 s: the three middle key-frames, without contacts): under a telephoto lens only their
    // apparent size places those along their lines of sight, while the contacts pin the first and the last.
    // The prior holds them in line. An accuracy comparison: the Release suite only.
    if (!longTests())
        GTEST_SKIP() << "an accuracy comparison; set SPORTPOSE_LONG_TESTS=1 to run it";
    std::mt19937 rng(62);
    const JointLimits limits;
    FitterSettings with = FitterSettings(), without = with;
    without.root_acceleration_sigma = 0;
    ASSERT_GT(with.root_acceleration_sigma, 0);  // on by default
    const Ptr<PlayerFitter> fit_with = createFitter(with), fit_without = createFitter(without);
    const double g = 9.81, peak = 0.45;
    std::vector<double> lifts;
    for (int k = 0; k < 5; ++k)
        lifts.push_back(std::max(0.0, peak - 0.5 * g * std::pow(0.2 * (k - 2), 2)));  // 0, 0.25, 0.45, 0.25, 0
    double error_with = 0, error_without = 0;
    const int n = 4;
    for (int trial = 0; trial < n; ++trial)
    {
        const SyntheticPlayer c = runningClip(rng, limits, lifts);
        for (const Ptr<PlayerFitter>& fitter : {fit_with, fit_without})
        {
            const PlayerFit fit = fitter->fit(c.player, c.cameras);
            for (int k = 1; k <= 3; ++k)
            {
                ASSERT_TRUE(fit.keyframes[k].ok) << fit.keyframes[k].failure;
                const Vec3d truth = posingFeatures(c.body, c.poses[k])[FEATURE_PELVIS];
                const double e = norm(fit.keyframes[k].features[FEATURE_PELVIS] - truth);
                (fitter == fit_with ? error_with : error_without) += e / (3 * n);
            }
        }
    }
    std::cout << "[ jump    ] the airborne key-frames' pelvis off by " << 1000 * error_with
              << " mm (without the prior " << 1000 * error_without << ")" << std::endl;
    EXPECT_LT(error_with, 0.6 * error_without);
    EXPECT_LT(error_with, 0.25);
}

TEST(Sportpose_PlayerFitter, aKeyframeInTheAirStartsWhereItsNeighboursOnTheFloorStand)
{
    // Five key-frames 0.2 s apart of a player running at 3 m/s, the first 0.3 m in the air (a landing): the root
    // motion prior ties it to its neighbours only at its one side, and its apparent size alone placed it metres
    // off, where the refinement kept it with its trunk turned to fit (eval-mocap, Bandai run 2, seed 4: 6.2 m
    // short, 74 degrees off). It starts on the line of the distances its neighbours stand at on their contacts
    // (detail::standDistances()), and the repair of a trunk spike, which refines it alone, holds its root near
    // where the whole sequence put it: before either, 1.6 m off on average and 6.2 m at worst; with the start
    // alone 1.5 and 5.7 m (the repair slid it metres nearer); with both 57 mm and 115 mm.
    // An accuracy figure: the Release suite only.
    if (!longTests())
        GTEST_SKIP() << "an accuracy figure; set SPORTPOSE_LONG_TESTS=1 to run it";
    std::mt19937 rng(63);
    const JointLimits limits;
    const Ptr<PlayerFitter> fitter = createFitter();
    const std::vector<double> lifts = {0.3, 0, 0, 0, 0};
    const int n = 4;
    double error = 0, worst = 0;
    for (int trial = 0; trial < n; ++trial)
    {
        const SyntheticPlayer c = runningClip(rng, limits, lifts);
        ASSERT_FALSE(c.player.keyframes[0].contacts[FEATURE_L_ANKLE] || c.player.keyframes[0].contacts[FEATURE_R_ANKLE]);
        const PlayerFit fit = fitter->fit(c.player, c.cameras);
        ASSERT_TRUE(fit.keyframes[0].ok) << fit.keyframes[0].failure;
        const Vec3d truth = posingFeatures(c.body, c.poses[0])[FEATURE_PELVIS];
        const double e = norm(fit.keyframes[0].features[FEATURE_PELVIS] - truth);
        error += e / n;
        worst = std::max(worst, e);
    }
    std::cout << "[ landing ] the first key-frame's pelvis off by " << 1000 * error << " mm on average, at worst "
              << 1000 * worst << std::endl;
    EXPECT_LT(worst, 0.3);
}
