// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: the whole-body refinement as the fit's stages use it: the whole sequence, or one key-frame alone, and
// a refined pose made final (feet levelled, the marks scored).
#ifndef OPENCV_SPORTPOSE_FIT_SEQUENCE_REFINEMENT_HPP
#define OPENCV_SPORTPOSE_FIT_SEQUENCE_REFINEMENT_HPP

#include <functional>
#include <vector>

#include "fit/fit_context.hpp"

namespace cv {
namespace sportpose {
namespace detail {

/** Every solved key-frame of @p fits refined together (refineWholeBody()), with the body when @p fit_body, for at
most @p iterations (0: FitTuning::refinement_iterations), to FitTuning::refinement_tolerance or, when @p interim (a
refinement the sequence is solved again after), to FitTuning::interim_tolerance. Where it fails (a joint behind the
camera), the fits and the body are left as they were. @p told: the player as the user marked it where @p kfs carry
guesses, or null. */
void refineSequence(const FitContext& ctx, const std::vector<const ScenePlayerKeyframe*>& kfs,
                    const std::vector<PinholeCamera>& cameras, std::vector<PlayerKeyframeFit>& fits,
                    BodyDimensions& body, const StaturePrior& prior, bool fit_body, double fps,
                    const ScenePlayer* told, int iterations = 0, bool interim = false);

/** The refinement's cost of @p fits without its prior towards the start (WholeBodyOptions::prior_towards_start):
what compares fits reached from different starts. */
double comparableCost(const FitContext& ctx, const std::vector<const ScenePlayerKeyframe*>& kfs,
                      const std::vector<PinholeCamera>& cameras, const std::vector<PlayerKeyframeFit>& fits,
                      const BodyDimensions& body, const StaturePrior& prior, double fps, const ScenePlayer* told);

/** Key-frame @p kf refined alone with @p body held (@p options without fit_body), from and into @p pose; returns
the final cost. Its root is held near @p root_anchor with spread @p root_anchor_sigma when that is > 0. Throws as
refineWholeBody() does. @p told as in refineSequence(). */
double refinedAlone(const FitContext& ctx, const ScenePlayerKeyframe& kf, const PinholeCamera& camera,
                    const BodyDimensions& body, const WholeBodyOptions& options, BodyPose& pose,
                    const ScenePlayerKeyframe* told = nullptr, double root_anchor_sigma = 0,
                    const Vec3d& root_anchor = Vec3d());

/** A pose as the refinement left it made final in @p f: the feet levelled within the ankles' limits, the limbs of
a foot that still dips solved again, the marks scored. False when a joint ends up behind the camera or the fit is not
finite. @p floor_ik: made at first need. */
bool finishRefinedPose(const FitContext& ctx, const ScenePlayerKeyframe& kf, const PinholeCamera& camera,
                       const BodyDimensions& body, PlayerKeyframeFit& f, Ptr<ConstrainedIKSkeleton>& floor_ik);

/** Of @p count starts for key-frame @p kf, each made by @p make (into the fit it is given; false: no such start)
and refined by @p refine (from and into the pose; returns the cost it ends at), the one that ends cheapest and below
@p own_cost, made final by finishRefinedPose(); not ok where none does. A start whose making or refinement throws is
not taken. The starts are made and refined on OpenCV's threads: @p make and @p refine must not share what they write. */
PlayerKeyframeFit cheapestStart(const FitContext& ctx, const ScenePlayerKeyframe& kf, const PinholeCamera& camera,
                                const BodyDimensions& body, size_t count, double own_cost,
                                const std::function<bool(size_t, PlayerKeyframeFit&)>& make,
                                const std::function<double(BodyPose&)>& refine, Ptr<ConstrainedIKSkeleton>& floor_ik);

/** metres: how far a key-frame refined alone after the sequence's refinement (a trunk spike's repair, the choice of
limb sides) may move its root from where that refinement put it. Alone, nothing but its size holds a key-frame without
a contact along its line of sight; the root's motion prior holds it within about 0.1 m of its neighbours' line in the
middle of a sequence and 0.2 m at an end. */
const double kAloneRootSigma = 0.2;

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
