// This file is part of sportpose, a module in the style of OpenCV contrib.
#ifndef OPENCV_SPORTPOSE_FLOOR_TRACKING_HPP
#define OPENCV_SPORTPOSE_FLOOR_TRACKING_HPP

#include <opencv2/core.hpp>

#include <vector>

#include "opencv2/sportpose/keyframe_cameras.hpp"
#include "opencv2/sportpose/scene.hpp"

namespace cv {
namespace sportpose {

//! @addtogroup sportpose
//! @{

/** @brief The floor's image motion from one frame of a video to the next, as FloorTracker measures it.

On a plane the image motion between two views is a homography; `next_H_previous` maps a floor pixel of frame
`frame - 1` to the same floor point's pixel in `frame`. */
struct CV_EXPORTS_W_SIMPLE FloorMotion
{
    CV_PROP_RW int frame = 0;           //!< the later frame: the motion is from `frame - 1` to `frame`
    CV_PROP_RW bool ok = false;         //!< enough floor points tracked, and agreeing on one homography
    CV_PROP_RW Matx33d next_H_previous = Matx33d::eye();  //!< pixels of frame - 1 to pixels of frame
    CV_PROP_RW int tracked = 0;         //!< points tracked both ways (forward-backward check passed)
    CV_PROP_RW int inliers = 0;         //!< of those, how many agree with `next_H_previous` (RANSAC)
    CV_PROP_RW double rms_px = 0;       //!< RMS transfer error of the inliers under `next_H_previous`, pixels
    CV_PROP_RW std::vector<Point2f> previous_points;  //!< the inliers in frame - 1, pixels
    CV_PROP_RW std::vector<Point2f> next_points;      //!< the same points in frame, pixels
    /** One id per inlier: the same id in consecutive motions is the same floor point followed on, so that a chain
    of motions can hold on to where it put that point on the floor; empty when the points are not followed on. */
    CV_PROP_RW std::vector<int> ids;
};

/** @brief Measures how the floor moves in a video from frame to frame.

Corners of the floor region (cv::goodFeaturesToTrack @cite ShiTomasi1994) are followed into the next frame by pyramidal
Lucas-Kanade (cv::calcOpticalFlowPyrLK @cite Bouguet2000), kept only where tracking back returns to the start, and
a homography is fitted to them with RANSAC (cv::findHomography, refined on its inliers). The floor region is the
image below the horizon of the frame's camera on the clip's camera model, with every player's and ball's marks
masked out (see trackVideo()), so that the players' own motion does not move the floor.
*/
class CV_EXPORTS_W FloorTracker : public Algorithm
{
public:
    //! Options of the tracking; the defaults suit broadcast footage from 320 x 180 to 1920 x 1080.
    struct CV_EXPORTS_W_SIMPLE Params
    {
        CV_WRAP Params() {}
        /** Corners detected per frame, at most (1..100000): more points give a steadier homography at a
        proportional cost. */
        CV_PROP_RW int max_points = 600;
        /** cv::goodFeaturesToTrack's quality level (0..1, relative to the best corner): grass is weakly
        textured, so this is lower than OpenCV's usual 0.01. */
        CV_PROP_RW double quality_level = 0.003;
        /** Least distance between two corners, pixels (> 0), as a fraction of the image height: spreads the points
        over the floor instead of bunching them on its lines. */
        CV_PROP_RW double min_distance = 0.015;
        //! Side of the Lucas-Kanade window, pixels (odd, >= 5): larger windows follow blurred or noisy grass.
        CV_PROP_RW int window_px = 21;
        //! Pyramid levels above the image (0..8): each doubles the largest motion followed between two frames.
        CV_PROP_RW int pyramid_levels = 3;
        /** A point tracked forward and back must return within this distance of where it started, pixels (> 0):
        drops points that slid along a line or were covered. */
        CV_PROP_RW double max_forward_backward_px = 0.5;
        //! RANSAC's inlier threshold of cv::findHomography, pixels (> 0).
        CV_PROP_RW double ransac_threshold_px = 1.0;
        //! Inliers needed for a motion to count (>= 8): fewer cannot tell the floor from a player's shirt.
        CV_PROP_RW int min_inliers = 20;
        /** Band below the horizon left out of the floor region, as a fraction of the image height (0..1): the
        camera between key-frames is only known roughly, and what lies beyond the floor (stands, crowd) does not
        move with it. */
        CV_PROP_RW double horizon_margin = 0.08;
        /** Each player's marks are masked by their bounding box grown on every side by this fraction of its
        height (>= 0): the marks are joint centres, the body and its shadow reach further. */
        CV_PROP_RW double player_margin = 0.35;
        /** trackVideo(): from the first frame that looksInterlaced() on, the frames are tracked by their top field
        (keepTopField()): the woven fields of a moving picture comb every edge, and legacy TV footage is
        interlaced. */
        CV_PROP_RW bool deinterlace = true;

        //! Writes the options as a FileStorage map.
        void write(FileStorage& fs) const;
        //! Reads options written by write(); fields that are absent keep their defaults.
        void read(const FileNode& node);
    };

