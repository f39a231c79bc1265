// This file is part of sportpose. Property tests of the trunk spikes (FitterSettings::trunk_spike_deg): the
// trunk frame, which key-frames are spikes (a turn away and back while the neighbours agree; never a steady turn),
// and the prior that weighs a spike's candidates.
#include <gtest/gtest.h>

#include <random>

#include <opencv2/sportpose/body_model.hpp>
#include <opencv2/sportpose/interpolation.hpp>

#include "synthetic_players.hpp"
#include "fit/trunk_spikes.hpp"

using namespace cv;
using namespace cv::sportpose;
using namespace cv::sportpose::detail;
using namespace sportpose_test;

namespace {

const double kDeg = CV_PI / 180;

// The posing features of the rest body turned by `heading` about the vertical (and `lean` about X first), at `at`.
std::vector<Vec3d> turnedBody(const BodyDimensions& body, double heading, double lean = 0, Vec3d at = Vec3d(2, 3, 1))
{
    BodyPose pose = BodyPose::rest(body);
    pose.setRootOrientation(
        quaternionProduct(axisAngleQuaternion(Vec3d(0, 0, 1), heading), axisAngleQuaternion(Vec3d(1, 0, 0), lean)));
    pose.root_position = at;
    return posingFeatures(body, pose);
}

}  // namespace

TEST(Sportpose_TrunkSpikes, trunkFrameOfTheRestTrunkIsItsPelvisFrame)
{
    // In the rest pose the hips and shoulders lie along the pelvis frame's X and the shoulders above the pelvis:
    // the trunk frame is the root orientation, wherever the body is and however it is turned.
    std::mt19937 rng(3);
    const BodyDimensions body(1.8);
    for (int i = 0; i < 20; ++i)
    {
        const Vec3d axis = normalize(Vec3d(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1)));
        BodyPose pose = BodyPose::rest(body);
        pose.setRootOrientation(axisAngleQuaternion(axis, uniform(rng, 0, CV_PI)));
        pose.root_position = Vec3d(uniform(rng, -20, 20), uniform(rng, -20, 20), uniform(rng, 0, 2));
        EXPECT_LT(rotationAngle(trunkFrame(posingFeatures(body, pose)), pose.rootOrientation()), 1e-9);
    }
}

