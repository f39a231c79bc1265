// This file is part of sportpose, a module in the style of OpenCV contrib.
#ifndef OPENCV_SPORTPOSE_SKELETON_HPP
#define OPENCV_SPORTPOSE_SKELETON_HPP

#include <opencv2/core.hpp>

#include "opencv2/sportpose/body_model.hpp"
#include "opencv2/sportpose/joint_limits.hpp"

#include <map>

namespace cv {
namespace sportpose {

//! @addtogroup sportpose
//! @{

/** @brief Constrained inverse kinematics of the body model driven by the 14 posing features (paper section 3.1).

The five rules of @cite Unzueta2014, chains in the order trunk, left leg, left arm, right leg, right arm:
1. the pelvis feature places the root: the whole body moves with it rigidly;
2. the head bends the spine (lumbar, thoracic, neck and head joints);
3. the shoulders move the clavicles (within their swing limits, the paper's Fig. 4), the arms riding along;
4. wrists and ankles are end-effectors with priority over elbows and knees: analytic two-bone IK
   (@cite Tolani2000) reaches them exactly whenever the bone lengths and the elbow/knee limits allow, and
   otherwise the nearest reachable point along the same direction;
5. elbows and knees choose the swivel angle of their limb (the paper's Fig. 5), restricted to the interval in
   which the shoulder/hip stays inside its limits and the elbow/knee above the floor.
The trunk (root orientation, spine, clavicles) is solved as one over the hips, head and shoulders, because the
twist of the spine is observed only through the shoulders: targets a body meets exactly by Newton's least-norm
steps (a joint they would take past its limits held on them), the others by a small damped least-squares problem
whose iterates are projected into the joint limits. The floor: no floor point (BodyKinematics::floor_points) below Z = 0; a wrist or ankle
whose limb would go through the floor is raised and its limb solved again, and whatever still lies below (a
trunk pushed into the floor) lifts the whole body. A missing (occluded) feature leaves its part of the body as
in the initial pose. The result is always finite and feasible.
*/
class CV_EXPORTS_W ConstrainedIKSkeleton : public Algorithm
{
public:
    //! Solver options.
    struct CV_EXPORTS_W_SIMPLE Params
    {
        CV_WRAP Params() {}
        CV_PROP_RW bool use_floor = true;            //!< keep the body above Z = 0
        CV_PROP_RW int max_trunk_iterations = 60;    //!< damped least-squares iterations of the trunk at most
        CV_PROP_RW double trunk_tolerance = 1e-13;   //!< stop when the trunk residual (m) is below this
        /** The trunk is solved again from other starts (the pelvis tilted about the hips, the thorax turned towards
        the shoulders or the head, bent and turned variants) when the solve from the warm start ends farther than
        this (m, root of the summed squared feature errors) from targets that look like a body: a cold start then
        escapes local minima on the limits (test roundTripOnTheWholeRangesIsMostlyExact). It costs about 20 times
        a solve from the warm start alone, and targets with noise are never met exactly, so by default every solve
        of them restarts: 0.15 m makes such solves about 7 times faster (BM_ConstrainedIK_FullBody_NoisyTargets).
        0 (the default): whenever that solve is not exact; a value larger than any body (e.g. 1e9) turns the
        restarts off. PlayerFitter turns them off: its whole-body refinement follows every solve. */
        CV_PROP_RW double trunk_restart_above = 0;
        CV_PROP_RW int floor_retries = 4;            //!< re-solves of a limb raised above the floor at most
        CV_PROP_RW int swivel_samples = 36;          //!< samples of the swivel circle when its target is infeasible
    };

    /** @brief Creates a solver.
    @param body the body dimensions
    @param limits the joint limits
    @param params the options */
    CV_WRAP static Ptr<ConstrainedIKSkeleton> create(const BodyDimensions& body = BodyDimensions(),
                                                     const JointLimits& limits = JointLimits(),
                                                     const ConstrainedIKSkeleton::Params& params =
                                                         ConstrainedIKSkeleton::Params());

    CV_WRAP virtual BodyDimensions getBody() const = 0;                  //!< the body dimensions
    CV_WRAP virtual void setBody(const BodyDimensions& body) = 0;        //!< sets the body dimensions
    CV_WRAP virtual JointLimits getLimits() const = 0;                   //!< the joint limits
    CV_WRAP virtual void setLimits(const JointLimits& limits) = 0;       //!< sets the joint limits
    CV_WRAP virtual ConstrainedIKSkeleton::Params getParams() const = 0; //!< the options
    CV_WRAP virtual void setParams(const ConstrainedIKSkeleton::Params& params) = 0;  //!< sets the options

    /** @brief Solves a pose from the posing features.
    @param features FEATURE_COUNT world points (Vec3d/Vec3f or 14x3), PosingFeature order, metres
    @param present FEATURE_COUNT flags (uchar/int, non-zero = marked), or empty: all present. A missing feature
           keeps its part of the body as in @p initial.
    @param initial the warm start (the previous frame's pose); an empty BodyPose means the rest pose at its
           root_position
    @return the solved pose: finite, inside the joint limits and above the floor */
    CV_WRAP virtual BodyPose solve(InputArray features, InputArray present, const BodyPose& initial) const = 0;
    /** @brief Solves a pose from named features ("pelvis", "l_wrist", ...); absent names are missing features.
    An unknown name throws. */
    virtual BodyPose solve(const std::map<String, Vec3d>& features, const BodyPose& initial) const = 0;
    /** @brief Solves the limbs alone (the paper's chains 2-5, rules 4-5) on the trunk of @p initial: root,
    spine and clavicles are kept as given, and each limb is solved towards its features as solve() does once the
    trunk is solved (a limb without marks keeps its shape, inside its limits). The floor is kept by the limbs only:
    the body is not lifted. Much cheaper than solve(), whose trunk chain is an iterative fit: the way to compare
    alternative targets for one limb on a trunk solved once.
    @param features FEATURE_COUNT world points, as in solve(); the trunk's are not used
    @param present FEATURE_COUNT flags, as in solve()
    @param initial the pose whose trunk is kept, and the warm start of the limbs
    @return the pose with its limbs solved, inside their joint limits */
    CV_WRAP virtual BodyPose solveLimbs(InputArray features, InputArray present, const BodyPose& initial) const = 0;
    /** @brief The kinematic constraints applied to any pose (e.g. an interpolated one): joint limits projected,
    then the floor restored as in solve() with the pose's own features as targets. */
    CV_WRAP virtual BodyPose enforceConstraints(const BodyPose& pose) const = 0;
};

//! @}

}  // namespace sportpose
}  // namespace cv

#endif
