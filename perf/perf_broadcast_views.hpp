// This file is part of sportpose. Seeded synthetic broadcast views of a floor rectangle, for benchmarks.
#ifndef SPORTPOSE_PERF_BROADCAST_VIEWS_HPP
#define SPORTPOSE_PERF_BROADCAST_VIEWS_HPP

#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/sportpose.hpp>

namespace sportpose_perf {

struct RectangleView
{
    cv::sportpose::PinholeCamera camera;  // truth
    cv::Size image_size;
    cv::Size2d rect_size;
    std::vector<cv::Point2d> corners;     // noisy image corners c1..c4
};

// A camera at `camera_world` looking at `target_world`, image y pointing down towards the floor.
inline cv::sportpose::PinholeCamera lookAt(const cv::Vec3d& camera_world, const cv::Vec3d& target_world,
                                           double focal, cv::Size image_size)
{
    const cv::Vec3d z = cv::normalize(target_world - camera_world);
    const cv::Vec3d x = cv::normalize(z.cross(cv::Vec3d(0, 0, 1)));
    const cv::Vec3d y = z.cross(x);
    const cv::Matx33d camera_R_world(x[0], x[1], x[2], y[0], y[1], y[2], z[0], z[1], z[2]);
    cv::sportpose::PinholeCamera c;
    c.fx = c.fy = focal;
    c.cx = (image_size.width - 1) * 0.5;
    c.cy = (image_size.height - 1) * 0.5;
    cv::Rodrigues(camera_R_world, c.rvec);
    c.tvec = -(camera_R_world * camera_world);
    return c;
}

// `count` seeded broadcast-like views (1920 x 1080): camera 8-30 m high and 30-90 m from the centre of a 40 x 20 m
// rectangle seen from a random azimuth, focal set so the rectangle fills about half the width, corners with
// `noise_px` Gaussian noise.
inline std::vector<RectangleView> broadcastViews(int count, double noise_px, uint64 seed = 20140901)
{
    cv::RNG rng(seed);
    std::vector<RectangleView> views;
    const cv::Size image_size(1920, 1080);
    const cv::Size2d rect(40, 20);
    const std::vector<cv::Point2d> floor = cv::sportpose::rectangleFloorPoints(rect);
    while ((int)views.size() < count)
    {
        const double height = rng.uniform(8.0, 30.0), distance = rng.uniform(30.0, 90.0);
        const double azimuth = rng.uniform(0.0, 2 * CV_PI);
        const cv::Vec3d centre(rect.width / 2, rect.height / 2, 0);
        const cv::Vec3d position = centre + cv::Vec3d(distance * std::cos(azimuth), distance * std::sin(azimuth), height);
        const double focal = 0.5 * image_size.width * std::hypot(distance, height) / rect.width * rng.uniform(0.8, 1.6);
        RectangleView v;
        v.camera = lookAt(position, centre, focal, image_size);
        v.image_size = image_size;
        v.rect_size = rect;
        for (const cv::Point2d& p : floor)
            v.corners.push_back(v.camera.project(cv::Vec3d(p.x, p.y, 0)) +
                                cv::Point2d(rng.gaussian(noise_px), rng.gaussian(noise_px)));
        views.push_back(v);
    }
    return views;
}

}  // namespace sportpose_perf

#endif
