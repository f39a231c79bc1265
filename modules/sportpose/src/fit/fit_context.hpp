// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: what every stage of the player fit reads: the options, the joint limits, the solvers it makes.
#ifndef OPENCV_SPORTPOSE_FIT_FIT_CONTEXT_HPP
#define OPENCV_SPORTPOSE_FIT_FIT_CONTEXT_HPP

#include <limits>
#include <vector>

#include "opencv2/sportpose/player_fitter.hpp"
#include "opencv2/sportpose/skeleton.hpp"
#include "opencv2/sportpose/trunk_fitter.hpp"
#include "fit/fit_tuning.hpp"
#include "refinement/whole_body_refinement.hpp"

namespace cv {
namespace sportpose {
namespace detail {

/** The stature a body fit holds, how firmly (relative), and the spread of the trunk's proportions. With the
stature known, the trunk's size is seen at the depth the contacts and the stature pin, and a real trunk can be 20 %
off the table; with it unknown, the trunk's size is what sets the scale. */
struct StaturePrior
{
    double stature, sigma, trunk_sigma;
    bool given;  //!< the player's own stature (or a known body), not the typical one
};

//! A stature's prior for a body held as it is (a known body: PlayerFitter::fitKeyframe()).
inline StaturePrior heldBody(const BodyDimensions& body, double proportion_sigma)
{
    return {body.stature(), 1.0, proportion_sigma, true};
}

const double kNoDistance = std::numeric_limits<double>::quiet_NaN();

class FitContext
{
public:
    FitContext(const PlayerFitter::Params& params, const FitTuning& tuning, const JointLimits& limits);

    const PlayerFitter::Params params;
    const FitTuning tuning;
    const JointLimits limits;
    const Ptr<TrunkEPnPFitter> trunk;
    //! The limbs' pose prior in use (Params::use_pose_prior, Params::pose_prior); empty: none.
    const Ptr<PosePrior> pose_prior;

    /** The constrained IK of the sequence, for @p body. Its trunk is not solved again from other starts: the
    whole-body refinement follows, and a restart cost 20 solves. */
    Ptr<ConstrainedIKSkeleton> ik(const BodyDimensions& body) const;
    //! The priors of a player's body fit: its given stature, or the typical one.
    StaturePrior staturePrior(const ScenePlayer& player) const;
    /** Where each key-frame without a contact starts from the camera (detail::standDistances()), NaN elsewhere;
    only with the root's motion prior, whose assumption it shares: key-frames near in time are near in space. */
    std::vector<double> standDistances(const ScenePlayer& player, const std::vector<PinholeCamera>& cameras,
                                       const BodyDimensions& body) const;
    //! The whole-body refinement's options for a player with @p prior.
    WholeBodyOptions refinementOptions(const StaturePrior& prior, bool fit_body, double fps, int iterations) const;
};

//! The camera of each of the player's key-frames: the nearest camera key-frame's.
std::vector<PinholeCamera> keyframeCamerasOf(const ScenePlayer& player, const KeyframeCameras& cameras);
//! The solved key-frames of @p fits, in time order (their marks' frames).
std::vector<size_t> solvedInTimeOrder(const ScenePlayer& player, const std::vector<PlayerKeyframeFit>& fits);
//! Every key-frame of @p player, by address (what the refinement reads).
std::vector<const ScenePlayerKeyframe*> keyframesOf(const ScenePlayer& player);

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
