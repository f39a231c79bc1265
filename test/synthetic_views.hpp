// This file is part of sportpose. Test helper: synthetic cameras looking at a floor rectangle (synthetic truth).
//
// Every camera is posed in the world frame of doc/formats.md (Z up, floor Z = 0). A view holds the rectangle's corners
// c1..c4 in floor coordinates (a, b) and in the world, with the world point of (a, b) being
// (a, floor_y_sign * b, 0) exactly as FloorCalibration::floorToWorld defines it, so a calibrator given the
// view's image corners must give back the view's camera.
#ifndef SPORTPOSE_TEST_SYNTHETIC_VIEWS_HPP
#define SPORTPOSE_TEST_SYNTHETIC_VIEWS_HPP

#include <cmath>
#include <random>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/sportpose.hpp>

namespace sportpose_test {

//! A camera of @p focal pixels at world point @p position looking at @p target, rolled by @p roll radians about
//! its optical axis (positive roll turns the image clockwise). World Z is up; the image's v axis points down.
inline cv::sportpose::PinholeCamera lookAtCamera(double focal, const cv::Point2d& principal_point,
                                                 const cv::Vec3d& position, const cv::Vec3d& target,
                                                 double roll = 0.0)
{
    const cv::Vec3d z = cv::normalize(target - position);
    // Looking straight up or down, "right" is taken along world X.
    cv::Vec3d x = z.cross(cv::Vec3d(0, 0, 1));
    x = cv::norm(x) > 1e-12 ? cv::normalize(x) : cv::Vec3d(1, 0, 0);
    cv::Vec3d y = z.cross(x);
    const double c = std::cos(roll), s = std::sin(roll);
    const cv::Vec3d xr = c * x + s * y, yr = -s * x + c * y;
    const cv::Matx33d camera_R_world(xr[0], xr[1], xr[2], yr[0], yr[1], yr[2], z[0], z[1], z[2]);
    cv::sportpose::PinholeCamera cam;
    cam.fx = cam.fy = focal;
    cam.cx = principal_point.x;
    cam.cy = principal_point.y;
    cv::Vec3d rvec;
    cv::Rodrigues(camera_R_world, rvec);
    cam.rvec = rvec;
    cam.tvec = -(camera_R_world * position);
    return cam;
}

//! One synthetic image of a floor rectangle.
struct SyntheticView
{
    cv::sportpose::PinholeCamera camera;  //!< the truth, in the rectangle-attached world frame
    cv::Size image_size;
    cv::Size2d rect_size;                 //!< |c1c2| x |c1c4|, metres
    int floor_y_sign = 1;                 //!< +1: c1..c4 counter-clockwise seen from above
    std::vector<cv::Point2d> floor_corners;  //!< c1..c4 in floor coordinates (a, b)
    std::vector<cv::Vec3d> world_corners;    //!< c1..c4 in the world
    std::vector<cv::Point2d> image_corners;  //!< c1..c4 as the camera sees them, noise-free

