// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "floor_feature_calibration.hpp"

#include "floor_extrinsics.hpp"
#include "floor_feature_homography.hpp"
#include "floor_feature_lm.hpp"
#include "floor_homography.hpp"
#include "floor_single_view.hpp"

#include <Eigen/Dense>

namespace cv {
namespace sportpose {
namespace detail {

namespace {

// sigma * sqrt([(J'J)^-1]_ii) for the requested columns; infinite where J'J is singular.
std::vector<double> parameterStd(const Mat& J, const std::vector<int>& columns, double sigma)
{
    CV_Assert(J.type() == CV_64F && J.isContinuous());
    const int n = J.cols;
    const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> J_map(
        J.ptr<double>(), J.rows, n);
    Eigen::MatrixXd JtJ(n, n);
    JtJ.setZero();
    JtJ.selfadjointView<Eigen::Lower>().rankUpdate(J_map.transpose());
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(JtJ.selfadjointView<Eigen::Lower>());
    std::vector<double> out;
    for (int c : columns)
    {
        double var = std::numeric_limits<double>::infinity();
        if (ldlt.info() == Eigen::Success && ldlt.isPositive())
        {
            Eigen::VectorXd e = Eigen::VectorXd::Zero(n);
            e(c) = 1;
            const double v = ldlt.solve(e)(c);
            if (v > 0 && std::isfinite(v))
                var = v;
        }
        out.push_back(sigma * std::sqrt(var));
    }
    return out;
}

// The element at size / 2 of @p v sorted (the median of an odd count, the upper one of an even count).
double upperMedian(std::vector<double> v)
{
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
}

double rms(const std::vector<double>& r, int marks)
{
    double s = 0;
    for (double x : r)
        s += x * x;
    return std::sqrt(s / std::max(marks, 1));
}


}  // namespace

std::vector<FloorCalibration> refineFeatureViews(const std::vector<FloorFeatures>& views,
                                                 const std::vector<FloorCalibration>& starts, int model,
                                                 const FloorCalibrator::Params& params, const Point2d& pp,
                                                 const char* what)
{
    CV_Assert(!views.empty() && views.size() == starts.size());
    CV_Assert(model == CAMERA_MODEL_FREE || model == CAMERA_MODEL_PTZ || model == CAMERA_MODEL_STATIC);
    const int n = (int)views.size();
    const bool fixed = params.focal > 0;
    const int focal_mode = fixed ? FeatureViewsCallback::kFixed
                                 : (params.per_view_focal && model != CAMERA_MODEL_STATIC && n > 1
                                        ? FeatureViewsCallback::kPerView
                                        : FeatureViewsCallback::kShared);
    std::vector<int> signs;
    std::vector<double> log_focals;
    for (const FloorCalibration& s : starts)
    {
        signs.push_back(s.floor_y_sign);
        log_focals.push_back(std::log(s.camera.fx));
    }
    const double focal_unit = fixed ? params.focal : std::exp(upperMedian(log_focals));
    const double pp_sigma_px = params.principal_point_sigma * params.image_size.width;
    const Ptr<FeatureViewsCallback> cb = makePtr<FeatureViewsCallback>(views, signs, pp, model, focal_mode, focal_unit,
                                                                       pp_sigma_px, params.point_noise_px);

    // The start: each view's own camera; a shared block (centre, principal point) takes the views' median
    // (rotations: the first view's).
    Mat param(cb->paramCount(), 1, CV_64F, Scalar(0));
    double* p = param.ptr<double>();
    std::vector<std::vector<double>> centres(3);
    std::vector<double> pp_x, pp_y;
    for (int v = n - 1; v >= 0; --v)
    {
        ViewCamera c = viewCamera(starts[v].camera);
        if (focal_mode == FeatureViewsCallback::kShared)
            c.focal = focal_unit;
        cb->store(c, v, p);
        for (int k = 0; k < 3; ++k)
            centres[k].push_back(c.centre[k]);
        pp_x.push_back(starts[v].camera.cx);
        pp_y.push_back(starts[v].camera.cy);
    }
    if (model != CAMERA_MODEL_FREE)
        for (int k = 0; k < 3; ++k)
            p[cb->centreIndex(0) + k] = upperMedian(centres[k]);
    cb->storePrincipalPoint(Point2d(upperMedian(pp_x), upperMedian(pp_y)), p);

    const int it = runFeatureViewsLM(cb, param, params.max_iterations);
    if (!checkRange(param))
        CV_Error_(ERROR_UNSOLVABLE_GEOMETRY, ("%s: the camera refinement diverged", what));
    Mat err, J;
    cb->compute(param, err, J);

    std::vector<int> focal_columns;
    for (int v = 0; v < n; ++v)
        if (cb->focalIndex(v) >= 0)
            focal_columns.push_back(cb->focalIndex(v));
    std::vector<double> focal_std(n, std::numeric_limits<double>::quiet_NaN());
    if (!focal_columns.empty())
    {
        const std::vector<double> s = parameterStd(J, focal_columns, params.point_noise_px);
        for (int v = 0; v < n; ++v)
            focal_std[v] = s[v < (int)s.size() ? v : 0] * focal_unit;
    }

    std::vector<FloorCalibration> out(n);
    for (int v = 0; v < n; ++v)
    {
        const ViewCamera c = cb->camera(p, v);
        const std::string view = n > 1 ? format("%s, view %d", what, v) : std::string(what);
        if (!(c.focal > 0))
            CV_Error_(ERROR_UNSOLVABLE_GEOMETRY,
                      ("%s: the refined focal length is not positive: the focal cannot be observed; give it",
                       view.c_str()));
        FloorCalibration& r = out[v];
        r.camera = pinhole(c, cb->principalPoint(p));
        r.floor_y_sign = signs[v];
        const int row0 = cb->residualOffset(v), rows = featureResidualCount(views[v]);
        r.rms_px = rms(std::vector<double>(err.ptr<double>(row0), err.ptr<double>(row0) + rows), views[v].markCount());
        r.focal_std_px = focal_std[v];
        r.iterations = std::abs(it);
        r.converged = it > 0;
        if (!fixed && !(r.focal_std_px <= params.max_relative_focal_std * c.focal))
            CV_Error_(ERROR_UNSOLVABLE_GEOMETRY,
                      ("%s: the focal length is not observable from these features (%.0f px +- %.0f px at %g px "
                       "point noise); give the focal", view.c_str(), c.focal, r.focal_std_px, params.point_noise_px));
        if (!featuresInFront(views[v], r.camera, r.floor_y_sign))
            CV_Error_(ERROR_UNSOLVABLE_GEOMETRY,
                      ("%s: after refinement a marked point lies behind the camera or above the horizon",
                       view.c_str()));
    }
    return out;
}

std::vector<FloorCalibration> calibrateFeatureViewsFrom(const std::vector<FloorFeatures>& views,
                                                        std::vector<FloorCalibration> alone,
                                                        const std::vector<bool>& observed, int model,
                                                        const FloorCalibrator::Params& params, const Point2d& pp)
{
    CV_Assert(!views.empty() && alone.size() == views.size() && observed.size() == views.size());
    const int n = (int)views.size();
    std::vector<double> focals;
    for (int v = 0; v < n; ++v)
        if (observed[v])
            focals.push_back(alone[v].camera.fx);
    if (focals.empty())
        CV_Error(ERROR_UNSOLVABLE_GEOMETRY, "views: the focal length is observable in none of the views; give it");
    std::sort(focals.begin(), focals.end());
    for (int v = 0; v < n; ++v)
        if (!observed[v])
            alone[v] = calibrateFeatureView(views[v], params, pp, format("view %d", v).c_str(),
                                            focals[focals.size() / 2]);
    for (int v = 1; v < n; ++v)
        if (alone[v].floor_y_sign != alone[0].floor_y_sign)
            CV_Error_(Error::StsBadArg, ("view %d: the floor is seen from the other side than in view 0 (its floor "
                                         "coordinates turn the other way round)", v));
    if (n == 1 && observed[0])
        return alone;
    return refineFeatureViews(views, alone, model, params, pp, "views");
}

FloorCalibration calibrateFeatureView(const FloorFeatures& features, const FloorCalibrator::Params& params,
                                      const Point2d& pp, const char* what, double focal_hint)
{
    checkFloorFeatures(features, what);
    const Matx33d image_H_floor = featureHomography(features, what, params.floor_y_sign);
    // The floor point of the first mark, which must be in front: it fixes the homography's sign.
    const Point2d first_image = !features.points.empty()
                                    ? features.points[0].image
                                    : (!features.lines.empty() ? features.lines[0].image[0] : features.circles[0].image[0]);
    const Vec3d q = image_H_floor.inv() * Vec3d(first_image.x, first_image.y, 1.0);
    const Point2d first_floor(q[0] / q[2], q[1] / q[2]);

    const bool fixed = params.focal > 0;
    const double pixel_scale = std::max(params.image_size.width, params.image_size.height);
    std::vector<double> focals;
    if (fixed)
        focals.push_back(params.focal);
    else if (focal_hint > 0)
        focals.push_back(focal_hint);
    else
    {
        const double f = closedFormFocal(image_H_floor, pp, pixel_scale);
        if (f > 0)
            focals.push_back(f);
        // The closed form can fail, or mislead, on the noise of a few marks where the refinement still observes
        // the focal: starts over the range of broadcast lenses too, the cheapest end wins.
        for (double k : {0.7, 1.4, 2.8, 5.6})
            focals.push_back(k * pixel_scale);
    }

    FloorCalibration best;
    double best_cost = std::numeric_limits<double>::infinity();
    std::string failure;
    int failure_code = ERROR_UNSOLVABLE_GEOMETRY;
    for (double f0 : focals)
    {
        FloorCalibration start;
        const Matx33d K(f0, 0, pp.x, 0, f0, pp.y, 0, 0, 1);
        start.floor_y_sign = extrinsicsFromHomography(image_H_floor, K, first_floor, start.camera.rvec,
                                                      start.camera.tvec);
        start.camera.fx = start.camera.fy = f0;
        start.camera.cx = pp.x;
        start.camera.cy = pp.y;
        FloorCalibrator::Params p = params;
        if (!fixed && focal_hint > 0)
            p.focal = focal_hint;  // placed at the hint; the joint refinement frees it
        try
        {
            const FloorCalibration c = refineFeatureViews({features}, {start}, CAMERA_MODEL_FREE, p, pp, what)[0];
            const double cost = c.rms_px;
            if (cost < best_cost)
            {
                best_cost = cost;
                best = c;
            }
        }
        catch (const cv::Exception& e)
        {
            failure = e.err;
            failure_code = e.code;
        }
    }
    if (!std::isfinite(best_cost))
        CV_Error(failure_code, failure);
    return best;
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