    /** @brief Creates a tracker.
    @param params the options; see Params. */
    CV_WRAP static Ptr<FloorTracker> create(const FloorTracker::Params& params = FloorTracker::Params());

    //! @brief The current options.
    CV_WRAP virtual FloorTracker::Params getParams() const = 0;
    //! @brief Replaces the options; throws cv::Exception when one is out of range.
    CV_WRAP virtual void setParams(const FloorTracker::Params& params) = 0;

    /** @brief The floor's motion from one image to the next.
    @param previous the earlier image (8-bit, grey or BGR)
    @param next the later image, same size and type
    @param floor_mask where the floor is in @p previous (8-bit, non-zero on the floor), or empty for everywhere
    @return the motion; `frame` is left 0 and `ok` says whether it could be measured */
    CV_WRAP virtual FloorMotion track(InputArray previous, InputArray next, InputArray floor_mask = noArray()) const = 0;

    /** @brief The floor's motion through a scene's video, frame by frame.
    Decodes @p video (cv::VideoCapture; frame 0 is the first decoded frame) up to frame `frames[1]`, and measures
    the motion into every frame from `frames[0] + 1` to `frames[1]` within floorTrackingMask(). The points that
    agree with a motion are followed on into the next one (FloorMotion::ids), and new corners are added where the
    floor has none, up to Params::max_points. Throws
    cv::Exception (StsBadArg) naming the video when it cannot be opened, its frame size is not the scene's, or it
    ends before `frames[1]`.
    @param video the video file
    @param scene the scene (image size, players' and balls' marks)
    @param cameras the key-frame cameras (their camera at every frame places the horizon)
    @param frames the first and last frame, inclusive
    @return one FloorMotion per frame from `frames[0] + 1` to `frames[1]` */
    CV_WRAP virtual std::vector<FloorMotion> trackVideo(const String& video, const Scene& scene,
                                                        const KeyframeCameras& cameras, Vec2i frames) const = 0;
};

/** @brief Where the floor of a frame may be tracked: below the horizon of `cameras.at(frame)` by
FloorTracker::Params::horizon_margin, outside every player's and ball's marks (the marks of the player's
key-frames on either side interpolated linearly, held before the first and after the last) grown by
FloorTracker::Params::player_margin.
@param scene the scene
@param cameras the key-frame cameras
@param frame a frame number
@param params the tracking options
@return an 8-bit mask of the scene's image size, 255 on the floor */
CV_EXPORTS_W Mat floorTrackingMask(const Scene& scene, const KeyframeCameras& cameras, int frame,
                                   const FloorTracker::Params& params = FloorTracker::Params());

/** @brief Cameras at the frames between key-frames, measured by chaining the floor's motion from the key-frames.

From every key-frame camera the motions are chained frame by frame: a motion's tracked points are put on the
floor by the camera of the frame they were first seen in (a point followed on through several motions, see
FloorMotion::ids, keeps its floor point: the chain drifts only as its points are replaced), and the camera model's
parameters of the frame the motion ends in are fitted to where they are seen there (CAMERA_MODEL_PTZ: rotation and focal about the key-frame's centre, 4 numbers
that the points fix better than the homography's 8; CAMERA_MODEL_FREE, or no model: the centre too; the principal
point and pixel aspect stay the key-frame's).
Between two key-frames the chain from the earlier one arrives at the later one with a drift; it is spread over the
frames in between in proportion to their distance from the earlier one (rotation, log focal and centre; for
independent errors per frame, the most likely path through both key-frames). Before the first and after the last
key-frame the chain from the nearest key-frame is kept as it is. A frame that can be reached from no key-frame
through motions that are `ok` gets no tracked camera. A CAMERA_MODEL_STATIC clip has no motion to track: its
`tracked` stays empty.
@param cameras the key-frame cameras (their `model` and `floor_y_sign` are used)
@param motions consecutive floor motions (FloorTracker::trackVideo()), sorted by frame
@return one TrackedCamera per frame of the motions' span that is not a key-frame and can be reached, its
`residual_px` the RMS transfer error, under the final cameras, of the tracked points of the motion that reached it */
CV_EXPORTS_W std::vector<TrackedCamera> anchorFloorMotion(const KeyframeCameras& cameras,
                                                          const std::vector<FloorMotion>& motions);

/** @brief The key-frame cameras with a camera tracked from the video at every other frame of the scene's frame
range (FloorTracker::trackVideo() then anchorFloorMotion()).

The tracked span is Scene::frame_range, widened to the nearest key-frame camera beyond either end, so that the
frames near an end are anchored on both sides. The returned cameras' KeyframeCameras::at() gives the tracked
camera between key-frames and KeyframeCameras::sourceAt() says CAMERA_SOURCE_TRACKED there. A
CAMERA_MODEL_STATIC clip is returned as it is.
@param video the video file (relative paths are the caller's: see Scene::video_path)
@param scene the scene
@param cameras solveKeyframeCameras() of the scene
@param params the tracking options */
CV_EXPORTS_W KeyframeCameras trackFloor(const String& video, const Scene& scene, const KeyframeCameras& cameras,
                                        const FloorTracker::Params& params = FloorTracker::Params());

//! @}

}  // namespace sportpose
}  // namespace cv

#endif
