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
the floor line). When points and lines leave one or two degrees of freedom, the homographies of the DLT's three smallest
singular vectors are searched against all features; a circle with five or more points, fitted as an image conic,
gives the homographies that map it onto its floor circle (a three-parameter family, searched on a grid). The best
start, polished by LM, is returned. With @p floor_y_sign
+1 or -1 only homographies of that orientation are taken (a view symmetric about a line, such as a midfield view
of the halfway line, the centre circle and a touch line, fits its mirror image as well). Throws
ERROR_UNSOLVABLE_GEOMETRY, naming @p what, when the features do not determine a homography (parallel lines only,
collinear points...). */
Matx33d featureHomography(const FloorFeatures& features, const char* what, int floor_y_sign = 0);

/** The floor_y_sign (see FloorCalibration) of a floor -> image homography, at a floor point seen at
@p image_point in front of the camera. */
int homographyFloorYSign(const Matx33d& image_H_floor, const Point2d& image_point);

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
