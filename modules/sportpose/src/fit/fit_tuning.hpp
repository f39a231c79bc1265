// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: the player fit's settings beyond PlayerFitter::Params, which a user has no reason to turn but the
// evaluation sweeps do (read and written through the fitter's Algorithm::read() / write(), map "tuning").
#ifndef OPENCV_SPORTPOSE_FIT_FIT_TUNING_HPP
#define OPENCV_SPORTPOSE_FIT_FIT_TUNING_HPP

#include <opencv2/core.hpp>

#include "opencv2/sportpose/player_fitter.hpp"

namespace cv {
namespace sportpose {
namespace detail {

struct FitTuning
{
    // The body's priors: each relative spread about the anthropometric table's share of the stature.
    double stature_sigma = 0.10;             //!< of an unknown stature about PlayerFitter::Params::stature_prior
    double given_stature_sigma = 0.01;       //!< of a stature the scene gives
    double proportion_sigma = 0.08;          //!< of a limb segment (and of the trunk's, without a floor contact)
    //! of the trunk's lengths with a floor contact, where the trunk's size trades off with its lean
    double trunk_sigma = 0.12;
    double given_stature_trunk_sigma = 0.20; //!< of the trunk's lengths with the stature given
    double width_sigma = 0.20;               //!< of the widths (pelvis, shoulders): a width trades off with the trunk's turn

    // The marks' readings in the refinement.
    //! a proposed key-frame's marks (carried by a tracker, imported from a detector) are this many times noisier
    double proposed_sigma_scale = 2.0;
    //! noise units beyond which a user's mark costs linearly (Huber's loss), [0, 100], 0 squares alone: a user's
    //! marks are read as Gaussian (the annotator shows each residual, so a wrong click is seen and mended)
    double reprojection_huber = 0.0;
    //! the same for a proposed key-frame's marks: a detector's or a tracker's outliers must not drag the pose
    double proposed_reprojection_huber = 3.0;
    double hint_margin = 0.02;           //!< m along the line of sight a hinted joint lies on its side, at least
    double same_depth_tolerance = 0.03;  //!< m a joint marked at its parent's depth may lie off it, at most

    // Priors of the refinement, 0 turning each off.
    double hip_rotation_sigma_deg = 17.0;       //!< each hip's twist about neutral: a bent knee tells the pelvis's turn
    double shoulder_rotation_sigma_deg = 23.0;  //!< each shoulder's twist about neutral, likewise for the thorax
    double trunk_acceleration_sigma = 2.0;      //!< m/s^2 of the shoulders and hips relative to the pelvis

    // The sequence of stages.
    int stature_keyframes = 8;         //!< key-frames the stature search solves at most, spread out (0: all)
    double root_smoothness = 1.0;      //!< weight of the limbs' travel in the choice of limb roots over time
    bool choose_trunk_by_body = true;  //!< each key-frame's trunk branch by the whole body's cost
    double trunk_branch_margin = 30;   //!< cost (half chi-square) another branch must win by
    int body_passes = 2;               //!< times the sequence is solved again with the refined body, and refined
    int body_iterations = 20;          //!< LM iterations of the body fit around the sequence, without the refinement
    double trunk_spike_deg = 40.0;     //!< a trunk turned this far from its neighbours' is solved again (0: never)
    double trunk_spike_sigma = 0.10;   //!< m: the repaired trunk's spread about its neighbours'
    double inferred_contact_band = 0.10;  //!< m above the lower ankle that the other is a contact too
    int guess_passes = 1;              //!< times the contacts and hints are guessed from the latest fit
    bool quick_first_fit = true;       //!< the fit the first guesses come from without the body's second passes

    // The pose prior's use, with PlayerFitter::Params::pose_prior.
    double pose_prior_weight = 0.1;             //!< m per nat, in the choice of limb roots
    bool pose_prior_hints = true;               //!< guess the arms' hints where the prior prefers a side
    double pose_prior_hint_margin = 0.0;        //!< nats a side must be likelier by, to be guessed
    double pose_prior_refinement_weight = 0.5;  //!< its weight in the refinement (a squared 1-sigma mark costs a half)
    bool choose_limb_sides = true;              //!< try each refined key-frame's open limbs on their other sides
    int limb_side_screen_iterations = 8;  //!< of each side's start refined alone, to rank them (0: all refined whole)
    int limb_sides_finished = 2;          //!< best ranked starts refined to the end, >= 1 (most others fall back)

    bool rigid_trunk_for_roots = true;  //!< limb roots compared on the rigid trunk as a pose, not as the IK solves it
    // The least squares.
    int ik_trunk_iterations = 60;       //!< of each phase of the sequence's trunk solve (ConstrainedIKSkeleton)
    int refinement_iterations = 200;    //!< of the whole sequence at most
    int alone_iterations = 60;          //!< of a key-frame refined alone (branches, spikes, sides)
    //! Stop where five iterations lower the cost by less than this share (0: never). With a pose prior the cost
    //! moves a little with its held trunk at every iteration, so without a tolerance the refinement runs to its cap.
    double refinement_tolerance = 1e-4;
    double interim_tolerance = 1e-4;    //!< the same for a refinement the sequence is solved again after
    double alone_tolerance = 1e-4;      //!< the same for a key-frame refined alone

    //! Throws cv::Exception for a value out of its range.
    void check() const;
    //! Writes every field into an open FileStorage map.
    void write(FileStorage& fs) const;
    //! Reads the fields of a map written by write(); a missing one keeps its value.
    void read(const FileNode& node);
};

//! Throws cv::Exception for a PlayerFitter::Params field out of its range, naming it.
void checkFitterParams(const PlayerFitter::Params& params);

//! PlayerFitter::create() with settings beyond its Params (the tests' and the evaluation's way in).
Ptr<PlayerFitter> createPlayerFitter(const PlayerFitter::Params& params, const FitTuning& tuning,
                                     const JointLimits& limits = JointLimits());

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
