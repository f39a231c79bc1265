// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "precomp.hpp"

#include "opencv2/sportpose/ball.hpp"

namespace cv {
namespace sportpose {

Vec3d ballPosition(const PinholeCamera& camera, const Point2d& image, bool has_ground, const Point2d& ground)
{
    if (!std::isfinite(image.x) || !std::isfinite(image.y) ||
        (has_ground && (!std::isfinite(ground.x) || !std::isfinite(ground.y))))
        CV_Error(Error::StsBadArg, "ballPosition: the marked points must be finite");
    if (!has_ground)
        return camera.floorPoint(image);
    const Vec3d foot = camera.floorPoint(ground);
    const Vec3d centre = camera.position(), d = camera.rayDirection(image);
    // Closest points of the ray centre + s d and the vertical foot + h e_z: the 2 x 2 normal equations
    // [1, -d_z; -d_z, 1] [s; h] = [d.(foot - centre); -(foot - centre)_z].
    const Vec3d w = foot - centre;
    const double det = 1.0 - d[2] * d[2];
    // A camera looking straight down the vertical sees no height: the ball is put on the floor.
    if (!(det > 1e-12))
        return foot;
    const double s = (d.dot(w) - d[2] * w[2]) / det;
    const double h = d[2] * s - w[2];
    return foot + Vec3d(0, 0, std::max(h, 0.0));
}

}  // namespace sportpose
}  // namespace cv
