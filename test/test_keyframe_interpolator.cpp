// This file is part of sportpose. Tests of KeyframeInterpolator: key-frames reproduced, ends held, interpolated
// poses kept feasible and above the floor, the smooth mode C1 at key-frames, SLERP on cameras, balls linear.
#include <gtest/gtest.h>

#include <opencv2/sportpose/keyframe_interpolator.hpp>
#include <opencv2/sportpose/skeleton.hpp>

#include <cmath>

#include "synthetic_players.hpp"

using namespace cv;
using namespace cv::sportpose;
using namespace sportpose_test;

namespace {

KeyframeInterpolator::Params withMode(int mode, bool constraints = true)
{
    KeyframeInterpolator::Params p;
    p.mode = mode;
    p.apply_constraints = constraints;
    return p;
}

ReconstructionCamera keyCamera(int frame, double focal, const Vec3d& position, const Vec3d& target)
{
    ReconstructionCamera c;
    c.frame = frame;
    c.keyframe = true;
    c.camera = lookAtCamera(focal, Point2d(959.5, 539.5), position, target);
    return c;
}

// Cameras of a panning, dollying, zooming broadcast camera at uneven key-frames.
std::vector<ReconstructionCamera> keyCameras(const std::vector<int>& frames)
{
    std::vector<ReconstructionCamera> keys;
    for (size_t i = 0; i < frames.size(); ++i)
    {
        const double s = (double)i;
        keys.push_back(keyCamera(frames[i], 2000 + 150 * s, Vec3d(5 * s, -30 + 3 * s * s, 12 - s),
                                 Vec3d(3 * std::cos(2 * s), 4 * std::sin(1.3 * s), 1)));
    }
    return keys;
}

// Feasible player key-frames standing near one spot, as a solve would give them.
std::vector<ReconstructionPlayerFrame> keyPlayer(const BodyDimensions& body, const std::vector<int>& frames,
                                                 std::mt19937& rng)
{
    std::vector<ReconstructionPlayerFrame> keys;
    for (size_t i = 0; i < frames.size(); ++i)
    {
        ReconstructionPlayerFrame f;
        f.frame = frames[i];
        f.keyframe = true;
        f.pose = rigidTrunkPose(body, JointLimits(), rng, 0.9, 0.3);
        f.pose.root_position[0] = 1.5 * (double)i;
        f.pose.root_position[1] = (i % 2) ? 1.0 : -1.0;  // a zig-zag: linear has a corner at every key
        f.joints = posingFeatures(body, f.pose);
        f.reprojection_px = 0.5 + (double)i;
        keys.push_back(f);
    }
    return keys;
}

double rotationAngleBetween(const PinholeCamera& a, const PinholeCamera& b)
{
    const Matx33d d = a.R().t() * b.R();
    return std::acos(std::max(-1.0, std::min(1.0, 0.5 * (trace(d) - 1))));
}

// The largest change of one-frame velocity at the inner key-frames: finite differences from both sides.
template <typename Get>
double maxVelocityJump(const std::vector<int>& key_frames, int first_frame, Get position)
{
    double worst = 0;
    for (size_t k = 1; k + 1 < key_frames.size(); ++k)
    {
        const int i = key_frames[k] - first_frame;
        const Vec3d before = position(i) - position(i - 1), after = position(i + 1) - position(i);
        worst = std::max(worst, norm(after - before));
    }
    return worst;
}

}  // namespace

