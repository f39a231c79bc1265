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

//! @brief The camera of a key-frame and where it came from.
struct CV_EXPORTS_W_SIMPLE KeyframeCamera
{
    CV_PROP_RW int frame = 0;                //!< frame number
    CV_PROP_RW PinholeCamera camera;         //!< the camera
    CV_PROP_RW bool from_floor = false;      //!< calibrated from a floor key-frame (else given in the scene)
    CV_PROP_RW FloorCalibration calibration; //!< the calibration details when `from_floor`
};

//! @brief The cameras of a scene's key-frames, and the floor key-frames that could not be calibrated.
struct CV_EXPORTS_W_SIMPLE KeyframeCameras
{
    CV_PROP_RW std::vector<KeyframeCamera> cameras;  //!< sorted by frame, one per camera key-frame
    CV_PROP_RW int floor_y_sign = 1;                 //!< FloorCalibration::floor_y_sign of the floor key-frames
    CV_PROP_RW std::vector<int> failed_frames;       //!< floor key-frames that could not be calibrated
    CV_PROP_RW std::vector<String> failures;         //!< why, one line per failed frame
    CV_PROP_RW double fps = 25.0;                    //!< the scene's frame rate: the frames' times are frame / fps

    /** @brief The camera of @p frame: the key-frame camera nearest in time (the earlier one on a tie).
    @param frame a frame number */
    const PinholeCamera& nearest(int frame) const;
    //! @brief The world corners c1..c4 of the scene's floor rectangle (see FloorCalibration::floorToWorld).
    //! @param rectangle the rectangle's size, metres
    std::vector<Vec3d> worldCorners(const Size2d& rectangle) const;
};

/** @brief Solves the camera of every camera key-frame of a scene (CONTRACT §4).

Floor key-frames are calibrated with FloorCalibrator: with `Scene::INTRINSICS_FIXED` one focal is estimated
jointly over all of them, with `INTRINSICS_PER_KEYFRAME` each has its own (zoom) and a key-frame that cannot be
calibrated is listed in `failed_frames` while the others are kept. `Scene::principal_point` and `Scene::focal`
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
