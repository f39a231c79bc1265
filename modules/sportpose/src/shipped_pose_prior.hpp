// This file is part of sportpose, a module in the style of OpenCV contrib.
#ifndef OPENCV_SPORTPOSE_SHIPPED_POSE_PRIOR_HPP
#define OPENCV_SPORTPOSE_SHIPPED_POSE_PRIOR_HPP

#include <opencv2/core.hpp>

namespace cv {
namespace sportpose {

class PosePrior;

namespace detail {

//! The pose prior that ships (data/pose_prior_cmu.yml.gz), as FileStorage YAML; generated at configure time.
extern const char kShippedPosePriorYaml[];

//! The shipped prior, read once and shared by the fitters, which only query it (PosePrior::createDefault()).
const Ptr<PosePrior>& shippedPosePrior();

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
