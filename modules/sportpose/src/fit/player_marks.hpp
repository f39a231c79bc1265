// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: what PlayerFitter refuses in the marks it is given in code (a scene file is checked by its reader).
#ifndef OPENCV_SPORTPOSE_PLAYER_MARKS_HPP
#define OPENCV_SPORTPOSE_PLAYER_MARKS_HPP

#include "precomp.hpp"
#include "opencv2/sportpose/scene.hpp"

namespace cv {
namespace sportpose {
namespace detail {

/** Throws cv::Exception (StsBadArg), naming @p who and the field, where a key-frame cannot be read as marks: a
per-feature vector (keypoints, marked, depth_hints, contacts) that is not one entry per posing feature, same_depth
neither empty nor that, a marked key-point that is not finite, a depth hint other than -1, 0, +1 or on a joint
without a parent. The solver indexes these vectors by feature: a short one would be read past its end. */
void checkKeyframeMarks(const ScenePlayerKeyframe& keyframe, const String& who);

//! checkKeyframeMarks() on every key-frame of @p player, and its key-frames in increasing frame order.
void checkPlayerMarks(const ScenePlayer& player);

/** True where @p keyframe leaves open which side of its depth ambiguity @p feature is on: no depth hint, and not
marked at its parent's depth. Whether the feature is marked, or held on the floor as a contact, is the caller's to
add. Pass the key-frame as the user marked it (not one carrying the pose prior's guessed hints) where a guess
should leave the joint open. */
inline bool sideLeftOpen(const ScenePlayerKeyframe& keyframe, int feature)
{
    return keyframe.depth_hints[feature] == 0 && !keyframe.isSameDepth(feature);
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
