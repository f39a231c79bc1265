// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: the derivative of PosePrior::limbCost(), for the whole-body refinement's analytic Jacobian.
#ifndef OPENCV_SPORTPOSE_POSE_PRIOR_GRADIENT_HPP
#define OPENCV_SPORTPOSE_POSE_PRIOR_GRADIENT_HPP

#include <vector>

#include "opencv2/sportpose/pose_prior.hpp"

namespace cv {
namespace sportpose {
namespace detail {

/** PosePrior::limbCost() of @p prior (made by PosePrior::create()), and into @p d_upper, @p d_lower its gradient by
the limb's two segment vectors (mid - root, end - mid) with the trunk's frame held; zero where the cost is clamped
or there is no direction to judge. */
double limbCostGradient(const PosePrior& prior, int end_feature, const std::vector<Vec3d>& features, Vec3d& d_upper,
                        Vec3d& d_lower);

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
