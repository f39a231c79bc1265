// This file is part of sportpose, a module in the style of OpenCV contrib.
#ifndef OPENCV_SPORTPOSE_BALL_HPP
#define OPENCV_SPORTPOSE_BALL_HPP

#include <opencv2/core.hpp>

#include "opencv2/sportpose/camera.hpp"

namespace cv {
namespace sportpose {

//! @addtogroup sportpose
//! @{

/** @brief The 3D position of a ball marked in one image.

With `has_ground`, `ground` is the floor point under the ball: the ball lies on the vertical line through that
floor point, at the height where the line comes closest to the camera ray through `image` (never below the
floor). Without it the ball lies on the floor, where the ray through `image` meets it.
@param camera the camera of the frame
@param image the ball, pixels
@param has_ground whether `ground` was marked
@param ground the floor point under the ball, pixels
@return the world position, metres
Throws cv::Exception (ERROR_UNSOLVABLE_GEOMETRY) when a ray that must meet the floor does not.
*/
CV_EXPORTS_W Vec3d ballPosition(const PinholeCamera& camera, const Point2d& image, bool has_ground = false,
                                const Point2d& ground = Point2d());

//! @}

}  // namespace sportpose
}  // namespace cv

#endif
