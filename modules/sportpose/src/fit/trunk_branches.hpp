// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: each key-frame's branch of its trunk's planar ambiguity, chosen by how well the whole body explains it.
#ifndef OPENCV_SPORTPOSE_FIT_TRUNK_BRANCHES_HPP
#define OPENCV_SPORTPOSE_FIT_TRUNK_BRANCHES_HPP

#include "fit/keyframe_solve.hpp"

namespace cv {
namespace sportpose {
namespace detail {

/** Where the image does not tell the trunk's planar solutions apart (TrunkEPnPFitter::fitCandidates()), each solved
key-frame takes the branch on which the whole body (limbs, hints, contacts, limits) is explained best: each
candidate solved and refined alone on @p body, another than the solved one kept only where it ends cheaper by
FitTuning::trunk_branch_margin (under weak perspective the whole body has a mirror image too). Only with
Params::refine_whole_body and FitTuning::choose_trunk_by_body. */
void chooseTrunkBranches(const FitContext& ctx, const ScenePlayer& player, const std::vector<PinholeCamera>& cameras,
                         const BodyDimensions& body, const StaturePrior& prior, std::vector<PlayerKeyframeFit>& fits,
                         std::vector<KeyframeChoices>& choices);

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