    cv::Vec3d floorToWorld(const cv::Point2d& p) const { return cv::Vec3d(p.x, floor_y_sign * p.y, 0.0); }
    //! Noise-free images of floor points (a, b).
    std::vector<cv::Point2d> project(const std::vector<cv::Point2d>& floor_points) const
    {
        std::vector<cv::Point2d> out;
        for (const cv::Point2d& p : floor_points)
            out.push_back(camera.project(floorToWorld(p)));
        return out;
    }
};

//! Completes a view from its camera, rectangle and orientation.
inline SyntheticView makeView(const cv::sportpose::PinholeCamera& camera, cv::Size image_size, cv::Size2d rect,
                              int floor_y_sign)
{
    SyntheticView v;
    v.camera = camera;
    v.image_size = image_size;
    v.rect_size = rect;
    v.floor_y_sign = floor_y_sign;
    v.floor_corners = cv::sportpose::rectangleFloorPoints(rect);
    for (const cv::Point2d& p : v.floor_corners)
        v.world_corners.push_back(v.floorToWorld(p));
    v.image_corners = v.project(v.floor_corners);
    return v;
}

//! Ranges of a random broadcast-like view (defaults: the main camera of a field sport).
struct BroadcastRanges
{
    cv::Size image_size = cv::Size(1920, 1080);
    double focal_min = 1000, focal_max = 9000;       //!< pixels
    double height_min = 5, height_max = 40;          //!< camera above the floor, metres
    double distance_min = 20, distance_max = 120;    //!< horizontal distance to the rectangle's centre, metres
    double max_rect_a = 40, max_rect_b = 20;         //!< the rectangle is at most this big, metres
    double max_roll = 3.0 * CV_PI / 180;             //!< radians
    double aim_jitter = 0.1;                         //!< aim point offset from the centre, fraction of the size
    //! Corners must project inside the image grown by this fraction of its size on every side.
    double image_margin = 0.05;
    /** When > 0, the camera looks at the rectangle from this range of angles (radians) between the optical
    axis and the floor normal instead of from height/distance: a near-fronto-parallel view. */
    double tilt_min = 0, tilt_max = 0;
    int floor_y_sign = 0;         //!< +1 or -1: the corner order of every view; 0: random
    /** True: the rectangle is exactly max_rect_a x max_rect_b in every view (views that do not show it whole
    are drawn again) instead of a random size shrunk to fit. */
    bool fixed_rect = false;
};

inline double uniform(std::mt19937& rng, double lo, double hi)
{
    return std::uniform_real_distribution<double>(lo, hi)(rng);
}

//! True when every point is inside the image grown by @p margin (a fraction of its size) on every side.
inline bool insideImage(const std::vector<cv::Point2d>& points, cv::Size size, double margin)
{
    for (const cv::Point2d& p : points)
        if (p.x < -margin * size.width || p.x > (1 + margin) * size.width - 1 || p.y < -margin * size.height ||
            p.y > (1 + margin) * size.height - 1)
            return false;
    return true;
}

/** A random view of a rectangle of at most max_rect_a x max_rect_b, shrunk until all its corners are inside
the image (with the margin). Corner order (floor_y_sign) is random unless the ranges fix it. The principal point is the image centre
((W - 1) / 2, (H - 1) / 2), FloorCalibrator's default. */
inline SyntheticView randomBroadcastView(std::mt19937& rng, const BroadcastRanges& r = BroadcastRanges())
{
    const cv::Point2d pp((r.image_size.width - 1) * 0.5, (r.image_size.height - 1) * 0.5);
    for (int draw = 0;; ++draw)
    {
        CV_Assert(draw < 100000 && "randomBroadcastView: the ranges admit no view that shows the rectangle");
        const double f = uniform(rng, r.focal_min, r.focal_max);
        const int sign = r.floor_y_sign ? r.floor_y_sign : (std::uniform_int_distribution<int>(0, 1)(rng) ? 1 : -1);
        double a = r.max_rect_a, b = r.max_rect_b;
        if (!r.fixed_rect)
        {
            a *= uniform(rng, 0.5, 1.0);
            b *= uniform(rng, 0.5, 1.0);
        }
        const double azimuth = uniform(rng, 0, 2 * CV_PI);
        const cv::Vec3d dir(std::cos(azimuth), std::sin(azimuth), 0);
        double distance, height;
        if (r.tilt_max > 0)
        {
            // Seen from slant range `range` at angle `tilt` off the vertical.
            const double tilt = uniform(rng, r.tilt_min, r.tilt_max);
            const double range = uniform(rng, r.height_min, r.height_max) / std::cos(tilt);
            distance = range * std::sin(tilt);
            height = range * std::cos(tilt);
        }
        else
        {
            distance = uniform(rng, r.distance_min, r.distance_max);
            height = uniform(rng, r.height_min, r.height_max);
        }
        const double jitter_a = uniform(rng, -r.aim_jitter, r.aim_jitter);
        const double jitter_b = uniform(rng, -r.aim_jitter, r.aim_jitter);
        const double roll = uniform(rng, -r.max_roll, r.max_roll);
        // Shrink the rectangle about its centre (the camera keeps its place relative to the centre) until it fits.
        for (int shrink = 0; shrink < (r.fixed_rect ? 1 : 60); ++shrink, a *= 0.9, b *= 0.9)
        {
            const cv::Vec3d centre(a / 2, sign * b / 2, 0);
            const cv::Vec3d aim = centre + cv::Vec3d(jitter_a * a, sign * jitter_b * b, 0);
            const cv::Vec3d position = centre + distance * dir + cv::Vec3d(0, 0, height);
            const SyntheticView v =
                makeView(lookAtCamera(f, pp, position, aim, roll), r.image_size, cv::Size2d(a, b), sign);
            bool in_front = true;
            for (const cv::Vec3d& X : v.world_corners)
                in_front = in_front && v.camera.toCamera(X)[2] > 0;
            if (!in_front)
                break;
            if (insideImage(v.image_corners, r.image_size, r.image_margin))
            {
                // A rectangle smaller than a few dozen pixels is no broadcast view: draw again.
                if (cv::norm(v.image_corners[0] - v.image_corners[2]) > 0.1 * r.image_size.height &&
                    cv::norm(v.image_corners[1] - v.image_corners[3]) > 0.1 * r.image_size.height)
                    return v;
                break;
            }
        }
    }
}

//! @p points with independent Gaussian noise of @p sigma pixels on each coordinate.
inline std::vector<cv::Point2d> addNoise(const std::vector<cv::Point2d>& points, double sigma, std::mt19937& rng)
{
    std::normal_distribution<double> n(0.0, sigma);
    std::vector<cv::Point2d> out;
    for (const cv::Point2d& p : points)
        out.emplace_back(p.x + n(rng), p.y + n(rng));
    return out;
}

}  // namespace sportpose_test

#endif
