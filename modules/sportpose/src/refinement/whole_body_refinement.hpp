// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: the whole-body refinement of a player's key-frames in the image (every joint angle, the root pose
// and the body dimensions together, under the joint limits).
#ifndef OPENCV_SPORTPOSE_WHOLE_BODY_REFINEMENT_HPP
#define OPENCV_SPORTPOSE_WHOLE_BODY_REFINEMENT_HPP

#include <vector>

#include "opencv2/sportpose/body_model.hpp"
#include "opencv2/sportpose/camera.hpp"
#include "opencv2/sportpose/joint_limits.hpp"
#include "opencv2/sportpose/pose_prior.hpp"
#include "opencv2/sportpose/scene.hpp"

namespace cv {
namespace sportpose {
namespace detail {

//! One key-frame of the refinement.
struct WholeBodyKeyframe
{
    const ScenePlayerKeyframe* marks = nullptr;  //!< what the user marked (not owned)
    /** The key-frame as the user marked it where `marks` also carries depth hints the pose prior guessed (null:
    `marks` are the user's own). Which limbs the pose prior weighs is told by these (WholeBodyOptions::pose_prior). */
    const ScenePlayerKeyframe* told = nullptr;
    PinholeCamera camera;                        //!< the key-frame's camera
    BodyPose pose;                               //!< in: the start; out: the refined pose (feasible)
    /** Where the root is held, under an isotropic Gaussian of this spread in metres (0: not held): what a
    refinement of the whole sequence, which a key-frame refined alone does not see, has placed it by. */
    double root_anchor_sigma = 0;
    Vec3d root_anchor;                           //!< see root_anchor_sigma
};

//! Options (the PlayerFitter::Params meaning).
struct WholeBodyOptions
{
    bool fit_body = true;            //!< refine the body dimensions too (else they stay as given)
    double point_sigma_px = 2.0;     //!< key-point noise
    //! the noise of a proposed key-frame's marks (ScenePlayerKeyframe::proposed) as a multiple of point_sigma_px
    double proposed_sigma_scale = 2.0;
    /** Huber's threshold of a mark's reprojection error, in units of its noise: beyond it the mark pulls with a
    constant force rather than one growing with the error (0: squares alone) */
    double reprojection_huber = 0;
    double proposed_reprojection_huber = 0;  //!< the same for a proposed key-frame's marks
    double proportion_sigma = 0.08;  //!< relative spread of a limb segment around its share of the stature
    double trunk_proportion_sigma = 0.08;  //!< the same for the trunk's segments (BodyParameters::proportionSigmas)
    double width_proportion_sigma = 0.20;  //!< the same for the pelvis's and the shoulders' widths
    double stature = 1.75;           //!< the stature prior (given or typical), metres
    double stature_sigma = 0.10;     //!< its relative spread
    int max_iterations = 200;        //!< LM iterations at most
    /** Stop where five iterations lower the cost by less than this share of it: the last ones of a long tail move
    the pose by millimetres (0: only when an iteration gains nothing). */
    double tolerance = 0;
    double hint_margin = 0.02;       //!< metres a hinted joint lies on its side of its parent's depth, at least
    double same_depth_tolerance = 0.03;  //!< metres a joint marked at its parent's depth may lie off it, at most
    double upright_sigma = 0;        //!< radians, the scale of the trunk's Cauchy prior about upright (0: none)
    double root_acceleration_sigma = 0;  //!< m/s^2, the root's acceleration between key-frames (0: no prior)
    //! m/s^2, the acceleration of the trunk's points (head, shoulders, hips) relative to the pelvis (0: no prior)
    double trunk_acceleration_sigma = 0;
    /** radians, the spread of each hip's twist (internal/external rotation) about neutral, the knee's flexion axis
    along the pelvis's (0: held towards the start, as every other limb coordinate). Under a telephoto lens the
    pelvis's turn about the vertical is told by two marks 20-30 px apart; a bent knee hinted in depth shows where
    it points, and a knee points about where its pelvis faces (PlayerFitter::Params::hip_rotation_sigma_deg). */
    double hip_twist_sigma = 0;
    //! radians, the same for each shoulder's twist, the elbow's flexion axis along the shoulders' line
    double shoulder_twist_sigma = 0;
    double fps = 25;                 //!< frames per second of the key-frames' frame numbers
    /** Before the LM, put the marked floor contacts on the floor: each key-frame moved along the lines of sight
    (and, with `scale_body`, the body scaled by the key-frames' median factor, which keeps the projection). */
    bool start_on_contacts = true;
    bool scale_body = false;         //!< see start_on_contacts (for an unknown stature)
    /** The weak prior of every posed coordinate towards the start (where the marks do not tell, the pose stays as
    the sequential fit left it). Off: only what the marks and the other priors say, a cost that compares poses
    reached from different starts. */
    bool prior_towards_start = true;
    /** A prior on the limbs' poses (null: none): each limb's PosePrior::limbCost() times `pose_prior_weight` is
    added to the cost (a squared residual of 1 costs a half), as the residual sqrt(2 w (cost + 1)): the constant
    keeps its derivative bounded where the cost reaches 0, and moves no minimum. Only limbs with an open joint (no
    depth hint of the user's, no same-depth mark on the middle joint or the end: WholeBodyKeyframe::told). The
    limbs' directions are judged against the trunk as it stood at the last linearisation, so that the trunk turns
    for the prior only by turning the limbs with it. */
    const PosePrior* pose_prior = nullptr;
    double pose_prior_weight = 0;    //!< see pose_prior; 0: no term
};

//! What the refinement did.
struct WholeBodySummary
{
    double initial_cost = 0;  //!< half the sum of squared residuals at the start
    double final_cost = 0;    //!< and at the end
    int iterations = 0;       //!< LM iterations taken
};

/** The local rotation of an ankle that makes its foot level with the heading of its shank (world_R_knee), or
false when the shank is vertical along its forward axis (no heading). No feature sees a foot. */
bool levelFootRotation(const Matx33d& world_R_knee, Vec4d& knee_R_ankle);

/** Refines every key-frame's root pose and the joint angles that move a posing feature (spine, neck, head, clavicles,
shoulders, elbows, hips, knees; in the swing-twist coordinates of their limits), and optionally the body dimensions,
by one Levenberg–Marquardt over all key-frames (Schur complement on the body and the root positions, and with the
trunk's motion prior the trunk's coordinates). Residuals: the
reprojection of every mark (in units of the point noise); each depth hint as a one-sided bound, `hint_margin` on its
side of the point of its ray closest to the parent; each joint marked at its parent's depth as a bound on the
difference, `same_depth_tolerance`; the trunk's tilt from the vertical (pelvis to neck) under a
Cauchy prior of scale `upright_sigma`; each hip's and shoulder's twist about neutral (`hip_twist_sigma`,
`shoulder_twist_sigma`); a floor contact as the joint's height at most 3 cm above its contact height; the floor as
a lower bound for every joint; the joint limits as stiff one-sided penalties (the result is projected onto them at
the end); a weak prior towards the start for each other coordinate (the spine's split between its joints, and
the twist of a straight limb, are not seen; exact marks keep an exact start); the root's acceleration at every
key-frame between two others (`root_acceleration_sigma`; times from the marks' frames and `fps`); the acceleration
of the shoulders and hips relative to the pelvis at the same key-frames (`trunk_acceleration_sigma`); and the body
priors of PlayerFitter. The wrists' and ankles' rotations move no feature and are kept; the feet are held above the
floor as they will be levelled (levelFootRotation(), within the ankles' limits). Under a telephoto lens the rigid
trunk alone gives its turn and depth badly: here every mark informs them, and the contacts pin the absolute depth.
@return the summary; @p keyframes' poses and @p body are updated */
WholeBodySummary refineWholeBody(std::vector<WholeBodyKeyframe>& keyframes, BodyDimensions& body,
                                 const JointLimits& limits, const WholeBodyOptions& options);

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
