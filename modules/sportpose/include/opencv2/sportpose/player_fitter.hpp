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
then by the joint limits and the limbs' travel over the key-frames); then the constrained IK
(ConstrainedIKSkeleton) with those 3D targets. Then every key-frame's pose and the body dimensions are refined
together in the image, one least-squares problem of named terms (the marks, hints, contacts, floor, joint limits,
and priors on the trunk's tilt, the limbs' rotations, the root's and the trunk's motion and the body's
proportions), after which the sequence is solved again with the refined body and refined once more; a player
whose stature the scene gives has its body fitted by LM around the sequence first (the paper's) and is refined
once (doc/multibody_fit.md). A single photo still works: the body's priors hold what one view cannot tell.

Params holds what a user may want to turn; the rest of the fit's settings are read and written with the
Algorithm's read() and write() (map `tuning`), which `sportpose params` prints.
*/
class CV_EXPORTS_W PlayerFitter : public Algorithm
{
public:
    //! Options of the fit.
    struct CV_EXPORTS_W_SIMPLE Params
    {
        CV_WRAP Params() {}
        //! Estimate the body dimensions (from the anthropometric table at the stature, under its priors); false
        //! keeps the ones given.
        CV_PROP_RW bool fit_body = true;
        //! Metres, in (0, 3): the stature of a player whose scene gives none, where the body fit starts.
        CV_PROP_RW double stature_prior = 1.75;
        //! Pixels, > 0: the assumed noise of a mark, which weighs the marks against the priors.
        CV_PROP_RW double point_sigma_px = 2.0;
        //! Refine every key-frame's pose and the body together after the paper's sequence (off: the sequence
        //! alone, as the paper has it).
        CV_PROP_RW bool refine_whole_body = true;
        //! A player with no floor contact marked on any key-frame is taken to stand on the floor: each key-frame's
        //! lower ankle becomes a contact, which pins a depth a telephoto view hardly shows. Off: the marks as they are.
        CV_PROP_RW bool infer_contacts = true;
        //! Degrees, [0, 90): the scale of the prior that a trunk is near upright, which a lean along the line of
        //! sight hardly shows; 0 turns it off (for marks known to be exact).
        CV_PROP_RW double upright_sigma_deg = 18.0;
        //! m/s^2, >= 0: the spread of the root's acceleration between key-frames 0.2 s apart, which holds a
        //! key-frame without a contact (a jump) in line with its neighbours; 0 treats the key-frames apart.
        CV_PROP_RW double root_acceleration_sigma = 5.0;
        //! Weigh each limb's pose by a learned prior (PosePrior), which tells a limb from its mirror image where no
        //! hint does: `pose_prior`, or where that is empty the one that ships (PosePrior::createDefault()). Off: the
        //! marks, hints, joint limits and motion alone decide.
        CV_PROP_RW bool use_pose_prior = true;
        //! The prior to use (with use_pose_prior); empty: the shipped one.
        Ptr<PosePrior> pose_prior;

        //! Writes the options (not the pose prior, a model of its own) into an open FileStorage map.
        void write(FileStorage& fs) const;
        //! Reads options written by write(); a missing one keeps its value. Throws for one out of its range.
        void read(const FileNode& node);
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
