// This file is part of sportpose. What sportpose_overlay draws on a frame: the floor, the height check, the
// players, the balls, the scene's marks and the frame label.
#ifndef SPORTPOSE_OVERLAY_OVERLAY_PAINTER_HPP
#define SPORTPOSE_OVERLAY_OVERLAY_PAINTER_HPP

#include <map>
#include <string>
#include <vector>

#include <opencv2/sportpose/reconstruction.hpp>
#include <opencv2/sportpose/scene.hpp>

#include "yuv_canvas.hpp"

namespace sportpose_overlay {

class ClippedProjection;

/** @brief Draws one frame of a reconstruction (and optionally the scene it came from) on a YuvCanvas.

For a frame of the reconstruction's frame range, with that frame's camera: a 1 m grid on the floor over the floor
rectangle and `grid_margin` metres around it (fainter outside the rectangle; without a rectangle, around the
players and balls), the rectangle itself; on camera key-frames the paper's height check, a vertical 1.8 m pole at
each corner (verticalPoleImage()); every player's skeleton, far players first, bones between the 14 posing
features with the player's left in blue, right in orange and the trunk in yellow, the head as a circle of 11 cm,
the player's id above it; every ball with a line down to the floor point under it; with a scene, on its
key-frames, the marked key-points (green circles), their residuals to the reprojected joints (red lines), the
marked floor corners and balls; and a label with the frame number and, on key-frames, a marker naming the tracks
that have a key-frame there. Sizes scale with the image height (as at 1080 lines).
*/
class OverlayPainter
{
public:
    /** @param reconstruction what to draw; @param scene the scene it was solved from, or nullptr
    @param grid_margin metres the grid reaches beyond the floor rectangle */
    OverlayPainter(cv::sportpose::Reconstruction reconstruction, const cv::sportpose::Scene* scene,
                   double grid_margin);

    //! Whether frame @p frame gets drawn on (inside the frame range, with a camera).
    bool draws(long frame) const;
    //! Draws frame @p frame on @p canvas (nothing when draws() is false).
    void paint(long frame, YuvCanvas& canvas) const;

private:
    struct Style;
    void paintFloor(const ClippedProjection& projection, bool camera_keyframe, YuvCanvas& canvas,
                    const Style& style) const;
    void paintPlayer(const ClippedProjection& projection, const cv::sportpose::ReconstructionPlayer& player,
                     const cv::sportpose::ReconstructionPlayerFrame& frame, YuvCanvas& canvas,
                     const Style& style) const;
    void paintBall(const ClippedProjection& projection, const cv::Vec3d& position, YuvCanvas& canvas,
                   const Style& style) const;
    void paintMarks(long frame, const ClippedProjection& projection, YuvCanvas& canvas, const Style& style) const;
    void paintLabel(long frame, const std::string& keyframes, YuvCanvas& canvas, const Style& style) const;

    cv::sportpose::Reconstruction recon_;
    bool has_scene_ = false;
    cv::sportpose::Scene scene_;
    bool has_rectangle_ = false;
    cv::Rect2d rectangle_;  //!< the floor rectangle in world X, Y
    cv::Rect2d grid_;       //!< the grid area in world X, Y
};

}  // namespace sportpose_overlay

#endif
