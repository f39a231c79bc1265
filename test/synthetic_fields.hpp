// This file is part of sportpose. Test helper: the floor features a user would mark on a synthetic view of a
// field template (synthetic truth): up to N points along the part of each line and circle that is in view.
#ifndef SPORTPOSE_TEST_SYNTHETIC_FIELDS_HPP
#define SPORTPOSE_TEST_SYNTHETIC_FIELDS_HPP

#include <random>
#include <vector>

#include <opencv2/sportpose.hpp>
#include <opencv2/sportpose/field_template.hpp>

#include "test_paths.hpp"

namespace sportpose_test {

//! A shipped field template (samples/data/fields/NAME.json).
inline cv::sportpose::FieldTemplate shippedField(const std::string& name)
{
    return cv::sportpose::readFieldTemplate(testDataDir() + "/../../samples/data/fields/" + name + ".json");
}

//! Whether floor point (a, b) is seen by @p camera inside @p size (floor_y_sign +1), and where.
inline bool seen(const cv::sportpose::PinholeCamera& camera, const cv::Size& size, const cv::Point2d& floor,
                 cv::Point2d& image)
{
    const cv::Vec3d X(floor.x, floor.y, 0);
    if (!(camera.toCamera(X)[2] > 0))
        return false;
    image = camera.project(X);
    return image.x >= 0 && image.y >= 0 && image.x <= size.width - 1 && image.y <= size.height - 1;
}

//! Up to @p n points evenly spread over the visible samples of a curve given as floor points.
inline std::vector<cv::Point2d> visiblePoints(const cv::sportpose::PinholeCamera& camera, const cv::Size& size,
                                              const std::vector<cv::Point2d>& curve, int n)
{
    std::vector<cv::Point2d> visible;
    for (const cv::Point2d& p : curve)
    {
        cv::Point2d u;
        if (seen(camera, size, p, u))
            visible.push_back(u);
    }
    std::vector<cv::Point2d> out;
    if (visible.size() < 2)
        return out;
    const int m = std::min<int>(n, (int)visible.size());
    for (int k = 0; k < m; ++k)
        out.push_back(visible[(size_t)std::lround(k * (visible.size() - 1.0) / (m - 1))]);
    return out;
}

/** The features of @p field seen by @p camera (world = floor coordinates, floor_y_sign +1): up to @p n points
along every line and circle of which at least @p min_points are in view, with Gaussian noise of @p sigma pixels. */
inline cv::sportpose::FloorFeatures fieldFeatures(const cv::sportpose::FieldTemplate& field,
                                                  const cv::sportpose::PinholeCamera& camera, const cv::Size& size,
                                                  int n, double sigma, std::mt19937& rng, int min_points = 2)
{
    std::normal_distribution<double> noise(0.0, sigma);
    const auto noisy = [&](std::vector<cv::Point2d> v) {
        for (cv::Point2d& p : v)
            p += cv::Point2d(noise(rng), noise(rng));
        return v;
    };
    cv::sportpose::FloorFeatures f;
    for (const cv::sportpose::FieldLine& l : field.lines)
    {
        std::vector<cv::Point2d> curve;
        for (int k = 0; k <= 400; ++k)
            curve.push_back(l.a + (l.b - l.a) * (k / 400.0));
        const std::vector<cv::Point2d> image = visiblePoints(camera, size, curve, n);
        if ((int)image.size() >= std::max(2, min_points))
            f.lines.push_back(cv::sportpose::FloorLineFeature{l.a, l.b, noisy(image), l.name});
    }
    for (const cv::sportpose::FieldCircle& c : field.circles)
    {
        std::vector<cv::Point2d> curve;
        for (int k = 0; k < 720; ++k)
            curve.push_back(c.centre + c.radius * cv::Point2d(std::cos(k * CV_PI / 360), std::sin(k * CV_PI / 360)));
        const std::vector<cv::Point2d> image = visiblePoints(camera, size, curve, n);
        if ((int)image.size() >= std::max(2, min_points))
            f.circles.push_back(cv::sportpose::FloorCircleFeature{c.centre, c.radius, noisy(image), c.name});
    }
    return f;
}

//! Mean image distance between two cameras' projections of the floor grid (1 m) that @p truth sees.
inline double floorGridError(const cv::sportpose::PinholeCamera& truth, const cv::sportpose::PinholeCamera& camera,
                             const cv::Size& size, const cv::Size2d& extent, double step = 1.0)
{
    double sum = 0;
    int n = 0;
    for (double a = 0; a <= extent.width + 1e-9; a += step)
        for (double b = 0; b <= extent.height + 1e-9; b += step)
        {
            cv::Point2d u;
            if (!seen(truth, size, cv::Point2d(a, b), u))
                continue;
            sum += cv::norm(camera.project(cv::Vec3d(a, b, 0)) - u);
            ++n;
        }
    return n ? sum / n : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace sportpose_test

#endif
