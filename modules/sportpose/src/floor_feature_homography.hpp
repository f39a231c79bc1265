// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: the floor homography from floor features (points, points along lines and circles), the linear start
// of FloorCalibrator::calibrateFeatures, and the features' residuals under a homography or a camera.
#ifndef OPENCV_SPORTPOSE_FLOOR_FEATURE_HOMOGRAPHY_HPP
#define OPENCV_SPORTPOSE_FLOOR_FEATURE_HOMOGRAPHY_HPP

#include "precomp.hpp"

#include "opencv2/sportpose/floor_features.hpp"

namespace cv {
namespace sportpose {
namespace detail {

/** The homography image_H_floor (floor (a, b, 1) -> image) that the features determine, by a normalised DLT on
floor_H_image in which a point gives two linear equations and each point along a line one (its floor point lies on
the floor line). A circle with five or more points is fitted as an image conic and gives, with every line in view,
the pole-polar correspondence (the pole of the image line is the image of the floor line's pole) and the line's
two intersections with the circle, whose pairing is chosen by the residual of all features. Throws
ERROR_UNSOLVABLE_GEOMETRY, naming @p what, when the features do not determine a homography (parallel lines only,
collinear points...). */
Matx33d featureHomography(const FloorFeatures& features, const char* what);

/** The features' image residuals under a floor -> image homography: a point's two coordinates, each point along a
line its distance to the projected line, each point along a circle its distance to the image of the circle's point
nearest its floor point. Residuals are appended to @p out in the order points, lines, circles. */
void homographyResiduals(const FloorFeatures& features, const Matx33d& image_H_floor, std::vector<double>& out);

//! The number of residuals homographyResiduals() gives for @p features.
int featureResidualCount(const FloorFeatures& features);

/** image_H_floor of a camera: K [r1, floor_y_sign * r2, t], floor coordinates (a, b) to pixels. */
Matx33d cameraFloorHomography(const PinholeCamera& camera, int floor_y_sign);

/** Whether every marked feature point lies on the floor in front of @p camera (its camera ray meets the floor at a
positive depth, for the points along lines and circles; its floor point is in front, for points). */
bool featuresInFront(const FloorFeatures& features, const PinholeCamera& camera, int floor_y_sign);

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
