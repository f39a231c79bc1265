// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: cameras from floor features, one view or several under a camera model (free, pan-tilt-zoom about one
// centre, static), by Levenberg-Marquardt on the features' image residuals.
#ifndef OPENCV_SPORTPOSE_FLOOR_FEATURE_CALIBRATION_HPP
#define OPENCV_SPORTPOSE_FLOOR_FEATURE_CALIBRATION_HPP

#include "precomp.hpp"

#include "opencv2/sportpose/floor_features.hpp"

namespace cv {
namespace sportpose {
namespace detail {

/** One view calibrated from its features: linear homography (featureHomography), closed-form focal (or
Params::focal, or @p focal_hint when > 0 and the focal is not fixed), extrinsics, then the LM of
calibrateFeatureViews. `params` must have passed FloorCalibrator::setParams. Throws as FloorCalibrator
documents. */
FloorCalibration calibrateFeatureView(const FloorFeatures& features, const FloorCalibrator::Params& params,
                                      const Point2d& pp, const char* what, double focal_hint = 0);

/** FloorCalibrator::calibrateFeatureViews from each view's own calibration (calibrateFeatureView, in @p alone):
a view whose focal is not observable alone (@p observed false there) is placed with the median focal of the
others, then all are refined together (refineFeatureViews); one view alone is returned as it is. Throws as
FloorCalibrator documents, naming views by their index. */
std::vector<FloorCalibration> calibrateFeatureViewsFrom(const std::vector<FloorFeatures>& views,
                                                        std::vector<FloorCalibration> alone,
                                                        const std::vector<bool>& observed, int model,
                                                        const FloorCalibrator::Params& params, const Point2d& pp);

/** Several views of one floor refined together under @p model (a CameraModel): each view starts from
@p starts (its own calibration, all with the same floor_y_sign); the focal is shared unless
Params::per_view_focal (or fixed by Params::focal); the centre is shared by CAMERA_MODEL_PTZ and
CAMERA_MODEL_STATIC, the rotation by CAMERA_MODEL_STATIC; the principal point is @p pp, or, with
Params::principal_point_sigma > 0, one for all views estimated under a Gaussian prior about @p pp. Every result's rms_px is its own view's;
focal_std_px is that of its focal (the shared one's when shared). Throws ERROR_UNSOLVABLE_GEOMETRY when the
refinement diverges or leaves a feature behind a camera; @p what names the input. */
std::vector<FloorCalibration> refineFeatureViews(const std::vector<FloorFeatures>& views,
                                                 const std::vector<FloorCalibration>& starts, int model,
                                                 const FloorCalibrator::Params& params, const Point2d& pp,
                                                 const char* what);

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
