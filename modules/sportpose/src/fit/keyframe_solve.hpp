// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: one key-frame solved by the paper's sequence (section 3.3): the trunk as a rigid body, each limb joint on
// its ray at one bone length from its parent, then the constrained IK on those targets.
#ifndef OPENCV_SPORTPOSE_FIT_KEYFRAME_SOLVE_HPP
#define OPENCV_SPORTPOSE_FIT_KEYFRAME_SOLVE_HPP

#include <array>
#include <vector>

#include "fit/fit_context.hpp"
#include "fit/limb_placement_path.hpp"

namespace cv {
namespace sportpose {
namespace detail {

/** Which ray-sphere root each limb joint took (0 nearer, 1 farther), and the trunk's branch: what a key-frame solved
again keeps, so that the result is a smooth function of the body. */
struct KeyframeChoices
{
    std::array<int, FEATURE_COUNT> root{};
    TrunkFit trunk;              //!< after the contacts' depth correction
    std::vector<Vec3d> targets;  //!< the IK targets: trunk features, limb joints on their rays
    std::vector<uchar> present;
    //! Per limb (kPlacedLimbs order), every placement of its joints that was considered, with its limit cost.
    std::array<std::vector<LimbPlacement>, 4> placements;
};

/** One key-frame. With @p fixed, the trunk is refined from its stored pose and the roots are those stored;
otherwise everything is chosen afresh and written to @p chosen (when not null), the trunk refined from
@p trunk_branch if given (another branch of its planar ambiguity). A key-frame without a floor contact stands at
@p stand_distance from the camera where that is finite (FitContext::standDistances()). With @p held_trunk (the
FEATURE_COUNT features of a pose), its trunk's features are the trunk's targets as they are, and only the limbs are
placed again. Never throws: a failure is reported in the result. */
PlayerKeyframeFit solveKeyframe(const FitContext& ctx, const ScenePlayerKeyframe& kf, const PinholeCamera& camera,
                                const BodyDimensions& body, const BodyPose& initial, const KeyframeChoices* fixed,
                                KeyframeChoices* chosen, const TrunkFit* trunk_branch = nullptr,
                                double stand_distance = kNoDistance, const std::vector<Vec3d>* held_trunk = nullptr);

//! The residual of every marked key-point of a solved key-frame (out.features set) and their mean.
void scoreReprojection(const ScenePlayerKeyframe& kf, const PinholeCamera& camera, PlayerKeyframeFit& out);

//! A key-frame that could not be solved: why, and nothing half-solved left in it.
void markFailed(const cv::Exception& e, PlayerKeyframeFit& out);

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
