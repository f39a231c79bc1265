// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: the Levenberg-Marquardt of refineFeatureViews.
#ifndef OPENCV_SPORTPOSE_FLOOR_FEATURE_LM_HPP
#define OPENCV_SPORTPOSE_FLOOR_FEATURE_LM_HPP

#include "floor_feature_views_callback.hpp"

namespace cv {
namespace sportpose {
namespace detail {

/** Minimises FeatureViewsCallback's residuals from `param` (in place): one view by the fixed-size LM of
floor_single_view_lm.hpp (cv::LMSolver's rules); several by variable projection, cv::LMSolver over the parameters
the views share and each view's own refined alone inside it, where the views' own parameters are a block of 3, 4,
6 or 7; else cv::LMSolver on the whole problem at once. Returns what cv::LMSolver::run would: the iterations, or
-max_iterations when it stopped on the cap. */
int runFeatureViewsLM(const Ptr<FeatureViewsCallback>& cb, Mat& param, int max_iterations);

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
