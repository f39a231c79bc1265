// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: the four limbs of a player by their posing features, root to end: as PlayerFitter places them on
// their rays and as PosePrior judges their directions.
#ifndef OPENCV_SPORTPOSE_PLAYER_LIMBS_HPP
#define OPENCV_SPORTPOSE_PLAYER_LIMBS_HPP

#include <array>

#include "opencv2/sportpose/body_model.hpp"

namespace cv {
namespace sportpose {
namespace detail {

//! A limb by its posing features and the body's lengths of its two segments.
struct LimbSpec
{
    int root, mid, end;               // posing features
    double BodyDimensions::*upper;    // root -> mid
    double BodyDimensions::*lower;    // mid -> end
    bool leg;                         // a leg (hip, knee, ankle), else an arm
    bool left;                        // the player's left side
};

//! Left leg, left arm, right leg, right arm: the order of KeyframeChoices::placements.
inline const std::array<LimbSpec, 4> kPlacedLimbs = {{
    {FEATURE_L_HIP, FEATURE_L_KNEE, FEATURE_L_ANKLE, &BodyDimensions::thigh, &BodyDimensions::shank, true, true},
    {FEATURE_L_SHOULDER, FEATURE_L_ELBOW, FEATURE_L_WRIST, &BodyDimensions::upper_arm, &BodyDimensions::forearm, false, true},
    {FEATURE_R_HIP, FEATURE_R_KNEE, FEATURE_R_ANKLE, &BodyDimensions::thigh, &BodyDimensions::shank, true, false},
    {FEATURE_R_SHOULDER, FEATURE_R_ELBOW, FEATURE_R_WRIST, &BodyDimensions::upper_arm, &BodyDimensions::forearm, false, false},
}};

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
