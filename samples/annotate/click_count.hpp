// This file is part of sportpose. How many clicks a scene's player marks cost in the annotator: the scene marked
// again through the same handlers as the window, as a user would, with or without the proposals.
#ifndef SPORTPOSE_ANNOTATE_CLICK_COUNT_HPP
#define SPORTPOSE_ANNOTATE_CLICK_COUNT_HPP

#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/sportpose/scene.hpp>

#include "proposals.hpp"

namespace sportpose_annotate {

struct ClickCount
{
    int keyframes = 0;  //!< player key-frames marked
    int clicks = 0;     //!< mouse clicks (a mark placed, a point selected)
    int drags = 0;      //!< proposed points dragged to their mark
    int keys = 0;       //!< keys pressed (p, s, h, c, Enter, Tab, x, frame steps are not counted: the trackbar)
    int accepted = 0;   //!< proposed points kept where they were proposed
    double max_px = 0;  //!< the largest distance between a mark made and the scene's mark
    int mismatches = 0; //!< marks, hints or contacts that differ from the scene's (0: the scene was reproduced)
    double perKeyframe() const { return keyframes ? (double)(clicks + drags) / keyframes : 0; }
};

/** @brief Marks the players of @p target again, key-frame after key-frame in frame order, one player after the
other, starting from @p target without its player key-frames (its floor, cameras and balls kept).

Without proposals (@p frames empty) each key-frame is marked as the vtest events are: `p`, a click per marked
point in the on-screen order (`s` for the others), its hints and contact keys right after its click. With
proposals, on a key-frame the player has one: each proposed point more than @p tolerance_px from the scene's mark
is dragged there, Enter accepts, the points the tracker lost are clicked (or skipped), a proposed point the scene
leaves unmarked is clicked and removed (`x`), and a point with a hint or a contact is clicked to select it.
@param events if not null, receives the events in the `--replay` format
*/
ClickCount countClicks(const cv::sportpose::Scene& target, int frame_count, Proposer::FrameSourceFn frames,
                       double tolerance_px, nlohmann::json* events = nullptr);

//! @p target without its players' key-frames: where countClicks() starts (and a replay of its events does).
cv::sportpose::Scene withoutPlayerMarks(const cv::sportpose::Scene& target);

}  // namespace sportpose_annotate

#endif
