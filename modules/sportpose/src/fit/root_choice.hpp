// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: the limb roots that no hint decides, chosen over the key-frames together.
#ifndef OPENCV_SPORTPOSE_FIT_ROOT_CHOICE_HPP
#define OPENCV_SPORTPOSE_FIT_ROOT_CHOICE_HPP

#include "fit/keyframe_solve.hpp"

namespace cv {
namespace sportpose {
namespace detail {

/** The limb roots (nearer or farther on a joint's ray) that no hint decides, chosen jointly over the solved
key-frames in time order: the least sum of each choice's joint-limit cost plus FitTuning::root_smoothness times how
far the limb's joints travel, relative to their root, between neighbouring key-frames (smoothestLimbPlacements());
the key-frames whose roots change are solved again with them. */
void chooseRootsOverTime(const FitContext& ctx, const ScenePlayer& player, const std::vector<PinholeCamera>& cameras,
                         const BodyDimensions& body, std::vector<PlayerKeyframeFit>& fits,
                         std::vector<KeyframeChoices>& choices);

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
