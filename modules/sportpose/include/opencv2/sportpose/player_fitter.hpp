// This file is part of sportpose, a module in the style of OpenCV contrib.
#ifndef OPENCV_SPORTPOSE_PLAYER_FITTER_HPP
#define OPENCV_SPORTPOSE_PLAYER_FITTER_HPP

#include <opencv2/core.hpp>

#include <vector>

#include "opencv2/sportpose/body_model.hpp"
#include "opencv2/sportpose/joint_limits.hpp"
#include "opencv2/sportpose/keyframe_cameras.hpp"
#include "opencv2/sportpose/pose_prior.hpp"
#include "opencv2/sportpose/scene.hpp"

namespace cv {
namespace sportpose {

//! @addtogroup sportpose
//! @{

//! @brief One key-frame of a player, fitted.
struct CV_EXPORTS_W_SIMPLE PlayerKeyframeFit
{
    CV_PROP_RW int frame = 0;                 //!< frame number
    CV_PROP_RW bool ok = false;               //!< false: the key-frame could not be solved (see `failure`)
    CV_PROP_RW String failure;                //!< why it failed, one line
    CV_PROP_RW BodyPose pose;                 //!< the body pose (when ok)
    CV_PROP_RW std::vector<Vec3d> features;   //!< FEATURE_COUNT posing features of `pose`, world, metres
    /** FEATURE_COUNT distances between marked and reprojected key-points, pixels; NaN where not marked. */
    CV_PROP_RW std::vector<double> residuals_px;
    CV_PROP_RW double reprojection_px = 0;    //!< mean of the marked residuals, pixels
};

//! @brief A player fitted over all its key-frames: its body dimensions and a pose per key-frame.
struct CV_EXPORTS_W_SIMPLE PlayerFit
{
    CV_PROP_RW String id;                               //!< the player's id
    CV_PROP_RW BodyDimensions body;                     //!< the estimated body dimensions
    CV_PROP_RW std::vector<PlayerKeyframeFit> keyframes;  //!< one per key-frame of the player, frame order
    CV_PROP_RW std::vector<int> failed_keyframes;       //!< frames of the key-frames that could not be solved
};

/** @brief The multibody fit of one player over its key-frames (paper section 3.3, @cite Unzueta2014).

At each key-frame, with the camera known: the trunk as a rigid body (TrunkEPnPFitter); each limb joint on the
camera ray of its marked point at one bone length from its parent (ray–sphere roots, chosen by the depth hint,
then by the joint limits; a foot in contact with the floor is where its ray meets the sole height); then the
constrained IK (ConstrainedIKSkeleton) with those 3D targets. The body dimensions are estimated with
cv::LMSolver over all key-frames, the key-frame fits inside the residual, with a weak prior towards
anthropometric proportions and the stature when given, so that a single photo still works.
*/
class CV_EXPORTS_W PlayerFitter : public Algorithm
{
public:
    //! Options of the fit.
    struct CV_EXPORTS_W_SIMPLE Params
    {
        CV_WRAP Params() {}
        CV_PROP_RW bool fit_body = true;             //!< estimate the body dimensions (else keep them)
        CV_PROP_RW int max_body_iterations = 20;     //!< LM iterations of the body-dimension fit at most
        CV_PROP_RW double stature_prior = 1.75;      //!< metres, used when the player's stature is not given
        CV_PROP_RW double stature_sigma = 0.10;      //!< relative spread of an unknown stature
        CV_PROP_RW double given_stature_sigma = 0.01;  //!< relative spread of a given stature
        CV_PROP_RW double proportion_sigma = 0.08;   //!< relative spread of a segment around its share of the stature
        /** Relative spread of the trunk's lengths (spine, neck, head, sternum) around their share of a given
        stature (its widths: `width_sigma`). With the stature known, the trunk's size is seen at the depth the
        contacts and the stature pin, and a real trunk can be 20 % off the table; with it unknown, see
        `trunk_sigma` (doc/accuracy.md). */
        CV_PROP_RW double given_stature_trunk_sigma = 0.20;
        /** Relative spread of the trunk's lengths around their share of an unknown stature, for a player with a
        floor contact; without one the trunk's size is what sets the scale, and `proportion_sigma` holds it. The
        contacts pin the depth, but under a telephoto lens a trunk's size and its lean along the line of sight
        still trade off, and the stature the legs imply pulls the trunk to the table's share: real trunks are often
        shorter for their legs (CMU subject 13: legs 10 % longer, trunk 10 % shorter than the table). Held at
        `proportion_sigma`, once the ankles' weight-bearing range let the shanks come out long, the trunk came out
        up to 11 % tall and the head 10 cm off. 0.12 took 3.2 mm off the evaluation's rr-MPJPE and 2.3 mm off its
        PA-MPJPE together with that range (means of three seeds; doc/accuracy.md, session 13). */
        CV_PROP_RW double trunk_sigma = 0.12;
        /** Relative spread of the body's widths (pelvis width, the shoulders' sternoclavicular width and
        clavicles) around their share of the stature, whether the stature is given or not. In the image a width
        and a turn of the trunk trade off unless the player faces the camera, and real bodies are often narrower
        than the table (the motion-capture rigs' hips and shoulders by 10-40 %): held at `proportion_sigma`, the
        trunk turned to make the table's widths look as narrow as the marks (median trunk error of the Bandai run
        51 degrees). 0.20 took 3.7 mm off the evaluation's rr-MPJPE, 3.9 mm off its PA-MPJPE (means of three
        seeds; doc/accuracy.md, session 7). */
        CV_PROP_RW double width_sigma = 0.20;
        CV_PROP_RW double point_sigma_px = 2.0;      //!< assumed key-point noise, weighs marks against the priors
        /** Experimental (doc/multibody_fit.md, "Adjustment on the rays"): instead of the stature search and the
        body LM around per-key-frame IK, adjust every key-frame's trunk pose and limb depths along the rays of the
        marks together with the body, the floor contacts as ankle heights in a band (absolute depth), then one IK
        per key-frame. Off by default until it passes every synthetic test. */
        CV_PROP_RW bool adjust_on_rays = false;
        /** Last, refine every key-frame's root pose and joint angles and the body dimensions together in the
        image, under the joint limits, hints, contacts and floor (doc/multibody_fit.md, "Whole-body refinement").
        The paper's sequence fits the trunk rigidly first; on a trunk a few dozen pixels wide its turn and depth
        are badly conditioned, and the limbs' marks say much about them. */
        CV_PROP_RW bool refine_whole_body = true;
        /** How far (metres, along the joint's line of sight) the whole-body refinement reads a depth hint to put
        the joint on its side of its parent's depth, at least: a user marks a hint where the difference is seen.
        Without a margin a joint level with its parent (a bone too short to reach any depth) satisfies every hint,
        and the body fit keeps the bones short. 0 reads a hint as a side alone (for hints that only keep the roots
        of an earlier solve, as the annotator's live fit adds). */
        CV_PROP_RW double hint_margin = 0.02;
        /** How far (metres, along the joint's line of sight) the whole-body refinement lets a joint the user marked
        at its parent's depth (ScenePlayerKeyframe::same_depth) lie from it, at most. Such a bone is seen at its
        full length, which fixes its length, and is where a length a few per cent off would move its far end most
        in depth. On the motion-capture evaluation (same depth marked where the hints' 3 cm are not exceeded):
        0.03 took rr-MPJPE from 67.2 to 63.3 mm and the bone-length error from 6.5 to 5.4 % (means of three seeds;
        on seed 1, 0.04 gave 65.8 and 0.06 66.2 against 65.3; doc/accuracy.md, session 11). */
        CV_PROP_RW double same_depth_tolerance = 0.03;
        /** Where no depth hint decides between a limb joint's two ray-sphere roots, the roots are chosen jointly
        over the key-frames (in time order): the least sum of each choice's joint-limit cost (metres the feasible
        pose must stay from the targets) plus this weight times the distance the limb's joints travel, relative to
        their root, between neighbouring key-frames. 0 chooses each key-frame alone, by its limits. */
        CV_PROP_RW double root_smoothness = 1.0;
        /** A learned prior on the limbs' poses (PosePrior, trained; empty: none). Where no depth hint decides, each
        choice of a limb's roots then also costs pose_prior_weight times PosePrior::limbCost() of the limb so
        placed, on the trunk solved once, in the key-frame's own choice and in the choice over the key-frames
        (root_smoothness); with pose_prior_hints it marks the arms' depth hints for a second fit; and the
        whole-body refinement weighs each limb's pose by it (pose_prior_refinement_weight), and the choice of limb
        sides after it (choose_limb_sides). Automatic mode of the evaluation (19 clips, priors trained on the other
        subjects; doc/accuracy.md, sessions 17-20): rr-MPJPE 98.9 -> 68.4 mm, PA-MPJPE 89.6 -> 58.4 mm at seed 1
        (seeds 1-3: 71.4 / 60.4). */
        Ptr<PosePrior> pose_prior;
        /** metres per nat: the weight of pose_prior against the joint-limit and travel costs (metres). The choice of
        roots alone (no hints), seed 1: 0.02 gave rr-MPJPE 98.8 mm, 0.1 93.2, 0.3 94.8. */
        CV_PROP_RW double pose_prior_weight = 0.1;
        /** With pose_prior: a player is fitted, then each elbow and wrist without a depth hint or a same-depth
        mark gets the hint of the side of its parent's depth the prior prefers (by more than
        pose_prior_hint_margin), and the player is fitted again with them (kept unless that fails a key-frame the
        first fit solved). The choice of roots cannot weigh a side where the fit's bone is too short to reach the
        joint's ray (its two roots meet), and the whole-body refinement holds a joint on its side only by a hint.
        The legs get none: contacts and the knees' limits hold them, and their hints cost more than they gave
        (doc/accuracy.md, session 17). */
        CV_PROP_RW bool pose_prior_hints = true;
        /** nats: how much likelier one side must be for pose_prior_hints to mark it. On the evaluation's automatic
        mode (seed 1) 0 gave rr-MPJPE 75.4 mm and PA-MPJPE 66.9, 1 76.7 / 68.7 and 3 78.8 / 69.3: a guess on a
        joint the prior hardly tells is still better than leaving it to where the refinement starts. */
        CV_PROP_RW double pose_prior_hint_margin = 0.0;
        /** With pose_prior: the whole-body refinement also weighs each limb's pose, this weight times
        PosePrior::limbCost() of the limb as posed (nats) added to its cost, where a squared reprojection error of
        one point noise (point_sigma_px) costs a half. The choice of roots and the hints pick a side of each joint;
        this term places the joint on it: where a fitted bone is a few per cent longer than the subject's, a limb
        seen across the line of sight lets its far joint 10-20 cm off its parent's depth on either side at no cost
        in the image (CMU and Bandai walks: the fitted knees 15-20 cm in front of or behind the hips that the truth
        has within 5 cm), and the prior pulls it back to a likely pose, which the body fit then explains by a
        shorter bone. As in the choice of roots, only a limb with a joint the user left open (no depth hint, no
        same-depth mark) is weighed; a hint pose_prior_hints guessed leaves it open. The limbs are judged against
        the trunk as it stood at the refinement's last linearisation: against the trunk being solved, a limb would
        be made likelier as well by turning the trunk under it and the limb back, which the marks do not see. The
        choice of the trunk's branch does without the term. 0 turns it off. Automatic mode (doc/accuracy.md,
        sessions 18 and 19; seed 1): rr-MPJPE 75.4 -> 71.7 mm, PA-MPJPE 66.9 -> 62.2; seeds 1-3 PA 62.7 mm. The
        goal setting (every side marked) is unchanged. */
        CV_PROP_RW double pose_prior_refinement_weight = 0.5;
        /** With pose_prior: after the whole-body refinement, each solved key-frame's limbs are tried on the other
        sides of their depth ambiguity (each limb's middle joint mirrored about its parent's point of its ray, its
        end, or both; and both legs, or both arms, changed alike), each start solved by the IK and refined alone on
        the fitted body with every term of the refinement, the pose prior's too; the one that ends cheapest, if
        cheaper than the key-frame's own pose refined alone the same way and with some joint on the other side from
        where that pose has it (by more than 2 cm in both; not the own pose's minimum again), replaces it. The
        choice of roots weighs a side on the trunk of the first pass and the bones of the table, and holds it
        through the refinement; here the sides are weighed as refined. Only joints the user left open turn (no
        depth hint, no same-depth mark, not a contact).
        Only with refine_whole_body and a positive pose_prior_refinement_weight; not on the adjust_on_rays path.
        The least cost wins: a margin of 1 or 5 turned fewer limbs and gave less. Automatic mode of the evaluation
        (19 clips, held-out priors, mean of seeds 1-3; doc/accuracy.md, session 20): PA-MPJPE 62.7 -> 60.4 mm,
        rr-MPJPE 72.3 -> 71.4, for about a third more time; 60.3 and 71.2 with the other side required (session
        21). Nothing turns where every side is marked (the goal setting). */
        CV_PROP_RW bool choose_limb_sides = true;
        /** Where the image cannot tell the trunk's planar solutions apart (TrunkEPnPFitter::fitCandidates()), each
        key-frame takes the branch on which the whole body is explained best: the key-frame is solved on each and
        refined alone (the whole-body refinement's cost: every mark, the hints, contacts and joint limits), with
        the starting body. Only with refine_whole_body. Off: the trunk fitter's choice (the most upright). */
        CV_PROP_RW bool choose_trunk_by_body = true;
        /** The whole-body refinement's prior on the trunk's tilt from the vertical (pelvis to neck), in degrees:
        the scale of a Cauchy density, which acts like a Gaussian of this spread near upright and gives way to a
        lean the marks show. Under a telephoto lens a near-upright trunk's lean
        towards or away from the camera is hardly seen (its image shortens by the cosine of the lean), and players'
        trunks are mostly near upright: 25 took 2.5 mm off the motion-capture evaluation's rr-MPJPE (mean of three
        seeds; doc/accuracy.md, session 6), and 18, once the trunk's motion prior held the key-frames together,
        another 1.0 mm (session 15; 40 cost 0.9 mm). 0 turns it off: as any prior it biases marks that are exact
        (noise-free synthetic scenes of tilted trunks come out up to 35 mm off instead of exact), and a player
        who leans all along (a golfer's address) is pulled a little towards upright. */
        CV_PROP_RW double upright_sigma_deg = 18.0;
        /** The whole-body refinement's prior on each hip's rotation (internal/external: the twist of its joint
        limit), in degrees: the spread about neutral, where the knee's flexion axis lies along the pelvis's
        left-right line. Under a telephoto lens the pelvis's turn about the vertical is told by two hip marks 20-30
        px apart (with 2 px of noise, to some 20 degrees), while a bent knee, hinted in depth, shows where it
        points, and a knee points about where its pelvis faces (motion capture, knees bent over 20 degrees: within
        8 degrees at the median, 20 at the 90th percentile). With `shoulder_rotation_sigma_deg` it took 5.2 mm
        off the evaluation's rr-MPJPE and 5.0 mm off its key-frames' (means of three seeds: 53.5 -> 48.3 and
        49.1 -> 44.1 mm; the trunk's median rotation error 10.0 -> 7.5 degrees; doc/accuracy.md, session 15).
        Not used where each key-frame's trunk branch is chosen, before the key-frames are refined together. 0
        turns it off: a hip's rotation is then held towards the sequential fit's, as the other limb coordinates
        are; as any prior it biases exact marks, and a player who turns the hips far against the legs (a golf
        swing) is pulled a little towards neutral. */
        CV_PROP_RW double hip_rotation_sigma_deg = 17.0;
        /** The same for each shoulder's rotation, in degrees: neutral has the elbow's flexion axis along the
        shoulders' line, so a bent elbow tells the thorax's turn. A throw's external rotation is far from it, and
        seen: an elbow bent and hinted puts the forearm where the marks are. 0 turns it off. */
        CV_PROP_RW double shoulder_rotation_sigma_deg = 23.0;
        /** A player with no floor contact marked on any key-frame (a user who marks none, the evaluation's
        automatic mode) is taken to stand on the floor: after a first fit, each key-frame's lower marked ankle,
        and the other where it is within `inferred_contact_band` of its height, become contacts, and the player is
        fitted again with them. Without a contact nothing pins the player's depth under a telephoto lens but its
        apparent size (the absolute pelvis error of the evaluation's automatic mode was 2.9 m). A key-frame in the
        air is then put on the floor: the depth it gets is off by the foot's height over the tangent of the
        camera's elevation. On the evaluation's automatic mode (19 clips, doc/accuracy.md, session 16) it took
        rr-MPJPE from 120.4 to 98.9 mm, PA-MPJPE from 105.2 to 89.6 and the pelvis from 2948 to 200 mm (seed 1;
        seed 2: 129.0 -> 100.9, 109.0 -> 89.1, 1930 -> 213); the fit takes 2-3 times as long
        (doc/performance.md). Off: the marks as they are (exact marks of a player standing on a toe or a heel are
        bent by centimetres). A player with any contact marked is fitted as marked: a key-frame without one is
        then in the air. */
        CV_PROP_RW bool infer_contacts = true;
        /** metres: how far above the lower ankle the other ankle may be to be taken as a contact too. On the
        evaluation's automatic mode 0.10 gave rr-MPJPE 98.9 / 100.9 mm and PA-MPJPE 89.6 / 89.1 at seeds 1 / 2, 0.05
        101.9 / 104.5 and 90.9 / 94.4 (doc/accuracy.md, session 16). */
        CV_PROP_RW double inferred_contact_band = 0.10;
        /** How many times the guesses (infer_contacts, pose_prior_hints) are made, each from the latest fit, and
        the player fitted again with them and the user's marks; it stops where the guesses repeat the last ones or
        a key-frame the latest fit solved fails. 1: from the first fit only, which has no contact. The first fit's
        heights mean little (its depth is pinned by nothing): it gives a key-frame in the air a contact and
        guesses the arms' hints on limbs it placed badly; a fit that stands on its contacts guesses them again
        better. Automatic mode of the evaluation (19 clips, held-out priors, means of seeds 1-3; doc/accuracy.md,
        session 22): 2 against 1, PA-MPJPE 59.0 against 60.3 mm, rr-MPJPE 69.4 against 71.2, most of it on one clip
        (the Bandai dash, seed 3: 169 -> 100 mm PA). Each pass is a whole fit of the player. 0: the marks as they
        are. */
        CV_PROP_RW int guess_passes = 2;
        /** The whole-body refinement's prior on the motion of the player's root (the pelvis) between key-frames, in
        m/s^2: the spread of its acceleration at each key-frame between two others (the second divided difference of
        the root positions over the key-frames' times, KeyframeCameras::fps) when they are 0.2 s apart; it scales as
        1 / sqrt(spacing), larger for closer key-frames and smaller for farther ones, as the mean of a white-noise
        acceleration over that time does (a footstrike's acceleration is real over 0.04 s, gone over 0.2 s).
        Under a telephoto lens a key-frame without a floor contact (a jump, a stride) is placed along the line
        of sight by the apparent size alone, and that is weak: 1 % of size is 40 cm at 40 m. (fit() starts it as
        far from the camera as its neighbours' contacts say: doc/multibody_fit.md.) The prior ties it to
        its neighbours: on the motion-capture evaluation the absolute pelvis error went from 289 to 98 mm and the
        rr-MPJPE from 77.2 to 76.0 mm (means of three seeds; doc/accuracy.md, session 8). A steady motion costs
        nothing, however unevenly the key-frames are spaced; a jump's 9.8 m/s^2 costs two sigmas. 0 turns it off. */
        CV_PROP_RW double root_acceleration_sigma = 5.0;
        /** The whole-body refinement's prior on the trunk's motion between key-frames, in m/s^2: the spread of the
        acceleration of the shoulders and hips relative to the pelvis (world frame: the trunk's turn, lean and
        bend) at each key-frame between two others, scaled with the spacing as `root_acceleration_sigma` is. A
        player 250 px tall has hips about 30 px wide and shoulders 50, so with 2 px of noise each key-frame alone
        sees the trunk's turn within 10-25 degrees (the planar ambiguity, doc/accuracy.md), while a trunk turns
        smoothly over 0.2 s: on the motion-capture evaluation the fitted shoulders' and head's second differences
        between key-frames were twice the capture's. 2 took rr-MPJPE from 58.3 to 54.5 mm, the key-frames' from
        54.8 to 50.0 and PA-MPJPE from 47.1 to 43.4 (means of three seeds; doc/accuracy.md, session 14). The head
        is left out: its neck is free, and held it cost CMU subject 13's jumps up to 9 mm. 0 turns it off. */
        CV_PROP_RW double trunk_acceleration_sigma = 2.0;
        /** Last, a key-frame whose trunk (hips, shoulders) turns more than this many degrees away from where the
        key-frames on either side agree it is, and farther than they are from each other (a turn away and back
        within two key-frame steps while its neighbours nearly agree), is solved again: from each branch of its
        trunk's planar ambiguity and from its neighbours' trunk, each refined alone on the fitted body, keeping the
        least whole-body cost plus the distance of its trunk from its neighbours' (`trunk_spike_sigma`), its own
        pose included. Where both mirror images explain the marks about equally, the whole sequence tells which
        one the player was in; a steady turn, however fast, is no spike. On the motion-capture evaluation (19
        clips) 40 took the rr-MPJPE from 63.3 to 61.5 mm and the key-frames' from 59.9 to 58.0 mm (means of three
        seeds; 10 clip runs of 57 better by 2-21 mm, 2 worse by 1-2 mm; on seed 1, 30 and 50 did the same as 40;
        doc/accuracy.md, session 12). The first and the last key-frame, which have one neighbour, are solved again
        where their trunk turns more than twice this from it and more than twice what the neighbour's own turn from
        the next key-frame in gives over the gap (a steady turn is no spike at an end either), with the distance
        from that neighbour's trunk held a quarter as firmly, since the neighbour may be wrong too: an end flipped
        130-170 degrees while its neighbours agreed was left as it was before (motion capture, the last key-frame
        of the Bandai kick in automatic mode and of CMU martial_07 at 0 px noise; doc/accuracy.md, session 24). 0
        turns it off (a player who really twists and back within two key-frame steps). */
        CV_PROP_RW double trunk_spike_deg = 40.0;
        /** Metres: the spread of a repaired key-frame's head, hips and shoulders (relative to its pelvis) about the
        interpolation of its neighbours' (`trunk_spike_deg`). The shoulders and head count, so that a pelvis turned
        back by a spine bent the other way is no cheaper (with the turn of the trunk frame alone as the prior, 20
        degrees, the Bandai walk's spike came back with its head 27 cm off: 68 to 143 mm on that key-frame). 0.07
        gave 62.3 mm against 62.5 on seed 1 (one more clip repaired, its pelvis 8 cm farther off) and the same as
        0.10 on seeds 2 and 3; 0.15 gave 62.6 on seed 1. */
        CV_PROP_RW double trunk_spike_sigma = 0.10;
    };

