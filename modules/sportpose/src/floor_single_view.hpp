// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: FloorCalibrator on one view, end to end in fixed-size Eigen with no allocation: normalised DLT,
// closed-form focal, extrinsics, and a Levenberg-Marquardt of its own (floor_single_view_lm.hpp). The multi-view
// shared-focal path stays on cv::LMSolver (floor_calibrator.cpp); both minimise the same cost by the same rules.
#ifndef OPENCV_SPORTPOSE_FLOOR_SINGLE_VIEW_HPP
#define OPENCV_SPORTPOSE_FLOOR_SINGLE_VIEW_HPP

#include "precomp.hpp"

namespace cv {
namespace sportpose {
namespace detail {

/** LM stops when no parameter moves by more than this (or no residual exceeds it, in pixels): the focal is a
factor near 1, rotations are radians and translations metres, so this is far below any noise; a tighter value
only buys iterations. Shared by the single-view and the multi-view paths. */
const double kFloorStepTolerance = 1e-9;

/** Calibrates one view from n >= 4 floor points (floor coordinates, metres) and their images (pixels), already
checked to be finite and equal in number. `params` must have passed FloorCalibrator::setParams; `pp` is the
principal point it implies; `what` names the input in error messages. Throws as FloorCalibrator documents. */
FloorCalibration calibrateSingleView(const Point2d* floor_points, const Point2d* image_points, int n,
                                     const FloorCalibrator::Params& params, const Point2d& pp, const char* what);

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
