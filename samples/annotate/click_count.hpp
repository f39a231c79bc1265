// This file is part of sportpose. How many clicks a scene's floor corners and player marks cost in the annotator:
// the scene marked again through the same handlers as the window, as a user would, with or without the proposals.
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
    int floor_keyframes = 0;  //!< floor key-frames marked (the corners of every one but the first)
    int floor_clicks = 0;     //!< of `clicks`, those on floor corners
    int floor_drags = 0;      //!< of `drags`, proposed floor corners dragged to their mark
    //! Clicks and drags per player key-frame.
    double perKeyframe() const
    {
        return keyframes ? (double)(clicks - floor_clicks + drags - floor_drags) / keyframes : 0;
    }
    //! Clicks and drags per floor key-frame.
    double perFloorKeyframe() const
    {
        return floor_keyframes ? (double)(floor_clicks + floor_drags) / floor_keyframes : 0;
    }
    //! Clicks and drags per key-frame of either kind.
    double perAnyKeyframe() const
    {
        return keyframes + floor_keyframes ? (double)(clicks + drags) / (keyframes + floor_keyframes) : 0;
    }
};

/** @brief Marks the floor and the players of @p target again, as a user would, starting from
startingScene(@p target).

First the floor corners of every floor key-frame but the first, in frame order: without proposals (@p frames
empty) `f` and a click per corner; with them, `f`, Enter when the floor's corners (and nothing else) are proposed
there, and a drag for each proposed corner more than @p tolerance_px from the scene's (else the four clicks). Then the
players, key-frame after key-frame in frame order, one player after the other. Without proposals each key-frame is
marked as the vtest events are: `p`, a click per marked point in the on-screen order (`s` for the others), its hints
and contact keys right after its click. With proposals, on a key-frame the player has one: each proposed point
more than @p tolerance_px from the scene's mark is dragged there, Enter accepts, the points the tracker lost are
clicked (or skipped), a proposed point the scene leaves unmarked is clicked and removed (`x`), and a point with a
hint or a contact is clicked to select it.
@param events if not null, receives the events in the `--replay` format
*/
ClickCount countClicks(const cv::sportpose::Scene& target, int frame_count, Proposer::FrameSourceFn frames,
                       double tolerance_px, nlohmann::json* events = nullptr);

/** @p target without its players' key-frames and without the floor key-frames that countClicks() marks again (those
with corners and nothing else, but the first): where countClicks() starts (and a replay of its events does). */
cv::sportpose::Scene startingScene(const cv::sportpose::Scene& target);

}  // namespace sportpose_annotate

#endif
