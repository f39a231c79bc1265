// This file is part of sportpose, a module in the style of OpenCV contrib.
// A camera on the clip's model fitted to floor points seen in the image (internal to the floor tracking).
#ifndef OPENCV_SPORTPOSE_FLOOR_MOTION_CAMERA_HPP
#define OPENCV_SPORTPOSE_FLOOR_MOTION_CAMERA_HPP

#include <opencv2/core.hpp>

#include <vector>

#include "opencv2/sportpose/camera.hpp"

namespace cv {
namespace sportpose {

//! image_H_floor of a camera in world floor coordinates: (x, y, 1) of the world point (x, y, 0) to pixels.
Matx33d imageHWorldFloor(const PinholeCamera& camera);

/** The camera on @p model (a CameraModel; -1 is taken as CAMERA_MODEL_FREE) that sees the world floor points
@p world at @p image best (least squares of image distances): CAMERA_MODEL_PTZ fits rotation and focal about
@p start's centre, CAMERA_MODEL_FREE the centre too; the principal point and fy / fx stay @p start's, which is also
where the fit starts. CAMERA_MODEL_STATIC returns @p start. Throws ERROR_UNSOLVABLE_GEOMETRY with too few points.
@param rms_px if not null, the RMS image distance left, pixels */
PinholeCamera fitCameraToFloorPoints(const std::vector<Vec3d>& world, const std::vector<Point2d>& image,
                                     const PinholeCamera& start, int model, double* rms_px = nullptr);

}  // namespace sportpose
}  // namespace cv

#endif
