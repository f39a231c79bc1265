// This file is part of sportpose, a module in the style of OpenCV contrib.
#ifndef OPENCV_SPORTPOSE_RECONSTRUCTION_HPP
#define OPENCV_SPORTPOSE_RECONSTRUCTION_HPP

#include <opencv2/core.hpp>

#include <limits>
#include <vector>

#include "opencv2/sportpose/body_model.hpp"
#include "opencv2/sportpose/camera.hpp"
#include "opencv2/sportpose/scene.hpp"

namespace cv {
namespace sportpose {

//! @addtogroup sportpose
//! @{

//! @brief The camera of one frame of a reconstruction.
struct CV_EXPORTS_W_SIMPLE ReconstructionCamera
{
    CV_PROP_RW int frame = 0;            //!< frame number
    CV_PROP_RW bool keyframe = false;    //!< a camera key-frame (solved or given), not interpolated
    CV_PROP_RW PinholeCamera camera;     //!< the camera
    /** How the camera was had, a CameraSource (`"source"`: marked, given, interpolated, tracked, held). Read from
    a file without it: marked at key-frames, interpolated elsewhere. */
    CV_PROP_RW int source = 2;
    //! For a tracked camera, the RMS image distance of the tracked floor points under it, pixels; else NaN.
    CV_PROP_RW double tracking_residual_px = std::numeric_limits<double>::quiet_NaN();
};

//! @brief One frame of a player in a reconstruction.
struct CV_EXPORTS_W_SIMPLE ReconstructionPlayerFrame
{
    CV_PROP_RW int frame = 0;                //!< frame number
    CV_PROP_RW bool keyframe = false;        //!< a key-frame of this player
    CV_PROP_RW std::vector<Vec3d> joints;    //!< FEATURE_COUNT posing features, world, metres
    CV_PROP_RW BodyPose pose;                //!< root and local joint rotations
    CV_PROP_RW double reprojection_px = 0;   //!< key-frames: mean marked-to-reprojected distance; else NaN
    /** Key-frames: FEATURE_COUNT flags, 1 where the scene marks the key-point touching the floor (the scene's
    `contacts`); empty when none is marked. The interpolator's foot locking reads it. */
    CV_PROP_RW std::vector<uchar> contacts;
};

//! @brief A player in a reconstruction.
struct CV_EXPORTS_W_SIMPLE ReconstructionPlayer
{
    CV_PROP_RW String id;                                   //!< the player's id
    CV_PROP_RW BodyDimensions body;                         //!< the body dimensions
    CV_PROP_RW std::vector<int> failed_keyframes;           //!< key-frames that could not be solved
    CV_PROP_RW std::vector<String> failures;                //!< why, one line each, same order
    CV_PROP_RW std::vector<ReconstructionPlayerFrame> frames;  //!< frame order
};

//! @brief One frame of a ball in a reconstruction.
struct CV_EXPORTS_W_SIMPLE ReconstructionBallFrame
{
    CV_PROP_RW int frame = 0;          //!< frame number
    CV_PROP_RW bool keyframe = false;  //!< a key-frame of this ball
    CV_PROP_RW Vec3d position;         //!< world, metres
};

//! @brief A ball in a reconstruction.
struct CV_EXPORTS_W_SIMPLE ReconstructionBall
{
    CV_PROP_RW String id;                                 //!< the ball's id
    CV_PROP_RW std::vector<ReconstructionBallFrame> frames;  //!< frame order
    CV_PROP_RW std::vector<int> failed_keyframes;         //!< key-frames whose ball could not be placed
    CV_PROP_RW std::vector<String> failures;              //!< why, one line each, same order
};

/** @brief What `sportpose fit` solves from a scene: cameras, players and balls (doc/formats.md). */
struct CV_EXPORTS_W_SIMPLE Reconstruction
{
    CV_PROP_RW Size image_size;                          //!< pixels
    CV_PROP_RW double fps = 25;                          //!< frames per second
    CV_PROP_RW Vec2i frame_range;                        //!< first and last frame
    CV_PROP_RW std::vector<Vec3d> world_corners;         //!< the floor rectangle's corners c1..c4 (empty: none)
    CV_PROP_RW std::vector<ReconstructionCamera> cameras;  //!< frame order
    CV_PROP_RW std::vector<int> failed_camera_keyframes;   //!< floor key-frames that could not be calibrated
    CV_PROP_RW std::vector<String> camera_failures;        //!< why, one line each, same order
    CV_PROP_RW std::vector<ReconstructionPlayer> players;  //!< scene order
    CV_PROP_RW std::vector<ReconstructionBall> balls;      //!< scene order
};

//! @}

}  // namespace sportpose
}  // namespace cv

#endif
