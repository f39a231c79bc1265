// This file is part of sportpose. KeyframeInterpolator filling a clip: one player, 1000 frames from 50 key-frames,
// the constraints re-applied to every in-between frame (the benchmark); beside it the same fill without
// the constraints (the interpolation's own cost), the smooth mode, and foot locking on a walk.
#include <benchmark/benchmark.h>

#include <opencv2/sportpose/keyframe_interpolator.hpp>
#include <opencv2/sportpose/skeleton.hpp>

#include <cmath>
#include <random>

using namespace cv;
using namespace cv::sportpose;

namespace {

const int kKeyframes = 50, kFrames = 1000;

// Feasible key poses of a player crossing the floor: limbs anywhere in the middle 60 % of their ranges, the
// lowest point of the body on the floor, left ankle marked as a contact on every other pair of key-frames.
std::vector<ReconstructionPlayerFrame> keyframes(const BodyDimensions& body)
{
    const JointLimits limits;
    std::mt19937 rng(2024);
    std::uniform_real_distribution<double> u(-0.6, 0.6);
    std::vector<ReconstructionPlayerFrame> keys;
    for (int k = 0; k < kKeyframes; ++k)
    {
        ReconstructionPlayerFrame f;
        f.frame = k * (kFrames - 1) / (kKeyframes - 1);
        f.keyframe = true;
        f.pose = BodyPose::rest(body);
        for (int j = JOINT_L_CLAVICLE; j < JOINT_COUNT; ++j)
        {
            const JointLimit& l = limits.joints[j];
            const double mid_twist = 0.5 * (l.twist[0] + l.twist[1]), half_twist = 0.5 * (l.twist[1] - l.twist[0]);
            Vec3d c(0, 0, mid_twist + u(rng) * half_twist);
            if (l.type != JointLimit::HINGE)
            {
                c[0] = (u(rng) > 0 ? l.swing1[1] : -l.swing1[0]) * std::abs(u(rng));
                c[1] = (u(rng) > 0 ? l.swing2[1] : -l.swing2[0]) * std::abs(u(rng));
            }
            f.pose.setRotation(j, l.compose(c));
        }
        f.pose = limits.project(f.pose);  // the clavicles' and shoulders' limits are not boxes in these coordinates
        f.pose.root_position = Vec3d(0.4 * k, 0.3 * std::sin(0.7 * k), f.pose.root_position[2]);
        double lowest = 1e9;
        for (const Vec3d& p : forwardKinematics(body, f.pose).floor_points)
            lowest = std::min(lowest, p[2]);
        f.pose.root_position[2] -= lowest;
        f.joints = posingFeatures(body, f.pose);
        f.contacts.assign(FEATURE_COUNT, 0);
        f.contacts[FEATURE_L_ANKLE] = (k / 2) % 2 == 0;
        keys.push_back(f);
    }
    return keys;
}

void run(benchmark::State& state, int mode, bool constraints, bool foot_locking)
{
    const BodyDimensions body(1.8);
    const std::vector<ReconstructionPlayerFrame> keys = keyframes(body);
    KeyframeInterpolator::Params params;
    params.mode = mode;
    params.apply_constraints = constraints;
    params.foot_locking = foot_locking;
    const Ptr<KeyframeInterpolator> interpolator = KeyframeInterpolator::create(params);
    for (auto _ : state)
    {
        const std::vector<ReconstructionPlayerFrame> frames =
            interpolator->interpolatePlayer(keys, body, Vec2i(0, kFrames - 1));
        benchmark::DoNotOptimize(frames.data());
    }
    state.counters["frames_per_s"] = benchmark::Counter(double(kFrames), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_Interpolate_Player_1000Frames(benchmark::State& state)
{
    run(state, KeyframeInterpolator::INTERPOLATION_LINEAR, true, false);
}
BENCHMARK(BM_Interpolate_Player_1000Frames)->Unit(benchmark::kMillisecond);

void BM_Interpolate_Player_1000Frames_NoConstraints(benchmark::State& state)
{
    run(state, KeyframeInterpolator::INTERPOLATION_LINEAR, false, false);
}
BENCHMARK(BM_Interpolate_Player_1000Frames_NoConstraints)->Unit(benchmark::kMillisecond);

void BM_Interpolate_Player_1000Frames_Smooth(benchmark::State& state)
{
    run(state, KeyframeInterpolator::INTERPOLATION_SMOOTH, true, false);
}
BENCHMARK(BM_Interpolate_Player_1000Frames_Smooth)->Unit(benchmark::kMillisecond);

void BM_Interpolate_Player_1000Frames_SmoothFootLocking(benchmark::State& state)
{
    run(state, KeyframeInterpolator::INTERPOLATION_SMOOTH, true, true);
}
BENCHMARK(BM_Interpolate_Player_1000Frames_SmoothFootLocking)->Unit(benchmark::kMillisecond);

}  // namespace