TEST(Sportpose_TrunkSpikes, aTurnAwayAndBackIsASpikeASteadyTurnIsNot)
{
    const BodyDimensions body(1.75);
    const double spike = 40 * kDeg;
    // A steady turn of 150 degrees a second (6 a frame) over unevenly spaced key-frames: none, however fast.
    {
        std::vector<std::vector<Vec3d> > f;
        const std::vector<int> frames = {0, 5, 15, 20, 30};
        for (int frame : frames)
            f.push_back(turnedBody(body, 6 * kDeg * frame));
        EXPECT_TRUE(findTrunkSpikes(f, frames, spike).empty());
    }
    // One key-frame turned 80 degrees away from neighbours that agree: that one, and it alone.
    {
        std::vector<std::vector<Vec3d> > f;
        const std::vector<int> frames = {0, 5, 10, 15, 20};
        for (int k = 0; k < 5; ++k)
            f.push_back(turnedBody(body, 5 * kDeg * k + (k == 2 ? 80 * kDeg : 0), 0, Vec3d(0.3 * k, 0, 1)));
        const std::vector<TrunkSpike> s = findTrunkSpikes(f, frames, spike);
        ASSERT_EQ(s.size(), 1u);
        EXPECT_EQ(s[0].at, 2u);
        EXPECT_EQ(s[0].before, 1u);
        EXPECT_EQ(s[0].after, 3u);
        EXPECT_NEAR(s[0].t, 0.5, 1e-12);
        EXPECT_EQ(s[0].prior_scale, 1.0);
        EXPECT_NEAR(s[0].deviation, 80 * kDeg, 1e-6);
        EXPECT_LT(rotationAngle(s[0].expected, trunkFrame(turnedBody(body, 10 * kDeg))), 1e-6);
        // A lean away is a turn too (the trunk's planar mirror image leans the other way).
        f[2] = turnedBody(body, 10 * kDeg, 50 * kDeg);
        ASSERT_EQ(findTrunkSpikes(f, frames, spike).size(), 1u);
        // Below the angle: none.
        f[2] = turnedBody(body, 10 * kDeg + 35 * kDeg);
        EXPECT_TRUE(findTrunkSpikes(f, frames, spike).empty());
    }
    // Neighbours farther apart than the key-frame is from their midpoint: a fast motion, not a spike. (The first
    // key-frame, 100 degrees from its neighbour where the next gap turns 20, is an end's spike: below.)
    {
        const std::vector<int> frames = {0, 5, 10};
        const std::vector<std::vector<Vec3d> > f = {turnedBody(body, 0), turnedBody(body, 100 * kDeg, 0),
                                                    turnedBody(body, 120 * kDeg)};
        for (const TrunkSpike& s : findTrunkSpikes(f, frames, spike))
            EXPECT_NE(s.at, 1u);
        const std::vector<std::vector<Vec3d> > g = {turnedBody(body, 0), turnedBody(body, 100 * kDeg, 0),
                                                    turnedBody(body, 170 * kDeg)};
        EXPECT_TRUE(findTrunkSpikes(g, frames, spike).empty());
    }
    // The first and the last key-frame, against their one neighbour: a flip away from two that agree is a spike,
    // with both neighbours its neighbour; nothing in fewer than 3.
    {
        const std::vector<int> frames = {0, 5, 10, 15};
        std::vector<std::vector<Vec3d> > f = {turnedBody(body, 150 * kDeg), turnedBody(body, 5 * kDeg),
                                              turnedBody(body, 10 * kDeg), turnedBody(body, 15 * kDeg)};
        std::vector<TrunkSpike> s = findTrunkSpikes(f, frames, spike);
        ASSERT_EQ(s.size(), 1u);
        EXPECT_EQ(s[0].at, 0u);
        EXPECT_EQ(s[0].before, 1u);
        EXPECT_EQ(s[0].after, 1u);
        EXPECT_EQ(s[0].t, 0.0);
        EXPECT_EQ(s[0].prior_scale, 2.0);  // one neighbour, which may itself be wrong: held a quarter as firmly
        EXPECT_NEAR(s[0].deviation, 145 * kDeg, 1e-6);
        EXPECT_LT(rotationAngle(s[0].expected, trunkFrame(f[1])), 1e-12);
        f[3] = turnedBody(body, 10 * kDeg, -120 * kDeg);  // the last too: a trunk thrown on its back
        s = findTrunkSpikes(f, frames, spike);
        ASSERT_EQ(s.size(), 2u);
        EXPECT_EQ(s[1].at, 3u);
        EXPECT_EQ(s[1].before, 2u);
        EXPECT_EQ(s[1].after, 2u);
        EXPECT_TRUE(findTrunkSpikes({f[0], f[1]}, {0, 5}, spike).empty());
    }
    // An end that turns on as its neighbours turn is no spike, however fast, and with the gaps uneven: 8 degrees a
    // frame, 80 over the first gap (10 frames) after 40 over the next (5), 120 over the last (15).
    {
        const std::vector<int> frames = {0, 10, 15, 30};
        std::vector<std::vector<Vec3d> > f;
        for (int frame : frames)
            f.push_back(turnedBody(body, 8 * kDeg * frame));
        EXPECT_TRUE(findTrunkSpikes(f, frames, spike).empty());
        // More than twice what the neighbours' rate gives over the gap (2 x 80): the first key-frame is a spike.
        f[0] = turnedBody(body, 80 * kDeg + 170 * kDeg);
        const std::vector<TrunkSpike> s = findTrunkSpikes(f, frames, spike);
        ASSERT_EQ(s.size(), 1u);
        EXPECT_EQ(s[0].at, 0u);
        f[0] = turnedBody(body, 80 * kDeg + 150 * kDeg);
        EXPECT_TRUE(findTrunkSpikes(f, frames, spike).empty());
    }
}

TEST(Sportpose_TrunkSpikes, priorIsZeroBetweenTheNeighboursAndGrowsWithTheTurn)
{
    const BodyDimensions body(1.75);
    // Root positions do not count: the prior is on the trunk's shape and turn relative to its pelvis.
    const std::vector<Vec3d> before = turnedBody(body, 0, 0, Vec3d(0, 0, 1)),
                             after = turnedBody(body, 20 * kDeg, 0, Vec3d(1, 0, 1));
    const double t = 0.25;
    // Linear interpolation of the relative positions is not quite a turn of 5 degrees: a few millimetres.
    EXPECT_LT(trunkSpikePrior(turnedBody(body, 5 * kDeg, 0, Vec3d(7, 7, 1)), before, after, t, 0.1), 1e-3);
    EXPECT_EQ(trunkSpikePrior(before, before, before, 0.6, 0.1), 0.0);
    double last = 0;
    for (double turn : {20.0, 40.0, 80.0, 160.0})
    {
        const double p = trunkSpikePrior(turnedBody(body, (5 + turn) * kDeg), before, after, t, 0.1);
        EXPECT_GT(p, last) << turn;
        last = p;
    }
    // In units of sigma: half the spread, four times the cost.
    const std::vector<Vec3d> turned = turnedBody(body, 60 * kDeg);
    EXPECT_NEAR(trunkSpikePrior(turned, before, after, t, 0.05), 4 * trunkSpikePrior(turned, before, after, t, 0.1),
                1e-9);
    EXPECT_THROW(trunkSpikePrior(turned, before, after, t, 0.0), cv::Exception);
}
