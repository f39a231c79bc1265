// This file is part of sportpose, a module in the style of OpenCV contrib.
#ifndef OPENCV_SPORTPOSE_RECONSTRUCTION_IO_HPP
#define OPENCV_SPORTPOSE_RECONSTRUCTION_IO_HPP

#include <opencv2/core.hpp>

#include "opencv2/sportpose/reconstruction.hpp"

namespace cv {
namespace sportpose {

//! @addtogroup sportpose
//! @{

/** @brief The reconstruction file (doc/formats.md) as JSON text.

`"format": "sportpose-recon"`, `"version": 1`, then image_size, fps, frame_range, floor.world_corners (an empty
list when the scene had no floor rectangle), cameras, players (segments by BodyDimensions::segmentNames(),
failed_keyframes, frames with the 14 joints, the root pose, the local rotation of every joint but the root and,
on key-frames, reprojection_px) and balls. It also holds the reasons of failures
(`failures` of players and balls, `failed_camera_keyframes` and `camera_failures`) and the balls'
`failed_keyframes`. Throws cv::Exception (StsInternal) naming the field when a number is not finite: a NaN in a
reconstruction is a bug upstream, never something to write.
@param reconstruction the reconstruction
*/
CV_EXPORTS String formatReconstruction(const Reconstruction& reconstruction);

/** @brief Writes a reconstruction file (see formatReconstruction()) atomically: to a temporary file beside
@p path, then renamed onto it, so that no half-written file is ever left behind.
@param path the file to write
@param reconstruction the reconstruction
*/
CV_EXPORTS_W void writeReconstruction(const String& path, const Reconstruction& reconstruction);

/** @brief Reads a reconstruction file written by writeReconstruction(); the result equals what was written.

Unknown fields are ignored. A malformed file throws cv::Exception whose message names the file, the field (as a
path such as `players[0].frames[3].joints.l_knee`) and the problem: a wrong format or a newer version, a missing
field, a string where a number belongs, a number that is not finite, a missing joint or segment, a non-unit
quaternion, frames out of order or outside the frame range, and so on.
@param path the file to read
*/
CV_EXPORTS_W Reconstruction readReconstruction(const String& path);

/** @brief Parses a reconstruction held in memory; see readReconstruction().
@param text the file contents (JSON)
@param name the name to use in error messages (usually the file name)
*/
CV_EXPORTS_W Reconstruction parseReconstruction(const String& text, const String& name = "reconstruction");

//! @}

}  // namespace sportpose
}  // namespace cv

#endif
