// This file is part of sportpose. Projection of world points and segments to the image, clipped to what can
// be drawn: the part in front of the camera, inside the image.
#ifndef SPORTPOSE_OVERLAY_CLIPPED_PROJECTION_HPP
#define SPORTPOSE_OVERLAY_CLIPPED_PROJECTION_HPP

#include <opencv2/core.hpp>
#include <opencv2/sportpose/camera.hpp>

namespace sportpose_overlay {

/** @brief Projects with one frame's PinholeCamera, clipping in 3D against a near plane and in 2D against the
image.

A segment whose far end lies behind the camera (a floor grid under a telephoto lens reaches behind it) is cut
where it crosses the plane `near` metres in front of the camera before it is projected: projecting a point
behind the camera would mirror it through the centre and draw a line across the whole image. The projected part
is then cut to the image grown by `margin` pixels (Liang–Barsky), so huge coordinates near the near plane never
reach the rasteriser.
*/
class ClippedProjection
{
public:
    //! @param camera the frame's camera; @param image_size the image; @param margin pixels beyond the border
    //! still kept (a line's half width); @param near metres in front of the camera
    ClippedProjection(const cv::sportpose::PinholeCamera& camera, cv::Size image_size, double margin,
                      double near = 0.05);

    //! The image of @p world; false when it is behind the near plane or outside the grown image.
    bool point(const cv::Vec3d& world, cv::Point2d& image) const;
    //! The visible part of the segment @p a -> @p b; false when nothing of it is.
    bool segment(const cv::Vec3d& a, const cv::Vec3d& b, cv::Point2d& image_a, cv::Point2d& image_b) const;
    //! The depth of @p world along the optical axis (camera z), metres.
    double depth(const cv::Vec3d& world) const;
    //! Pixels per metre for a small object at @p world facing the camera (fx / depth); 0 behind the camera.
    double pixelsPerMetre(const cv::Vec3d& world) const;
    //! The camera.
    const cv::sportpose::PinholeCamera& camera() const { return camera_; }

private:
    cv::Point2d pixel(const cv::Vec3d& in_camera) const;
    bool clip2d(cv::Point2d& a, cv::Point2d& b) const;

    cv::sportpose::PinholeCamera camera_;
    cv::Matx33d camera_R_world_;
    cv::Vec3d camera_t_world_;
    double near_;
    double x0_, y0_, x1_, y1_;  //!< the grown image
};

}  // namespace sportpose_overlay

#endif
