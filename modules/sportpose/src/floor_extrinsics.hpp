// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: the camera pose from a floor homography, and the Rodrigues map with its derivative in fixed-size
// Eigen (cv::Rodrigues goes through InputArray/OutputArray and cv::Mat temporaries, which cost more than the
// whole single-view refinement).
#ifndef OPENCV_SPORTPOSE_FLOOR_EXTRINSICS_HPP
#define OPENCV_SPORTPOSE_FLOOR_EXTRINSICS_HPP

#include "precomp.hpp"

#include <Eigen/Core>

namespace cv {
namespace sportpose {
namespace detail {

/** R = exp([rvec]x), the rotation of a Rodrigues vector. */
Eigen::Matrix3d rotationFromRvec(const Eigen::Vector3d& rvec);

/** The Rodrigues vector of a rotation matrix (angle in [0, pi]). */
Eigen::Vector3d rvecFromRotation(const Eigen::Matrix3d& R);

/** The left Jacobian of SO(3): exp([rvec + d]x) = exp([J_l d]x) exp([rvec]x) to first order, so that the
derivative of R(rvec) X with respect to rvec is -[R X]x J_l. */
Eigen::Matrix3d leftJacobianSO3(const Eigen::Vector3d& rvec);

/** The pose of the camera from K^-1 H = lambda [r1 r2 t] (H: floor (a, b, 1) -> image), orthonormalised by SVD,
with the first floor point in front of the camera. Returns the floor_y_sign that puts the camera on the +Z side
of the world (see FloorCalibration), with camera_R_world already turned to that world frame. */
int extrinsicsFromHomography(const Matx33d& image_H_floor, const Matx33d& K, const Point2d& first_floor_point,
                             Vec3d& rvec, Vec3d& tvec);

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
