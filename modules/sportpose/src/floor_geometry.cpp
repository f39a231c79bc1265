// This file is part of sportpose, a module in the style of OpenCV contrib.
// Small geometric helpers around a calibrated floor: corners, the height-check pole, the horizon.
#include "precomp.hpp"
#include "floor_homography.hpp"

namespace cv {
namespace sportpose {

Vec3d FloorCalibration::floorToWorld(const Point2d& floor_point) const
{
    return Vec3d(floor_point.x, floor_y_sign * floor_point.y, 0.0);
}

namespace detail {

void rectangleFloorCorners(Size2d rect_size, Point2d corners[4])
{
    if (!(rect_size.width > 0) || !(rect_size.height > 0) || !std::isfinite(rect_size.width) ||
        !std::isfinite(rect_size.height))
        CV_Error_(Error::StsOutOfRange, ("rect_size: both sides must be positive and finite, got %g x %g",
                                         rect_size.width, rect_size.height));
    corners[0] = Point2d(0, 0);
    corners[1] = Point2d(rect_size.width, 0);
    corners[2] = Point2d(rect_size.width, rect_size.height);
    corners[3] = Point2d(0, rect_size.height);
}

}  // namespace detail

std::vector<Point2d> rectangleFloorPoints(Size2d rect_size)
{
    Point2d corners[4];
    detail::rectangleFloorCorners(rect_size, corners);
    return std::vector<Point2d>(corners, corners + 4);
}

void verticalPoleImage(const PinholeCamera& camera, const Vec3d& world_foot, double height, Point2d& foot,
                       Point2d& top)
{
    CV_CheckGE(height, 0.0, "pole height must be non-negative");
    const Vec3d base(world_foot[0], world_foot[1], 0.0);
    const Vec3d tip(world_foot[0], world_foot[1], height);
    if (!(camera.toCamera(base)[2] > 0) || !(camera.toCamera(tip)[2] > 0))
        CV_Error(Error::StsOutOfRange, "verticalPoleImage: the pole is not in front of the camera");
    foot = camera.project(base);
    top = camera.project(tip);
}

Vec3d horizonLine(const PinholeCamera& camera)
{
    // l = K^-T R e_z; floor points x satisfy l.x = -C_z / depth < 0 for a camera above the floor, so negate
    // to make the floor side positive.
    const Matx33d K_inv_T = camera.K().inv().t();
    const Matx33d R = camera.R();
    // R e_z is the world's up in the camera frame; its image-plane part is the sine of the optical axis'
    // angle to the vertical. A camera built from rvec looks straight down only up to round-off (~1e-16), so
    // an exact zero test never fires and would return a line whose direction is that round-off: below
    // 1e-12 (a horizon 1e12 focal lengths away) it is at infinity.
    if (!(std::hypot(R(0, 2), R(1, 2)) > 1e-12))
        CV_Error(ERROR_UNSOLVABLE_GEOMETRY, "horizonLine: the camera looks straight down, the horizon is at infinity");
    Vec3d l = -(K_inv_T * Vec3d(R(0, 2), R(1, 2), R(2, 2)));
    const double n = std::hypot(l[0], l[1]);
    return l * (1.0 / n);
}

}  // namespace sportpose
}  // namespace cv
