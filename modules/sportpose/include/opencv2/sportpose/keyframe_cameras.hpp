// This file is part of sportpose, a module in the style of OpenCV contrib.
#ifndef OPENCV_SPORTPOSE_KEYFRAME_CAMERAS_HPP
#define OPENCV_SPORTPOSE_KEYFRAME_CAMERAS_HPP

#include <opencv2/core.hpp>

#include <vector>

#include "opencv2/sportpose/floor_calibrator.hpp"
#include "opencv2/sportpose/scene.hpp"

namespace cv {
namespace sportpose {

//! @addtogroup sportpose
//! @{

//! @brief How the camera of a frame was had.
enum CameraSource
{
    CAMERA_SOURCE_MARKED = 0,        //!< calibrated from the floor marked at that frame
    CAMERA_SOURCE_GIVEN = 1,         //!< given in the scene (`camera.keyframes`)
    CAMERA_SOURCE_INTERPOLATED = 2,  //!< between two key-frames, on the clip's camera model
    CAMERA_SOURCE_TRACKED = 3,       //!< tracked from the video between key-frames
    CAMERA_SOURCE_HELD = 4           //!< before the first or after the last key-frame: the nearest one's
};

//! @brief The name of a CameraSource as the reconstruction file writes it ("marked", "given", "interpolated",
//! "tracked", "held").
CV_EXPORTS_W String cameraSourceName(int source);

//! @brief The camera of a key-frame and where it came from.
struct CV_EXPORTS_W_SIMPLE KeyframeCamera
{
    CV_PROP_RW int frame = 0;                //!< frame number
    CV_PROP_RW PinholeCamera camera;         //!< the camera
    CV_PROP_RW bool from_floor = false;      //!< calibrated from a floor key-frame (else given in the scene)
    CV_PROP_RW FloorCalibration calibration; //!< the calibration details when `from_floor`
};

//! @brief A camera tracked from the video at a frame between key-frames.
struct CV_EXPORTS_W_SIMPLE TrackedCamera
{
    CV_PROP_RW int frame = 0;             //!< frame number
    CV_PROP_RW PinholeCamera camera;      //!< the camera, anchored to the key-frames on both sides
    CV_PROP_RW double residual_px = 0;    //!< RMS image distance of the tracked floor points under it, pixels
};

//! @brief The cameras of a scene's key-frames, and the floor key-frames that could not be calibrated.
struct CV_EXPORTS_W_SIMPLE KeyframeCameras
{
    CV_PROP_RW std::vector<KeyframeCamera> cameras;  //!< sorted by frame, one per camera key-frame
    CV_PROP_RW int floor_y_sign = 1;                 //!< FloorCalibration::floor_y_sign of the floor key-frames
    CV_PROP_RW std::vector<int> failed_frames;       //!< floor key-frames that could not be calibrated
    CV_PROP_RW std::vector<String> failures;         //!< why, one line per failed frame
    CV_PROP_RW double fps = 25.0;                    //!< the scene's frame rate: the frames' times are frame / fps
    /** The clip's CameraModel (sceneCameraModel()), or -1 for Scene::CAMERA_MODEL_INDEPENDENT (then at()
    interpolates as KeyframeInterpolator does: centre and focal linear, rotation SLERP). */
    CV_PROP_RW int model = -1;
    CV_PROP_RW std::vector<TrackedCamera> tracked;   //!< cameras tracked from the video, sorted by frame

    /** @brief The camera of @p frame: the key-frame camera nearest in time (the earlier one on a tie).
    @param frame a frame number */
    const PinholeCamera& nearest(int frame) const;
    /** @brief The camera at @p frame on the clip's camera model: a key-frame's own, a tracked one, or between two
    key-frames the rotation SLERPed about the centre (fixed for "ptz" and "static", linear for "free"), the focal
    interpolated in log scale (linearly for a scene without `camera.model`); before the first and after the last
    key-frame the nearest one's.
    @param frame a frame number */
    CV_WRAP PinholeCamera at(int frame) const;
    //! @brief How at() has the camera of @p frame (a CameraSource).
    CV_WRAP int sourceAt(int frame) const;
    /** @brief The same cameras with a key-frame added at each of @p frames that has none, holding at(frame)
    (marked as not from the floor): what a consumer that reads nearest() needs to see every frame's own camera.
    @param frames frame numbers */
    CV_WRAP KeyframeCameras sampledAt(const std::vector<int>& frames) const;
    //! @brief The world corners c1..c4 of the scene's floor rectangle (see FloorCalibration::floorToWorld).
    //! @param rectangle the rectangle's size, metres
    std::vector<Vec3d> worldCorners(const Size2d& rectangle) const;
};

/** @brief Solves the camera of every camera key-frame of a scene.

Floor key-frames are calibrated with FloorCalibrator: with `Scene::INTRINSICS_FIXED` one focal is estimated
jointly over all of them, with `INTRINSICS_PER_KEYFRAME` each has its own (zoom) and a key-frame that cannot be
calibrated is listed in `failed_frames` while the others are kept. With a `camera.model` every key-frame's
marks (corners, points, lines, circles) are calibrated alone, then all together on the model
(FloorCalibrator::calibrateFeatureViews): "ptz" shares one optical centre, "static" one camera. A key-frame that
contradicts the shared centre (its residual under the model more than three times its own and over 2 px) is
named in `failed_frames` and the others are solved again without it. With `pixel_aspect` the marks are
calibrated in square pixels and the cameras get fy = pixel_aspect * fx. `Scene::principal_point` and `Scene::focal`
fix those values. Cameras given in `Scene::camera_keyframes` are used as they are and take precedence over a
floor key-frame of the same frame. Throws cv::Exception when no camera at all can be had (ERROR_UNSOLVABLE_GEOMETRY
for unsolvable floors).
@param scene the scene
*/
CV_EXPORTS_W KeyframeCameras solveKeyframeCameras(const Scene& scene);

//! @}

}  // namespace sportpose
}  // namespace cv

#endif
