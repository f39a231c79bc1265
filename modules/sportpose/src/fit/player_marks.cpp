// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "fit/player_marks.hpp"

#include "opencv2/sportpose/body_model.hpp"

namespace cv {
namespace sportpose {
namespace detail {

namespace {

void checkSize(size_t size, const char* field, const String& who, bool may_be_empty = false)
{
    if (size == (size_t)FEATURE_COUNT || (may_be_empty && size == 0))
        return;
    CV_Error(Error::StsBadArg, format("PlayerFitter: %s: %s has %d entries, expected %d (one per posing feature%s)",
                                      who.c_str(), field, (int)size, (int)FEATURE_COUNT,
                                      may_be_empty ? ", or none" : ""));
}

}  // namespace

void checkKeyframeMarks(const ScenePlayerKeyframe& kf, const String& who)
{
    checkSize(kf.keypoints.size(), "keypoints", who);
    checkSize(kf.marked.size(), "marked", who);
    checkSize(kf.depth_hints.size(), "depth_hints", who);
    checkSize(kf.contacts.size(), "contacts", who);
    checkSize(kf.same_depth.size(), "same_depth", who, true);
    for (int i = 0; i < FEATURE_COUNT; ++i)
    {
        const String name = posingFeatureName(i);
        if (kf.marked[i] && !(std::isfinite(kf.keypoints[i].x) && std::isfinite(kf.keypoints[i].y)))
            CV_Error(Error::StsBadArg, "PlayerFitter: " + who + ": the marked key-point \"" + name + "\" is not finite");
        const int hint = kf.depth_hints[i];
        if (hint < -1 || hint > 1)
            CV_Error(Error::StsBadArg, format("PlayerFitter: %s: the depth hint of \"%s\" is +1, -1 or 0, got %d",
                                              who.c_str(), name.c_str(), hint));
        if (hint != 0 && depthHintParent(i) < 0)
            CV_Error(Error::StsBadArg, "PlayerFitter: " + who + ": \"" + name +
                                           "\" has no parent to be nearer or farther than (hints go on elbows, "
                                           "wrists, knees and ankles)");
    }
}

void checkPlayerMarks(const ScenePlayer& player)
{
    for (size_t k = 0; k < player.keyframes.size(); ++k)
    {
        const int frame = player.keyframes[k].frame;
        const String who = "player \"" + player.id + "\", key-frame " + std::to_string(frame);
        checkKeyframeMarks(player.keyframes[k], who);
        if (k > 0 && frame <= player.keyframes[k - 1].frame)
            CV_Error(Error::StsBadArg, "PlayerFitter: " + who + ": the key-frames must be in increasing frame order "
                                       "(after frame " + std::to_string(player.keyframes[k - 1].frame) + ")");
    }
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
