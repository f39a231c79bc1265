// This file is part of sportpose, a module in the style of OpenCV contrib.
#ifndef OPENCV_SPORTPOSE_POSE_PRIOR_HPP
#define OPENCV_SPORTPOSE_POSE_PRIOR_HPP

#include <vector>

#include <opencv2/core.hpp>

#include "opencv2/sportpose/body_model.hpp"

namespace cv {
namespace sportpose {

//! @addtogroup sportpose
//! @{

/** @brief How likely a limb's pose is, learned from motion capture: what tells a limb from its mirror image.

A single view puts each joint of a limb on its line of sight, at one of two depths: the true one or its mirror
image about the point of the ray nearest the joint's parent. Joint limits and smoothness over the key-frames
reject some of the mirror images, not most (automatic mode, doc/accuracy.md). Real limbs are not spread evenly
over what the joints allow: arms hang and reach forward far more often than backward, knees bend forward. This
prior is a Gaussian mixture (cv::ml::EM) over the directions of a limb's two segments (upper arm and forearm,
thigh and shank) in the trunk's frame, one mixture for the arms and one for the legs, the left limbs mirrored onto
the right. The trunk's frame is built from the posing features alone (x from the left to the right shoulder for
an arm, hip for a leg; z up along the trunk, from the pelvis to the middle of the shoulders, made perpendicular to
x; y = z × x), so the same features train it (bvhClipFeatures()) and query it (PlayerFitter).

limbCost() is the negative log-likelihood in nats, shifted so that the most likely 1 % of the training limbs cost
0, and capped at 30 nats or at what the least likely 0.1 % of them cost where that is more: a pose the training
never saw costs that much, not an unbounded amount (and a narrow training set's own tail does not make every
mirror image of a new subject's limbs cost the same). Each Gaussian's covariance is widened by 0.15² (about 9° of
a segment's direction): another subject's limbs a few degrees off the training's are not as unlikely as their
mirror images. PlayerFitter adds Params::pose_prior_weight times it (metres per nat) to the cost of each choice
of a limb's roots (Params::pose_prior).

Saved and read with FileStorage (Algorithm::save(), Algorithm::load<PosePrior>()).
*/
class CV_EXPORTS_W PosePrior : public Algorithm
{
public:
    /** @brief An untrained prior.
    @param components Gaussians in each of the two mixtures (1 to 64) */
    CV_WRAP static Ptr<PosePrior> create(int components = 12);

    /** @brief The prior that ships with the module, which PlayerFitter uses unless told otherwise
    (PlayerFitter::Params::use_pose_prior): 12 components, trained by `sportpose train-pose-prior --every 0.04` on
    1668 poses of eleven CMU motion-capture clips (walks, runs, martial arts, golf; mocap.cs.cmu.edu, created with
    funding from NSF EIA-0196217). Each call returns a prior of its own. */
    CV_WRAP static Ptr<PosePrior> createDefault();

    /** @brief Learns both mixtures from poses.
    @param poses each the FEATURE_COUNT posing features (PosingFeature order) of one pose, world frame, finite;
           at least 20 · components poses, and no pose with a segment or the trunk's axes of zero length
    @param seed the seed of EM's k-means++ start: the training is deterministic, and the thread's cv::theRNG()
           is left as it was */
    virtual void train(const std::vector<std::vector<Vec3d> >& poses, uint64 seed = 0x5eed) = 0;

    //! True once trained or read.
    CV_WRAP virtual bool isTrained() const = 0;

    /** @brief The cost of one limb's pose, nats, in [0, cap].
    @param end_feature the limb's end: FEATURE_L_WRIST, FEATURE_R_WRIST, FEATURE_L_ANKLE or FEATURE_R_ANKLE
    @param features FEATURE_COUNT positions; used are the pelvis, the shoulders, the hips and the limb's three
           joints (e.g. the right shoulder, elbow and wrist)
    @return the cost; 0 where the pose gives no direction to judge (coincident shoulders or hips, a trunk with no
            height above the pelvis, or a limb segment of zero length), so that such a pose is never charged */
    virtual double limbCost(int end_feature, const std::vector<Vec3d>& features) const = 0;

    //! Gaussians in each mixture.
    CV_WRAP virtual int getComponents() const = 0;
    //! Poses it was trained on (0 before training).
    CV_WRAP virtual int getTrainingPoses() const = 0;
};

//! @}

}  // namespace sportpose
}  // namespace cv

#endif
