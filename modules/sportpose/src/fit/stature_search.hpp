// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: where the body fit starts: the stature at which the anthropometric table explains the marks best.
#ifndef OPENCV_SPORTPOSE_FIT_STATURE_SEARCH_HPP
#define OPENCV_SPORTPOSE_FIT_STATURE_SEARCH_HPP

#include "fit/fit_context.hpp"

namespace cv {
namespace sportpose {
namespace detail {

/** The body's scale and the trunk's depth trade off, and root choices made at a wrong scale trap the refinement: a
golden-section search over the stature of the table's proportions (1.2 to 2.3 m, to 0.5 % of it), each key-frame
solved afresh at each (on at most FitTuning::stature_keyframes of them, spread over the sequence), under a prior of
FitTuning::stature_sigma about @p prior, starts it near the scale the marks tell (the floor contacts are what make it
observable). A key-frame in the air stands where its size says here, not where its neighbours do: at a held depth
the table's body of each stature makes its pose's size vote on the scale, and a jump's tuck is no table pose. */
double searchStature(const FitContext& ctx, const ScenePlayer& player, const std::vector<PinholeCamera>& cameras,
                     double prior);

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
