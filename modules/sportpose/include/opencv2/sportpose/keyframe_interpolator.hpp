// This file is part of sportpose, a module in the style of OpenCV contrib.
#ifndef OPENCV_SPORTPOSE_KEYFRAME_INTERPOLATOR_HPP
#define OPENCV_SPORTPOSE_KEYFRAME_INTERPOLATOR_HPP

#include <opencv2/core.hpp>

#include <vector>

#include "opencv2/sportpose/body_model.hpp"
#include "opencv2/sportpose/reconstruction.hpp"

namespace cv {
namespace sportpose {

//! @addtogroup sportpose
//! @{

/** @brief Fills every frame of a frame range from the key-frames of one track (@cite Unzueta2014, section 2).

Cameras, players and balls each have their own key-frames. In the linear mode (the paper's) positions move on
straight segments and orientations turn by SLERP along the shorter arc; the smooth mode (beyond the paper) uses
non-uniform Catmull–Rom for positions and squad with time-weighted control points for orientations, which is C1
in time at the key-frames. A camera's centre (not its tvec) is the position, camera_R_world the orientation, and
fx, fy, cx, cy are always linear. A player interpolates its root position, root orientation and every local joint
rotation; the kinematic constraints (joint limits, then the floor) are then applied again with
ConstrainedIKSkeleton::enforceConstraints() and the joints recomputed from the result.

Foot locking (beyond the paper, Params::foot_locking): where the same ankle is a floor contact
(ReconstructionPlayerFrame::contacts) at two consecutive key-frames, the foot is planted in between. Its ankle
moves on the straight segment between its two key positions, which is standing still when they coincide, instead
of swinging along the arc that interpolated leg rotations draw; the pose is then solved again by
ConstrainedIKSkeleton with every other posing feature where the interpolated pose put it, so the rest of the
body keeps its motion and the leg bends to keep the foot down.

Every method returns one entry per frame of @p frame_range, in frame order. A key-frame inside the range is copied
as it is (`keyframe` = true); every other frame has `keyframe` = false (and, for players, `reprojection_px` =
NaN). Before the first and after the last key-frame a track holds its end value. Key-frames outside the range
still shape the frames inside it. An empty key-frame list gives an empty result (a track with nothing solved).
Key-frames must be sorted by strictly increasing frame; anything else throws cv::Exception (StsBadArg).
*/
class CV_EXPORTS_W KeyframeInterpolator : public Algorithm
{
public:
    //! How frames between key-frames are filled.
    enum Mode
    {
        INTERPOLATION_LINEAR = 0,  //!< positions linear, orientations SLERP (the paper's)
        INTERPOLATION_SMOOTH = 1   //!< positions Catmull–Rom, orientations squad: C1 in time
    };

    //! Options.
    struct CV_EXPORTS_W_SIMPLE Params
    {
        CV_WRAP Params() {}
        CV_PROP_RW int mode = INTERPOLATION_LINEAR;  //!< a Mode value
        CV_PROP_RW bool apply_constraints = true;    //!< put interpolated player poses back into the limits, floor
        CV_PROP_RW bool foot_locking = false;        //!< plant an ankle that is a contact at both ends of a segment
    };

    /** @brief Creates an interpolator.
    @param params the options (mode must be a Mode value) */
    CV_WRAP static Ptr<KeyframeInterpolator> create(const KeyframeInterpolator::Params& params =
                                                        KeyframeInterpolator::Params());

    CV_WRAP virtual KeyframeInterpolator::Params getParams() const = 0;                //!< the options
    CV_WRAP virtual void setParams(const KeyframeInterpolator::Params& params) = 0;  //!< sets the options

    /** @brief Cameras of every frame of @p frame_range from camera key-frames.
    @param keyframes the key-frame cameras, strictly increasing frames (their `keyframe` flag is ignored)
    @param frame_range first and last frame, inclusive, first <= last */
    CV_WRAP virtual std::vector<ReconstructionCamera> interpolateCameras(
        const std::vector<ReconstructionCamera>& keyframes, const Vec2i& frame_range) const = 0;

    /** @brief Frames of one player over @p frame_range from its solved key-frames.
    @param keyframes the solved key-frames, strictly increasing frames (failed key-frames are simply not given)
    @param body the player's body dimensions: joints of the interpolated frames, constraints
    @param frame_range first and last frame, inclusive, first <= last */
    CV_WRAP virtual std::vector<ReconstructionPlayerFrame> interpolatePlayer(
        const std::vector<ReconstructionPlayerFrame>& keyframes, const BodyDimensions& body,
        const Vec2i& frame_range) const = 0;

    /** @brief Positions of one ball over @p frame_range from its placed key-frames.
    @param keyframes the placed key-frames, strictly increasing frames
    @param frame_range first and last frame, inclusive, first <= last */
    CV_WRAP virtual std::vector<ReconstructionBallFrame> interpolateBall(
        const std::vector<ReconstructionBallFrame>& keyframes, const Vec2i& frame_range) const = 0;
};

//! @}

}  // namespace sportpose
}  // namespace cv

#endif
