// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: the ray-sphere roots of a limb chosen jointly over a player's key-frames.
#ifndef OPENCV_SPORTPOSE_LIMB_PLACEMENT_PATH_HPP
#define OPENCV_SPORTPOSE_LIMB_PLACEMENT_PATH_HPP

#include <vector>

#include <opencv2/core.hpp>

namespace cv {
namespace sportpose {
namespace detail {

//! One way to put a limb's middle and end joints on the rays of their marks at one key-frame.
struct LimbPlacement
{
    int mid_root = 0, end_root = 0;  //!< the ray-sphere roots taken: 0 the nearer, 1 the farther
    double limit_cost = 0;           //!< metres the feasible pose must stay from these targets (0: the limits allow them)
    double prior_cost = 0;           //!< metres: the pose prior's cost of the limb so placed, weighted (0: no prior)
    bool has_mid = false, has_end = false;
    Vec3d mid, end;                  //!< the joints, relative to the limb's root joint (world axes), where present
};

/** The placement of each key-frame (given in time order) that minimises the sum of the placements' limit and prior
costs plus @p smoothness times the distance the limb's joints travel (relative to its root) from one key-frame to the
next: a dynamic programme over the key-frames, exact, linear in their number. A single view cannot tell a joint
from its mirror image about the point of its ray nearest its parent; the mirror images of a moving limb jump
between key-frames where the true limb moves on. Key-frames with no placement break the chain.
@return the chosen index into each key-frame's placements (-1 where it has none) */
std::vector<int> smoothestLimbPlacements(const std::vector<std::vector<LimbPlacement> >& keyframes, double smoothness);

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
