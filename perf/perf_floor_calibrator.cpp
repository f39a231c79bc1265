// This file is part of sportpose. FloorCalibrator against cv::calibrateCamera on the same single views.
#include <benchmark/benchmark.h>

#include <opencv2/calib3d.hpp>

#include "perf_broadcast_views.hpp"

using namespace cv;
using namespace cv::sportpose;

namespace {

const std::vector<sportpose_perf::RectangleView>& views()
{
    static const std::vector<sportpose_perf::RectangleView> v = sportpose_perf::broadcastViews(64, 1.0);
    return v;
}

double median(std::vector<double> v)
{
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
}

// Closed form + LM on 4 noisy corners, cycling through the 64 views.
void BM_FloorCalibrator_Calibrate(benchmark::State& state)
{
    FloorCalibrator::Params params;
    params.image_size = views()[0].image_size;
    const Ptr<FloorCalibrator> calibrator = FloorCalibrator::create(params);
    std::vector<double> focal_error_pct;
    double lm_iterations = 0;
    size_t i = 0;
    for (auto _ : state)
    {
        const sportpose_perf::RectangleView& v = views()[i++ % views().size()];
        const FloorCalibration c = calibrator->calibrate(v.corners, v.rect_size);
        benchmark::DoNotOptimize(c.camera.fx);
        if (focal_error_pct.size() < views().size())
        {
            focal_error_pct.push_back(100 * std::abs(c.camera.fx / v.camera.fx - 1));
            lm_iterations += c.iterations;
        }
    }
    state.counters["focal_err_pct_median"] = median(focal_error_pct);
    state.counters["lm_iterations_mean"] = lm_iterations / focal_error_pct.size();
}
BENCHMARK(BM_FloorCalibrator_Calibrate);

// cv::calibrateCamera restricted to the same model (focal only, principal point fixed at the centre, square
// pixels, no distortion), started from the image width as focal guess.
void BM_Peer_CalibrateCamera_SingleView(benchmark::State& state)
{
    const std::vector<Point2d> floor = rectangleFloorPoints(views()[0].rect_size);
    std::vector<std::vector<Point3f>> object(1);
    for (const Point2d& p : floor)
        object[0].emplace_back((float)p.x, (float)p.y, 0.f);
    const int flags = CALIB_USE_INTRINSIC_GUESS | CALIB_FIX_PRINCIPAL_POINT | CALIB_FIX_ASPECT_RATIO |
                      CALIB_ZERO_TANGENT_DIST | CALIB_FIX_K1 | CALIB_FIX_K2 | CALIB_FIX_K3;
    std::vector<double> focal_error_pct;
    size_t i = 0;
    for (auto _ : state)
    {
        const sportpose_perf::RectangleView& v = views()[i++ % views().size()];
        std::vector<std::vector<Point2f>> image(1);
        for (const Point2d& p : v.corners)
            image[0].emplace_back((float)p.x, (float)p.y);
        Matx33d K(v.image_size.width, 0, v.camera.cx, 0, v.image_size.width, v.camera.cy, 0, 0, 1);
        Mat K_mat(K), dist = Mat::zeros(5, 1, CV_64F);
        std::vector<Mat> rvecs, tvecs;
        calibrateCamera(object, image, v.image_size, K_mat, dist, rvecs, tvecs, flags);
        benchmark::DoNotOptimize(K_mat.at<double>(0, 0));
        if (focal_error_pct.size() < views().size())
            focal_error_pct.push_back(100 * std::abs(K_mat.at<double>(0, 0) / v.camera.fx - 1));
    }
    state.counters["focal_err_pct_median"] = median(focal_error_pct);
}
BENCHMARK(BM_Peer_CalibrateCamera_SingleView);

}  // namespace