TEST(Sportpose_KeyframeInterpolator, keyframesAreReproducedExactlyAndEndsHeld)
{
    std::mt19937 rng(11);
    const BodyDimensions body(1.78);
    const std::vector<int> frames = {3, 8, 14};
    const std::vector<ReconstructionCamera> cams = keyCameras(frames);
    const std::vector<ReconstructionPlayerFrame> player = keyPlayer(body, frames, rng);
    std::vector<ReconstructionBallFrame> ball;
    for (int f : frames)
    {
        ReconstructionBallFrame b;
        b.frame = f;
        b.keyframe = true;
        b.position = Vec3d(f, 2 * f, 0.1 * f);
        ball.push_back(b);
    }
    const Vec2i range(0, 18);
    for (int mode : {KeyframeInterpolator::INTERPOLATION_LINEAR, KeyframeInterpolator::INTERPOLATION_SMOOTH})
    {
        SCOPED_TRACE(mode);
        const Ptr<KeyframeInterpolator> interp = KeyframeInterpolator::create(withMode(mode));
        const std::vector<ReconstructionCamera> c = interp->interpolateCameras(cams, range);
        const std::vector<ReconstructionPlayerFrame> p = interp->interpolatePlayer(player, body, range);
        const std::vector<ReconstructionBallFrame> b = interp->interpolateBall(ball, range);
        ASSERT_EQ(c.size(), 19u);
        ASSERT_EQ(p.size(), 19u);
        ASSERT_EQ(b.size(), 19u);
        for (int frame = range[0]; frame <= range[1]; ++frame)
        {
            const size_t i = (size_t)(frame - range[0]);
            EXPECT_EQ(c[i].frame, frame);
            EXPECT_EQ(p[i].frame, frame);
            EXPECT_EQ(b[i].frame, frame);
            const auto key = std::find(frames.begin(), frames.end(), frame);
            const bool is_key = key != frames.end();
            EXPECT_EQ(c[i].keyframe, is_key);
            EXPECT_EQ(p[i].keyframe, is_key);
            EXPECT_EQ(b[i].keyframe, is_key);
            // The value a frame must have exactly: its own key-frame, or the end it holds.
            int k = -1;
            if (is_key)
                k = (int)(key - frames.begin());
            else if (frame < frames.front())
                k = 0;
            else if (frame > frames.back())
                k = (int)frames.size() - 1;
            if (k < 0)
            {
                EXPECT_TRUE(std::isnan(p[i].reprojection_px));
                continue;
            }
            EXPECT_EQ(c[i].camera.rvec, cams[k].camera.rvec);
            EXPECT_EQ(c[i].camera.tvec, cams[k].camera.tvec);
            EXPECT_EQ(c[i].camera.fx, cams[k].camera.fx);
            EXPECT_EQ(p[i].pose.root_position, player[k].pose.root_position);
            EXPECT_EQ(p[i].pose.rotations, player[k].pose.rotations);
            EXPECT_EQ(p[i].joints, player[k].joints);
            if (is_key)
                EXPECT_EQ(p[i].reprojection_px, player[k].reprojection_px);
            else
                EXPECT_TRUE(std::isnan(p[i].reprojection_px));
            EXPECT_EQ(b[i].position, ball[k].position);
        }
    }
}

TEST(Sportpose_KeyframeInterpolator, interpolatedPosesAreFeasibleAndAboveTheFloor)
{
    std::mt19937 rng(5);
    const BodyDimensions body(1.70);
    const JointLimits limits;
    const std::vector<int> frames = {0, 6, 10, 17};
    const std::vector<ReconstructionPlayerFrame> keys = keyPlayer(body, frames, rng);
    for (int mode : {KeyframeInterpolator::INTERPOLATION_LINEAR, KeyframeInterpolator::INTERPOLATION_SMOOTH})
    {
        SCOPED_TRACE(mode);
        const std::vector<ReconstructionPlayerFrame> out =
            KeyframeInterpolator::create(withMode(mode))->interpolatePlayer(keys, body, Vec2i(0, 17));
        ASSERT_EQ(out.size(), 18u);
        for (const ReconstructionPlayerFrame& f : out)
        {
            SCOPED_TRACE(f.frame);
            ASSERT_EQ(f.pose.rotations.size(), (size_t)JOINT_COUNT);
            EXPECT_TRUE(limits.isFeasible(f.pose));
            const BodyKinematics kin = forwardKinematics(body, f.pose);
            for (const Vec3d& q : kin.floor_points)
                EXPECT_GE(q[2], -1e-9);
            ASSERT_EQ(f.joints.size(), (size_t)FEATURE_COUNT);
            for (int j = 0; j < FEATURE_COUNT; ++j)
                EXPECT_LT(norm(f.joints[j] - kin.features[j]), 1e-12);
        }
    }
}

// A stance: the left foot planted while the body walks 25 cm over it and the right leg swings through.
std::vector<ReconstructionPlayerFrame> stance(const BodyDimensions& body, bool contact_at_both_ends)
{
    const Ptr<ConstrainedIKSkeleton> skeleton = ConstrainedIKSkeleton::create(body);
    ReconstructionPlayerFrame a, b;
    a.frame = 0;
    b.frame = 12;
    a.keyframe = b.keyframe = true;
    a.pose = BodyPose::rest(body);
    // Heel strike: the left leg forward and the right behind, the pelvis lowered to keep both feet down.
    std::vector<Vec3d> targets = posingFeatures(body, a.pose);
    for (Vec3d& t : targets)
        t[2] -= 0.03;
    targets[FEATURE_L_KNEE] += Vec3d(0, 0.12, 0.03);
    targets[FEATURE_L_ANKLE] += Vec3d(0, 0.20, 0.03);
    targets[FEATURE_R_KNEE] += Vec3d(0, -0.08, 0.03);
    targets[FEATURE_R_ANKLE] += Vec3d(0, -0.20, 0.05);
    a.pose = skeleton->solve(targets, noArray(), a.pose);
    a.joints = posingFeatures(body, a.pose);
    // Toe-off: the body 25 cm further on, the left ankle where it was, the right leg swung ahead.
    std::vector<Vec3d> later = a.joints;
    for (Vec3d& t : later)
        t[1] += 0.25;
    later[FEATURE_L_ANKLE] = a.joints[FEATURE_L_ANKLE];
    later[FEATURE_L_KNEE] = a.joints[FEATURE_L_KNEE] + Vec3d(0, 0.15, 0);
    later[FEATURE_R_KNEE] += Vec3d(0, 0.2, 0.05);
    later[FEATURE_R_ANKLE] += Vec3d(0, 0.35, 0.08);
    b.pose = skeleton->solve(later, noArray(), a.pose);
    b.joints = posingFeatures(body, b.pose);
    a.contacts.assign(FEATURE_COUNT, 0);
    a.contacts[FEATURE_L_ANKLE] = 1;
    b.contacts = a.contacts;
    if (!contact_at_both_ends)
        b.contacts.clear();
    return {a, b};
}