    /** @brief Creates a fitter.
    @param params the options
    @param limits the joint limits of the body model */
    CV_WRAP static Ptr<PlayerFitter> create(const PlayerFitter::Params& params = PlayerFitter::Params(),
                                            const JointLimits& limits = JointLimits());

    //! @brief The options.
    CV_WRAP virtual PlayerFitter::Params getParams() const = 0;
    //! @brief Sets the options.
    CV_WRAP virtual void setParams(const PlayerFitter::Params& params) = 0;

    /** @brief Fits a player over all its key-frames.
    @param player what the user marked
    @param cameras the key-frame cameras; a player key-frame without a camera of its own uses the nearest one
    @return the fit; key-frames that cannot be solved are listed in PlayerFit::failed_keyframes and the others
    still solved. Throws cv::Exception (ERROR_UNSOLVABLE_GEOMETRY) when no key-frame at all can be solved. */
    CV_WRAP virtual PlayerFit fit(const ScenePlayer& player, const KeyframeCameras& cameras) const = 0;

    /** @brief Fits one key-frame with given body dimensions (the inner step of fit()).
    @param keyframe what the user marked
    @param camera the camera of that frame
    @param body the body dimensions
    @param initial a warm start (e.g. the previous key-frame's pose); empty for none
    @return the key-frame fit (PlayerKeyframeFit::ok false with a reason when it cannot be solved) */
    CV_WRAP virtual PlayerKeyframeFit fitKeyframe(const ScenePlayerKeyframe& keyframe, const PinholeCamera& camera,
                                                  const BodyDimensions& body,
                                                  const BodyPose& initial = BodyPose()) const = 0;
};

//! @}

}  // namespace sportpose
}  // namespace cv

#endif
