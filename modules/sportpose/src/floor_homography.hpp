// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: the plane-to-image homography, the checks on the points that define it, and the closed-form focal
// of FloorCalibrator. Everything here works on caller-owned arrays and fixed-size matrices: no allocation, so
// that the single-view calibration stays in the microsecond range.
#ifndef OPENCV_SPORTPOSE_FLOOR_HOMOGRAPHY_HPP
#define OPENCV_SPORTPOSE_FLOOR_HOMOGRAPHY_HPP

#include "precomp.hpp"

namespace cv {
namespace sportpose {
namespace detail {

/** The floor coordinates (0,0), (A,0), (A,B), (0,B) of a rectangle's corners c1..c4 into `corners`, after
checking both sides are positive and finite (StsOutOfRange otherwise). Implemented in floor_geometry.cpp. */
void rectangleFloorCorners(Size2d rect_size, Point2d corners[4]);

/** Throws StsBadSize unless a view has as many floor as image points, and at least 4. `what` names the view. */
void checkViewPointCounts(int n_image_points, int n_floor_points, const char* what);

/** The first four points fix the homography exactly: throws ERROR_UNSOLVABLE_GEOMETRY when two of them coincide
or three are (nearly) collinear. Messages begin with `what` followed by `suffix`. */
void checkFirstFourInGeneralPosition(const Point2d* points, const char* what, const char* suffix = "");

/** Normalised DLT (Hartley & Zisserman, Alg. 4.2): image ~ H * (a, b, 1), from n >= 4 correspondences, scaled to
unit Frobenius norm. Throws ERROR_UNSOLVABLE_GEOMETRY when the points do not determine a homography (collinear
or repeated). `what` names the input in messages. */
Matx33d floorHomographyDLT(const Point2d* floor_points, const Point2d* image_points, int n, const char* what);

/** Throws StsBadArg unless every floor point maps to the same side of the horizon under `image_H_floor`, i.e.
all could be in front of one camera; a rectangle whose corners are not in order around it (a bow tie) fails. */
void checkAllOnOneSideOfTheHorizon(const Matx33d& image_H_floor, const Point2d* floor_points, int n,
                                   const char* what);

/** The least-squares normal equation aa * u = -ab of the absolute-conic constraints alpha * u + beta = 0 in
u = 1 / f_n^2, summed over one or several homographies (one shared focal). */
struct FocalNormalEquation
{
    double aa = 0;  //!< sum of alpha^2
    double ab = 0;  //!< sum of alpha * beta
};

/** Adds the two constraints of a homography whose principal point has been moved to the origin and whose pixels
were divided by a scale, so that f_n = f / scale (see FloorCalibrator). */
void addFocalConstraints(const Matx33d& centred_scaled_H, FocalNormalEquation& equation);

/** Least-squares focal from the summed constraints: f = scale / sqrt(u). Returns a non-positive value when the
constraints do not observe the focal (u <= 0, or all alphas vanish). */
double focalFromConstraints(const FocalNormalEquation& equation, double scale);

/** The closed-form focal of one view, in pixels, from its floor -> image homography with the principal point
`pp`; `pixel_scale` conditions the equations (the larger image side). Non-positive when unobservable. */
double closedFormFocal(const Matx33d& image_H_floor, const Point2d& pp, double pixel_scale);

/** The normalised homography that closedFormFocal feeds to addFocalConstraints: principal point at the origin,
pixels divided by `pixel_scale`, unit Frobenius norm. */
Matx33d centredScaledHomography(const Matx33d& image_H_floor, const Point2d& pp, double pixel_scale);

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
