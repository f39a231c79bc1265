// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: the sequence solved again with the body the refinement fitted, and refined again.
#ifndef OPENCV_SPORTPOSE_FIT_BODY_PASSES_HPP
#define OPENCV_SPORTPOSE_FIT_BODY_PASSES_HPP

#include "fit/keyframe_solve.hpp"

namespace cv {
namespace sportpose {
namespace detail {

/** The body dimensions by alternation (the paper fits them by LM around the sequence): the sequence is first solved
with the anthropometric table's body, whose bones may be too short to reach the marks' rays or long enough to place a
joint far off its parent's depth; the refinement fits the body with the poses; here each solved key-frame is solved
again by the sequence with that body, its trunk branch and limb roots kept (@p choices), from its refined pose, and
the whole sequence refined once more: the limbs placed on their rays at the refined lengths start the refinement
nearer the marks. FitTuning::body_passes times; a pass that ends above the refinement's cost it started from
(comparableCost()) by more than the marks' noise accounts for is not kept, and the passes stop there. Only with
Params::fit_body and Params::refine_whole_body. */
void solveAgainWithBody(const FitContext& ctx, const ScenePlayer& player, const std::vector<PinholeCamera>& cameras,
                        const std::vector<KeyframeChoices>& choices, PlayerFit& out, const StaturePrior& prior,
                        double fps, const ScenePlayer* told);

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
