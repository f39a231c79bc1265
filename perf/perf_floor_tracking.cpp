// This file is part of sportpose. The floor tracking's cost per frame: FloorTracker::track on a pair of broadcast
// frames (blurred grass-like texture, a small pan and zoom between them), at 720p and 1080p.
#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>
#include <opencv2/sportpose.hpp>

using namespace cv;
using namespace cv::sportpose;

namespace {

// Two frames of a textured floor, the second turned and zoomed by about what one frame of a pan does.
void framePair(Size size, Mat& a, Mat& b)
{
    Mat noise(size + Size(64, 64), CV_32F);
    RNG rng(5);
    rng.fill(noise, RNG::NORMAL, 0, 1);
    GaussianBlur(noise, noise, Size(), 2.5 * size.height / 720.0);
    normalize(noise, noise, 40, 200, NORM_MINMAX);
    noise(Rect(Point(32, 32), size)).convertTo(a, CV_8U);
    const double cx = size.width * 0.5, cy = size.height * 0.5;
    const Matx33d H = Matx33d(1, 0, cx, 0, 1, cy, 0, 0, 1) * Matx33d(1.008, 0.002, 6, -0.002, 1.008, 0.5, 1e-6, 0, 1) *
                      Matx33d(1, 0, -cx, 0, 1, -cy, 0, 0, 1);
    warpPerspective(a, b, Mat(H), size, INTER_LINEAR, BORDER_REFLECT);
}

void trackPair(benchmark::State& state, Size size)
{
    Mat a, b;
    framePair(size, a, b);
    const Ptr<FloorTracker> tracker = FloorTracker::create();
    int inliers = 0;
    for (auto _ : state)
        inliers = tracker->track(a, b).inliers;
    state.counters["inliers"] = inliers;
}

void BM_FloorTracker_Track_720p(benchmark::State& state)
{
    trackPair(state, Size(1280, 720));
}
BENCHMARK(BM_FloorTracker_Track_720p)->Unit(benchmark::kMillisecond);

void BM_FloorTracker_Track_1080p(benchmark::State& state)
{
    trackPair(state, Size(1920, 1080));
}
BENCHMARK(BM_FloorTracker_Track_1080p)->Unit(benchmark::kMillisecond);

}  // namespace
