// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: the terms of the whole-body refinement (one file each), made for one key-frame or for the sequence.
#ifndef OPENCV_SPORTPOSE_FIT_TERMS_HPP
#define OPENCV_SPORTPOSE_FIT_TERMS_HPP

#include <memory>

#include "opencv2/sportpose/pose_prior.hpp"
#include "refinement/keyframe_term.hpp"

namespace cv {
namespace sportpose {
namespace detail {

/** Every marked key-point's reprojection error, x and y, in units of the point noise @p sigma_px, under Huber's
loss: a point more than @p huber of those units off costs linearly beyond (0: squares alone); a point behind the
camera costs a large constant. */
std::unique_ptr<KeyframeTerm> makeReprojectionTerm(const KeyframeView& view, double sigma_px, double huber = 0);

/** Each depth hint as a one-sided bound: the joint at least @p margin metres on its side of its parent, both
depths read along the joint's own line of sight (+1: nearer). */
std::unique_ptr<KeyframeTerm> makeDepthHintTerm(const KeyframeView& view, double margin);

/** Each joint marked at its parent's depth: the two depths along its line of sight at most @p tolerance metres
apart. */
std::unique_ptr<KeyframeTerm> makeSameDepthTerm(const KeyframeView& view, double tolerance);

//! Each marked floor contact: the joint at most a few centimetres above its contact height (contactHeight()).
std::unique_ptr<KeyframeTerm> makeContactTerm(const KeyframeView& view);

/** The floor as a lower bound: every joint centre (an ankle at its sole height), the head centre, the hand tips,
and each foot's toe and heel as the foot will be levelled (levelFootRotation(), within the ankle's limits). */
std::unique_ptr<KeyframeTerm> makeFloorTerm(const JointLimits& limits);

//! Each posed joint's swing–twist limits as stiff one-sided penalties on its coordinates.
std::unique_ptr<KeyframeTerm> makeJointLimitTerm(const PoseLayout& layout, const JointLimits& limits);

/** The trunk's tilt from the vertical (pelvis to neck) under a Cauchy prior of scale @p sigma radians (> 0):
uprightResiduals(). */
std::unique_ptr<KeyframeTerm> makeUprightTerm(double sigma);

/** Each posed coordinate towards @p start (what the marks do not tell stays as the sequential fit left it), but
each hip's and shoulder's twist about neutral where its spread is given (> 0, radians). Without @p towards_start,
only the twists about neutral. */
std::unique_ptr<KeyframeTerm> makeRotationPriorTerm(const PoseLayout& layout, const Eigen::VectorXd& start,
                                                    double hip_twist_sigma, double shoulder_twist_sigma,
                                                    bool towards_start = true);

/** The pose prior on each limb with a joint the user left open (@p told: the key-frame as the user marked it):
sqrt(2 w (limbCost + 1)), the limb's segments hung from the trunk held in KeyframeEvaluation::held_trunk. */
std::unique_ptr<KeyframeTerm> makePosePriorTerm(const PosePrior& prior, double weight,
                                                const ScenePlayerKeyframe& told);

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
