// This file is part of sportpose. FloorCalibrator::calibrateFeatures on broadcast views of a soccer pitch: the
// lines and circles in view, 6 points along each, 1 px noise.
#include <benchmark/benchmark.h>

#include <random>

#include <opencv2/calib3d.hpp>
#include <opencv2/sportpose.hpp>

using namespace cv;
using namespace cv::sportpose;

namespace {

const Size kImage(1280, 720);

// The penalty area and goal area of one end of a 105 x 68 m pitch and the touch line near it (floor coordinates).
std::vector<std::pair<Point2d, Point2d>> endLines()
{
    return {{{0, 0}, {105, 0}},         {{105, 0}, {105, 68}},       {{88.5, 13.84}, {88.5, 54.16}},
            {{88.5, 13.84}, {105, 13.84}}, {{88.5, 54.16}, {105, 54.16}}, {{99.5, 24.84}, {99.5, 43.16}},
            {{99.5, 24.84}, {105, 24.84}}, {{99.5, 43.16}, {105, 43.16}}};
}

std::vector<FloorFeatures> views()
{
    std::mt19937 rng(3);
    std::normal_distribution<double> noise(0, 1);
    std::vector<FloorFeatures> out;
    while (out.size() < 32)
    {
        const Point2d pp((kImage.width - 1) * 0.5, (kImage.height - 1) * 0.5);
        const Vec3d position(52.5, -45, 17);
        const Vec3d target(std::uniform_real_distribution<double>(80, 100)(rng),
                           std::uniform_real_distribution<double>(20, 45)(rng), 0);
        const Vec3d z = normalize(target - position), x = normalize(z.cross(Vec3d(0, 0, 1))), y = z.cross(x);
        const Matx33d R(x[0], x[1], x[2], y[0], y[1], y[2], z[0], z[1], z[2]);
        PinholeCamera cam;
        cam.fx = cam.fy = std::uniform_real_distribution<double>(2000, 4000)(rng);
        cam.cx = pp.x;
        cam.cy = pp.y;
        Rodrigues(R, cam.rvec);
        cam.tvec = -(R * position);
        FloorFeatures f;
        for (const auto& l : endLines())
        {
            std::vector<Point2d> seen;
            for (int k = 0; k <= 200; ++k)
            {
                const Point2d P = l.first + (l.second - l.first) * (k / 200.0);
                const Point2d u = cam.project(Vec3d(P.x, P.y, 0));
                if (u.x >= 0 && u.y >= 0 && u.x < kImage.width && u.y < kImage.height)
                    seen.push_back(u);
            }
            if (seen.size() < 10)
                continue;
            FloorLineFeature line{l.first, l.second, {}, ""};
            for (int m = 0; m < 6; ++m)
                line.image.push_back(seen[m * (seen.size() - 1) / 5] + Point2d(noise(rng), noise(rng)));
            f.lines.push_back(line);
        }
        if (f.lines.size() >= 5)
            out.push_back(f);
    }
    return out;
}

// Start (DLT, closed-form focal over the starts) and LM on 5-8 partly visible lines, cycling through 32 views.
void BM_FloorCalibrator_CalibrateFeatures(benchmark::State& state)
{
    static const std::vector<FloorFeatures> v = views();
    FloorCalibrator::Params params;
    params.image_size = kImage;
    params.floor_y_sign = 1;
    const Ptr<FloorCalibrator> calibrator = FloorCalibrator::create(params);
    size_t i = 0;
    for (auto _ : state)
        benchmark::DoNotOptimize(calibrator->calibrateFeatures(v[i++ % v.size()]).camera.fx);
}
BENCHMARK(BM_FloorCalibrator_CalibrateFeatures)->Unit(benchmark::kMillisecond);

}  // namespace
