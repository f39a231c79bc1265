// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: where a limb joint lies on the camera ray of its marked point (paper section 3.3).
#ifndef OPENCV_SPORTPOSE_LIMB_RAYS_HPP
#define OPENCV_SPORTPOSE_LIMB_RAYS_HPP

#include "precomp.hpp"

namespace cv {
namespace sportpose {
namespace detail {

//! The points of a camera ray (origin + s * direction, s > 0) at a given distance from a centre.
struct RaySphereRoots
{
    int count = 0;      //!< 0: the ray passes farther than the radius; 1: tangent; 2: two roots
    Vec3d nearer;       //!< the root nearer the camera (or, with no root, the ray's closest point to the centre)
    Vec3d farther;      //!< the root farther from the camera (the same as `nearer` unless count == 2)
};

/** Intersects the ray origin + s d (d of unit length, s > 0) with the sphere |X - centre| = radius. With no
root the bone looks too long from this view: the closest point of the ray stands in for both roots, and the
body-dimension fit is left to correct the length. */
RaySphereRoots raySphere(const Vec3d& origin, const Vec3d& direction, const Vec3d& centre, double radius);

/** The point of the ray origin + s d (s > 0) at height z, or false when the ray does not reach it. */
bool rayAtHeight(const Vec3d& origin, const Vec3d& direction, double z, Vec3d& point);

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
