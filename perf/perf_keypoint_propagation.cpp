// This file is part of sportpose. What carrying a player's 14 marks over 5 frames costs (the annotator's proposal
// for a key-frame 5 frames on, at 25 fps): propagateSkeleton and, beside it, propagateKeypoints (each joint alone),
// on the synthetic walking figures of the accuracy figures (640 x 480, figures 180 px tall).
#include <benchmark/benchmark.h>

#include <opencv2/sportpose/keypoint_propagation.hpp>

#include "synthetic_video.hpp"

using namespace cv;
using namespace cv::sportpose;

namespace {

const sportpose_test::SyntheticVideo& walkingClip()
{
    static const sportpose_test::SyntheticVideo video = [] {
        sportpose_test::SyntheticVideoSpec spec;
        spec.stride_hz = 0.9;
        spec.thigh_swing_deg = 22;
        spec.frames = 6;
        return sportpose_test::renderSyntheticVideo(spec, 1000);
    }();
    return video;
}

void BM_PropagateSkeleton_Player_5Frames(benchmark::State& state)
{
    const sportpose_test::SyntheticVideo& v = walkingClip();
    std::vector<Point2f> carried;
    std::vector<uchar> status;
    for (auto _ : state)
        propagateSkeleton(v.frames, v.truth[0][0], posingFeatureBones(), carried, status);
    state.counters["carried"] = countNonZero(status);
}
BENCHMARK(BM_PropagateSkeleton_Player_5Frames)->Unit(benchmark::kMillisecond);

void BM_PropagateKeypoints_Player_5Frames(benchmark::State& state)
{
    const sportpose_test::SyntheticVideo& v = walkingClip();
    std::vector<Point2f> carried;
    std::vector<uchar> status;
    for (auto _ : state)
        propagateKeypoints(v.frames, v.truth[0][0], carried, status);
    state.counters["carried"] = countNonZero(status);
}
BENCHMARK(BM_PropagateKeypoints_Player_5Frames)->Unit(benchmark::kMillisecond);

}  // namespace
