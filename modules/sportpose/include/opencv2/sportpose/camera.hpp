// This file is part of sportpose, a module in the style of OpenCV contrib.
#ifndef OPENCV_SPORTPOSE_CAMERA_HPP
#define OPENCV_SPORTPOSE_CAMERA_HPP

#include <opencv2/core.hpp>

namespace cv {
namespace sportpose {

//! @addtogroup sportpose
//! @{

/** @brief An OpenCV pinhole camera without distortion, posed in the world frame.

The camera maps a world point to the image as \f$x_{cam} = R X_{world} + t\f$,
\f$u = f_x x/z + c_x\f$, \f$v = f_y y/z + c_y\f$, with \f$R\f$ the rotation whose Rodrigues vector is `rvec`, so
(`rvec`, `tvec`) is camera_T_world in the naming of Sophus. Pixel coordinates are OpenCV's: the origin is the
centre of the top-left pixel.
*/
struct CV_EXPORTS_W_SIMPLE PinholeCamera
{
    CV_PROP_RW double fx = 1.0;  //!< focal length along x, pixels
    CV_PROP_RW double fy = 1.0;  //!< focal length along y, pixels
    CV_PROP_RW double cx = 0.0;  //!< principal point x, pixels
    CV_PROP_RW double cy = 0.0;  //!< principal point y, pixels
    CV_PROP_RW Vec3d rvec;       //!< Rodrigues vector of camera_R_world
    CV_PROP_RW Vec3d tvec;       //!< translation of camera_T_world, metres

    //! The 3x3 intrinsic matrix K.
    Matx33d K() const;
    //! camera_R_world, the rotation matrix of `rvec`.
    Matx33d R() const;
    //! The camera centre in the world frame, \f$-R^T t\f$.
    Vec3d position() const;
    //! A world point in the camera frame.
    Vec3d toCamera(const Vec3d& world_point) const;
    /** @brief Projects a world point to the image.
    The point must be in front of the camera (positive depth); behind it the result is meaningless. */
    Point2d project(const Vec3d& world_point) const;
    //! The unit direction, in the world frame, of the camera ray through an image point.
    Vec3d rayDirection(const Point2d& image_point) const;
    /** @brief The floor point (Z = 0) seen at an image point: where its camera ray meets the floor.
    Throws cv::Exception (ERROR_UNSOLVABLE_GEOMETRY) when the ray does not go down to the floor in front of the
    camera (the point is on or above the horizon). */
    Vec3d floorPoint(const Point2d& image_point) const;

    //! Writes the camera (fx, fy, cx, cy, rvec, tvec) into an open FileStorage node.
    void write(FileStorage& fs) const;
    //! Reads a camera written by write(); throws cv::Exception when a field is missing or not finite.
    void read(const FileNode& node);
};

//! @brief Writes @p camera as a map named @p name (OpenCV persistence idiom).
CV_EXPORTS void write(FileStorage& fs, const String& name, const PinholeCamera& camera);
//! @brief Reads a camera written by write(); an empty node yields @p default_value.
CV_EXPORTS void read(const FileNode& node, PinholeCamera& camera,
                     const PinholeCamera& default_value = PinholeCamera());

//! @}

}  // namespace sportpose
}  // namespace cv

#endif
