// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: the plane-to-image homography and the closed-form focal of FloorCalibrator.
#ifndef OPENCV_SPORTPOSE_FLOOR_HOMOGRAPHY_HPP
#define OPENCV_SPORTPOSE_FLOOR_HOMOGRAPHY_HPP

#include "precomp.hpp"

namespace cv {
namespace sportpose {
namespace detail {

/** Normalised DLT (Hartley & Zisserman, Alg. 4.2): image ~ H * (a, b, 1). Throws ERROR_UNSOLVABLE_GEOMETRY
when the points do not determine a homography (collinear or repeated). `what` names the input in messages. */
Matx33d floorHomographyDLT(const std::vector<Point2d>& floor_points, const std::vector<Point2d>& image_points,
                           const char* what);

/** The two equations alpha * u + beta = 0 in u = 1 / f_n^2 that the image of the absolute conic gives for a
homography whose principal point has been moved to the origin and whose pixels were divided by a scale, so
that f_n = f / scale (see FloorCalibrator). Appends to `alphas` and `betas`. */
void focalConstraints(const Matx33d& centred_scaled_H, std::vector<double>& alphas, std::vector<double>& betas);

/** Least-squares focal from the stacked constraints: f = scale / sqrt(u). Returns a non-positive value when
the constraints do not observe the focal (u <= 0, or all alphas vanish). */
double focalFromConstraints(const std::vector<double>& alphas, const std::vector<double>& betas, double scale);

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
