// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: the paper's fit of the body dimensions: Levenberg-Marquardt over them, the sequence inside.
#ifndef OPENCV_SPORTPOSE_FIT_BODY_FIT_HPP
#define OPENCV_SPORTPOSE_FIT_BODY_FIT_HPP

#include "fit/keyframe_solve.hpp"

namespace cv {
namespace sportpose {
namespace detail {

/** The body dimensions by cv::LMSolver (paper section 3.3) over the solved key-frames of @p fits: the residuals are
the reprojection of every mark by the sequence solved with the body (its trunk branches and limb roots @p choices
held, so that the residual is smooth), in units of the point noise, and the body's priors (proportions, stature);
forward differences in the segments' log-lengths, at most @p iterations. The fit's path without the whole-body
refinement (Params::refine_whole_body off), whose joint estimate replaces it otherwise. Returns @p body where the
LM fails. */
BodyDimensions fitBodyAroundSequence(const FitContext& ctx, const ScenePlayer& player,
                                     const std::vector<PinholeCamera>& cameras,
                                     const std::vector<PlayerKeyframeFit>& fits,
                                     const std::vector<KeyframeChoices>& choices, const BodyDimensions& body,
                                     int iterations);

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