TEST(Sportpose_KeyframeInterpolator, footLockingKeepsAPlantedFootWithinAMillimetre)
{
    const BodyDimensions body(1.78);
    const JointLimits limits;
    const std::vector<ReconstructionPlayerFrame> keys = stance(body, true);
    const Vec3d planted = keys[0].joints[FEATURE_L_ANKLE];
    ASSERT_LT(norm(keys[1].joints[FEATURE_L_ANKLE] - planted), 1e-6);  // the stance itself is exact
    for (int mode : {KeyframeInterpolator::INTERPOLATION_LINEAR, KeyframeInterpolator::INTERPOLATION_SMOOTH})
    {
        SCOPED_TRACE(mode);
        KeyframeInterpolator::Params params = withMode(mode);
        const std::vector<ReconstructionPlayerFrame> free =
            KeyframeInterpolator::create(params)->interpolatePlayer(keys, body, Vec2i(0, 12));
        params.foot_locking = true;
        const std::vector<ReconstructionPlayerFrame> locked =
            KeyframeInterpolator::create(params)->interpolatePlayer(keys, body, Vec2i(0, 12));
        ASSERT_EQ(locked.size(), 13u);
        double free_drift = 0, locked_drift = 0;
        for (int i = 1; i < 12; ++i)
        {
            SCOPED_TRACE(i);
            free_drift = std::max(free_drift, norm(free[i].joints[FEATURE_L_ANKLE] - planted));
            locked_drift = std::max(locked_drift, norm(locked[i].joints[FEATURE_L_ANKLE] - planted));
            EXPECT_TRUE(limits.isFeasible(locked[i].pose));
            for (const Vec3d& q : forwardKinematics(body, locked[i].pose).floor_points)
                EXPECT_GE(q[2], -1e-9);
            // The rest of the body keeps the interpolated motion.
            EXPECT_LT(norm(locked[i].joints[FEATURE_HEAD] - free[i].joints[FEATURE_HEAD]), 2e-3);
        }
        std::cout << "[ LOCK     ] planted ankle drift: " << free_drift * 1e3 << " mm interpolated, "
                  << locked_drift * 1e3 << " mm locked\n";
        EXPECT_GT(free_drift, 5e-3);  // without locking the foot slides: the test can tell
        EXPECT_LT(locked_drift, 1e-3);
    }
}

TEST(Sportpose_KeyframeInterpolator, footLockingNeedsTheContactAtBothEnds)
{
    const BodyDimensions body(1.78);
    const std::vector<ReconstructionPlayerFrame> keys = stance(body, false);
    KeyframeInterpolator::Params params;
    const std::vector<ReconstructionPlayerFrame> free =
        KeyframeInterpolator::create(params)->interpolatePlayer(keys, body, Vec2i(0, 12));
    params.foot_locking = true;
    const std::vector<ReconstructionPlayerFrame> locked =
        KeyframeInterpolator::create(params)->interpolatePlayer(keys, body, Vec2i(0, 12));
    for (size_t i = 0; i < free.size(); ++i)
        for (int f = 0; f < FEATURE_COUNT; ++f)
            EXPECT_EQ(free[i].joints[f], locked[i].joints[f]);
}

