// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: each refined key-frame's open limbs tried on the other sides of their depth ambiguity.
#ifndef OPENCV_SPORTPOSE_FIT_LIMB_SIDE_CHOICE_HPP
#define OPENCV_SPORTPOSE_FIT_LIMB_SIDE_CHOICE_HPP

#include "fit/fit_context.hpp"

namespace cv {
namespace sportpose {
namespace detail {

/** After the sequence's refinement, each solved key-frame's limbs are tried on the other sides of their depth
ambiguity (mirroredLimbTargets()), each start solved by the IK and refined alone on the fitted body with every term,
the pose prior's too; one that ends cheaper than the key-frame's own pose refined alone, with some joint the user left
open on its other side, replaces it. Only with a pose prior (Params::pose_prior), its refinement weight and
FitTuning::choose_limb_sides. @p told: the player as the user marked it where @p player carries guesses, or null. */
void chooseLimbSides(const FitContext& ctx, const ScenePlayer& player, const std::vector<PinholeCamera>& cameras,
                     PlayerFit& out, const StaturePrior& prior, const ScenePlayer* told);

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
