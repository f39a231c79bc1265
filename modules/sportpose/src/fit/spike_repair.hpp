// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: a key-frame whose trunk turns away from where its neighbours agree it is, solved again.
#ifndef OPENCV_SPORTPOSE_FIT_SPIKE_REPAIR_HPP
#define OPENCV_SPORTPOSE_FIT_SPIKE_REPAIR_HPP

#include "fit/fit_context.hpp"

namespace cv {
namespace sportpose {
namespace detail {

/** After the sequence's refinement, each key-frame whose trunk turns away from where its neighbours agree it is
(findTrunkSpikes() with FitTuning::trunk_spike_deg: a mirror image of the trunk taken for one key-frame) is solved
again from each branch of its trunk's planar ambiguity and from its neighbours' trunk, refined alone on the fitted
body, keeping the least cost plus the distance of its trunk from its neighbours' (FitTuning::trunk_spike_sigma), its
own pose included. Only with Params::refine_whole_body. */
void repairTrunkSpikes(const FitContext& ctx, const ScenePlayer& player, const std::vector<PinholeCamera>& cameras,
                       PlayerFit& out, const StaturePrior& prior);

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