TEST(Sportpose_KeyframeInterpolator, smoothModeIsC1AtKeyframesWhereLinearIsNot)
{
    std::mt19937 rng(3);
    const BodyDimensions body(1.80);
    const std::vector<int> frames = {0, 80, 200, 260};  // uneven spacing: C1 in time, not in segment parameter
    const Vec2i range(0, 260);
    const std::vector<ReconstructionCamera> cams = keyCameras(frames);
    const std::vector<ReconstructionPlayerFrame> player = keyPlayer(body, frames, rng);
    double jump[2][2];  // [mode][camera centre, root position]
    for (int mode : {KeyframeInterpolator::INTERPOLATION_LINEAR, KeyframeInterpolator::INTERPOLATION_SMOOTH})
    {
        // The continuity is the interpolation's; the constraints may lift a body off the curve.
        const Ptr<KeyframeInterpolator> interp = KeyframeInterpolator::create(withMode(mode, false));
        const std::vector<ReconstructionCamera> c = interp->interpolateCameras(cams, range);
        const std::vector<ReconstructionPlayerFrame> p = interp->interpolatePlayer(player, body, range);
        jump[mode][0] = maxVelocityJump(frames, range[0], [&](int i) { return c[i].camera.position(); });
        jump[mode][1] = maxVelocityJump(frames, range[0], [&](int i) { return p[i].pose.root_position; });
    }
    const int L = KeyframeInterpolator::INTERPOLATION_LINEAR, S = KeyframeInterpolator::INTERPOLATION_SMOOTH;
    for (int track = 0; track < 2; ++track)
    {
        SCOPED_TRACE(track);
        EXPECT_GT(jump[L][track], 0.02);  // linear: a corner at the key-frames
        // smooth: what is left is one frame of acceleration (the finite differences are O(h^2) apart), a fraction
        // of the order of 1 / (key spacing in frames) of the linear corner
        EXPECT_LT(jump[S][track], 0.2 * jump[L][track]);
    }
}

TEST(Sportpose_KeyframeInterpolator, linearCameraTurnsBySlerpWithItsCentreOnTheSegment)
{
    const std::vector<ReconstructionCamera> keys = {keyCamera(10, 1800, Vec3d(-20, -30, 10), Vec3d(-5, 0, 0)),
                                                    keyCamera(20, 2400, Vec3d(20, -30, 14), Vec3d(8, 3, 1))};
    const std::vector<ReconstructionCamera> out =
        KeyframeInterpolator::create()->interpolateCameras(keys, Vec2i(10, 20));
    ASSERT_EQ(out.size(), 11u);
    const PinholeCamera& a = keys[0].camera;
    const PinholeCamera& b = keys[1].camera;
    const double total = rotationAngleBetween(a, b);
    ASSERT_GT(total, 0.3);
    for (int i = 1; i < 10; ++i)
    {
        SCOPED_TRACE(i);
        const double t = i / 10.0;
        const PinholeCamera& c = out[i].camera;
        EXPECT_FALSE(out[i].keyframe);
        EXPECT_NEAR(rotationAngleBetween(a, c), t * total, 1e-9);
        EXPECT_NEAR(rotationAngleBetween(c, b), (1 - t) * total, 1e-9);
        EXPECT_LT(norm(c.position() - (a.position() + t * (b.position() - a.position()))), 1e-9);
        EXPECT_NEAR(c.fx, a.fx + t * (b.fx - a.fx), 1e-9);
    }
}

TEST(Sportpose_KeyframeInterpolator, ballMovesLinearly)
{
    std::vector<ReconstructionBallFrame> keys(2);
    keys[0].frame = 2;
    keys[0].position = Vec3d(1, 2, 0.11);
    keys[1].frame = 12;
    keys[1].position = Vec3d(11, -3, 2.0);
    const std::vector<ReconstructionBallFrame> out = KeyframeInterpolator::create()->interpolateBall(keys, Vec2i(0, 14));
    ASSERT_EQ(out.size(), 15u);
    for (int frame = 0; frame <= 14; ++frame)
    {
        const double t = std::min(1.0, std::max(0.0, (frame - 2) / 10.0));
        EXPECT_LT(norm(out[frame].position - (keys[0].position + t * (keys[1].position - keys[0].position))), 1e-12)
            << frame;
    }
}

TEST(Sportpose_KeyframeInterpolator, emptyTracksStayEmptyAndBadInputThrows)
{
    const Ptr<KeyframeInterpolator> interp = KeyframeInterpolator::create();
    EXPECT_TRUE(interp->interpolateBall({}, Vec2i(0, 5)).empty());
    EXPECT_TRUE(interp->interpolatePlayer({}, BodyDimensions(), Vec2i(0, 5)).empty());
    std::vector<ReconstructionBallFrame> keys(2);
    keys[0].frame = 4;
    keys[1].frame = 4;  // repeated
    EXPECT_THROW(interp->interpolateBall(keys, Vec2i(0, 5)), cv::Exception);
    keys[1].frame = 6;
    EXPECT_THROW(interp->interpolateBall(keys, Vec2i(5, 0)), cv::Exception);
    KeyframeInterpolator::Params bad;
    bad.mode = 7;
    EXPECT_THROW(KeyframeInterpolator::create(bad), cv::Exception);
}
