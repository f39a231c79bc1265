// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "fit/limb_rays.hpp"

namespace cv {
namespace sportpose {
namespace detail {

RaySphereRoots raySphere(const Vec3d& origin, const Vec3d& d, const Vec3d& centre, double radius)
{
    RaySphereRoots r;
    const double s0 = std::max(d.dot(centre - origin), 0.0);
    const Vec3d closest = origin + s0 * d;
    const double miss2 = (centre - closest).dot(centre - closest);
    const double disc = radius * radius - miss2;
    if (!(disc >= 0))
    {
        r.nearer = r.farther = closest;
        return r;
    }
    const double half = std::sqrt(disc);
    r.count = half > 0 ? 2 : 1;
    // A root behind the camera is no root: keep the camera-side one (the camera is never inside a body).
    r.nearer = origin + std::max(s0 - half, 0.0) * d;
    r.farther = origin + (s0 + half) * d;
    return r;
}

bool rayAtHeight(const Vec3d& origin, const Vec3d& d, double z, Vec3d& point)
{
    if (std::abs(d[2]) < 1e-12)
        return false;
    const double s = (z - origin[2]) / d[2];
    if (!(s > 0))
        return false;
    point = origin + s * d;
    return true;
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
