// This file is part of sportpose. The 3D view: the reconstruction (floor grid, the video camera, skeletons,
// balls) seen from a free viewpoint that the mouse orbits, so that depth errors the frame view hides show.
#ifndef SPORTPOSE_ANNOTATE_ORBIT_VIEW_HPP
#define SPORTPOSE_ANNOTATE_ORBIT_VIEW_HPP

#include <opencv2/core.hpp>
#include <opencv2/sportpose/camera.hpp>
#include <opencv2/sportpose/reconstruction.hpp>

namespace sportpose_annotate {

/** @brief An orbiting viewpoint around a target on the floor, and the drawing from it.

Left drag turns (azimuth) and tilts (elevation, kept between 2 and 89 degrees above the floor); right drag or
the wheel zooms; middle drag or Shift + left drag pans along the floor.
*/
class OrbitView
{
public:
    explicit OrbitView(cv::Size size = cv::Size(640, 480)) : size_(size) {}
    void handleMouse(int event, int x, int y, int flags);
    //! Back to the default viewpoint, fitted to the reconstruction at the next render().
    void reset() { placed_ = false; }
    //! The viewing camera (world -> view image).
    cv::sportpose::PinholeCamera camera() const;
    //! Draws @p reconstruction at @p frame (nothing but the grid when @p ok is false).
    cv::Mat render(const cv::sportpose::Reconstruction& reconstruction, bool ok, int frame);
    double azimuth() const { return azimuth_; }
    double elevation() const { return elevation_; }
    double distance() const { return distance_; }

private:
    void place(const cv::sportpose::Reconstruction& reconstruction, int frame);
    cv::Size size_;
    bool placed_ = false;
    cv::Vec3d target_{0, 0, 0};
    double azimuth_ = -1.2, elevation_ = 0.5, distance_ = 30;
    cv::Point last_{0, 0};
    bool dragging_ = false;
    int drag_kind_ = 0;  // 1 orbit, 2 zoom, 3 pan
};

}  // namespace sportpose_annotate

#endif
