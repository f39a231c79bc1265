// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "precomp.hpp"
#include "floor_extrinsics.hpp"
#include "floor_feature_calibration.hpp"
#include "floor_homography.hpp"
#include "floor_single_view.hpp"
#include "floor_view_reprojection.hpp"

#include <Eigen/Dense>

namespace cv {
namespace sportpose {

namespace {

struct FloorView
{
    std::vector<Point2d> floor_points;  // (a, b), metres
    std::vector<Point2d> image_points;  // pixels
};

Point2d pointAt(const Mat& points2, int i, bool is_double)
{
    if (is_double)
        return Point2d(points2.at<Vec2d>(i)[0], points2.at<Vec2d>(i)[1]);
    return Point2d(points2.at<Vec2f>(i)[0], points2.at<Vec2f>(i)[1]);
}

// `points` as an N x 1 two-channel header (no copy), after checking it is N x 2 of CV_32F or CV_64F and finite.
Mat pointsHeader(InputArray points, const char* what)
{
    if (points.empty())
        CV_Error_(Error::StsBadArg, ("%s: no points given", what));
    const Mat m = points.getMat();
    if (m.checkVector(2, CV_64F) < 0 && m.checkVector(2, CV_32F) < 0)
        CV_Error_(Error::StsBadArg, ("%s: expected N x 2 points of type CV_32F or CV_64F", what));
    const Mat points2 = m.reshape(2, (int)m.total() * m.channels() / 2);
    const bool is_double = points2.depth() == CV_64F;
    for (int i = 0; i < points2.rows; ++i)
    {
        const Point2d p = pointAt(points2, i, is_double);
        if (!std::isfinite(p.x) || !std::isfinite(p.y))
            CV_Error_(Error::StsBadArg, ("%s: point %d is not finite (%g, %g)", what, i + 1, p.x, p.y));
    }
    return points2;
}

// The points of a header made by pointsHeader, as doubles, into `out` (room for points2.rows).
void copyPoints(const Mat& points2, Point2d* out)
{
    const bool is_double = points2.depth() == CV_64F;
    for (int i = 0; i < points2.rows; ++i)
        out[i] = pointAt(points2, i, is_double);
}

std::vector<Point2d> readPoints(InputArray points, const char* what)
{
    const Mat points2 = pointsHeader(points, what);
    std::vector<Point2d> out(points2.rows);
    copyPoints(points2, out.data());
    return out;
}

// [(J'J)^-1]_00 by an LDLT of the small normal matrix (an SVD inverse costs more than the rest of the
// calibration); infinite when J'J is singular, i.e. the first parameter is not observed.
double focalVariance(const Mat& J)
{
    const int n = J.cols;
    Eigen::MatrixXd JtJ(n, n);
    for (int a = 0; a < n; ++a)
        for (int b = a; b < n; ++b)
            JtJ(a, b) = JtJ(b, a) = J.col(a).dot(J.col(b));
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(JtJ);
    if (ldlt.info() != Eigen::Success || !ldlt.isPositive())
        return std::numeric_limits<double>::infinity();
    Eigen::VectorXd e = Eigen::VectorXd::Zero(n);
    e(0) = 1;
    const double var = ldlt.solve(e)(0);
    return var > 0 && std::isfinite(var) ? var : std::numeric_limits<double>::infinity();
}

// LM over the focal(s), rvec and tvec of every view. Parameter layout: [focal scale factors | rvec0 tvec0 |
// rvec1 tvec1 | ...]; a focal is f0 * p so that its parameter is of order one like the others.
class FloorReprojectionCallback CV_FINAL : public LMSolver::Callback
{
public:
    FloorReprojectionCallback(const std::vector<std::vector<Vec3d>>& world_points,
                              const std::vector<std::vector<Point2d>>& image_points, const Point2d& pp,
                              int n_focals, const std::vector<double>& focal_units)
        : world_(world_points), image_(image_points), pp_(pp), n_focals_(n_focals), focal_units_(focal_units)
    {
        for (const auto& v : image_)
            n_residuals_ += 2 * (int)v.size();
    }

    int focalIndex(size_t view) const { return n_focals_ == 0 ? -1 : (n_focals_ == 1 ? 0 : (int)view); }

    bool compute(InputArray param_in, OutputArray err_out, OutputArray J_out) const CV_OVERRIDE
    {
        const Mat param = param_in.getMat();
        CV_Assert(param.type() == CV_64F);
        const double* p = param.ptr<double>();
        const int n_params = (int)param.total();
        err_out.create(n_residuals_, 1, CV_64F);
        Mat err = err_out.getMat();
        Mat J;
        if (J_out.needed())
        {
            J_out.create(n_residuals_, n_params, CV_64F);
            J = J_out.getMat();
            J.setTo(0);
        }
        int row = 0;
        for (size_t v = 0; v < world_.size(); ++v)
        {
            const int fi = focalIndex(v);
            const double f = fi >= 0 ? p[fi] * focal_units_[fi] : focal_units_[0];
            const int base = n_focals_ + 6 * (int)v;
            const Vec3d rvec(p[base], p[base + 1], p[base + 2]);
            const Vec3d tvec(p[base + 3], p[base + 4], p[base + 5]);
            Matx33d R;
            Matx<double, 3, 9> dR_dr;
            Rodrigues(rvec, R, dR_dr);
            for (size_t i = 0; i < world_[v].size(); ++i, row += 2)
            {
                const Vec3d& X = world_[v][i];
                const Vec3d x = R * X + tvec;
                const double iz = 1.0 / x[2];
                const double xn = x[0] * iz, yn = x[1] * iz;
                err.at<double>(row) = f * xn + pp_.x - image_[v][i].x;
                err.at<double>(row + 1) = f * yn + pp_.y - image_[v][i].y;
                if (J.empty())
                    continue;
                double* J0 = J.ptr<double>(row);
                double* J1 = J.ptr<double>(row + 1);
                if (fi >= 0)
                {
                    J0[fi] = xn * focal_units_[fi];
                    J1[fi] = yn * focal_units_[fi];
                }
                // d(u, v) / d x_cam
                const double du_dx = f * iz, du_dz = -f * xn * iz;
                const double dv_dy = f * iz, dv_dz = -f * yn * iz;
                for (int k = 0; k < 3; ++k)
                {
                    // d x_cam / d r_k = (dR/dr_k) X; Rodrigues' Jacobian row k holds dR/dr_k row-major.
                    Vec3d dx;
                    for (int a = 0; a < 3; ++a)
                        dx[a] = dR_dr(k, 3 * a) * X[0] + dR_dr(k, 3 * a + 1) * X[1] + dR_dr(k, 3 * a + 2) * X[2];
                    J0[base + k] = du_dx * dx[0] + du_dz * dx[2];
                    J1[base + k] = dv_dy * dx[1] + dv_dz * dx[2];
                }
                J0[base + 3] = du_dx;
                J0[base + 5] = du_dz;
                J1[base + 4] = dv_dy;
                J1[base + 5] = dv_dz;
            }
        }
        return true;
    }

private:
    const std::vector<std::vector<Vec3d>>& world_;
    const std::vector<std::vector<Point2d>>& image_;
    Point2d pp_;
    int n_focals_;
    std::vector<double> focal_units_;
    int n_residuals_ = 0;
};

// One focal shared by many views, by variable projection: the outer LM moves the focal alone; at each trial
// focal every view's rvec and tvec are refined on their own (6 parameters each, warm-started), and the outer
// Jacobian is the focal's column with each view's pose directions projected out, J_f - J_v (J_v'J_v)^-1 J_v' J_f
// (Kaufman's variable projection). The minimum is the joint one, but the cost grows linearly with the number
// of views: cv::LMSolver on all of them at once solves dense normal equations of 1 + 6 n unknowns by an
// eigen-decomposition per iteration, which took 40 s for 100 key-frames.
class SharedFocalCallback CV_FINAL : public LMSolver::Callback
{
public:
    using PoseProblem = detail::FloorViewReprojection<6>;

    SharedFocalCallback(const std::vector<FloorView>& views, int floor_y_sign, const Point2d& pp, double focal_unit,
                        const std::vector<PoseProblem::Vector>& poses, int max_iterations)
        : views_(views), floor_y_sign_(floor_y_sign), pp_(pp), focal_unit_(focal_unit), poses_(poses),
          max_iterations_(max_iterations)
    {
        for (const FloorView& v : views)
            n_residuals_ += 2 * (int)v.image_points.size();
    }

    bool compute(InputArray param_in, OutputArray err_out, OutputArray J_out) const CV_OVERRIDE
    {
        const Mat param = param_in.getMat();
        CV_Assert(param.type() == CV_64F && param.total() == 1);
        const double f = param.at<double>(0) * focal_unit_;
        err_out.create(n_residuals_, 1, CV_64F);
        Mat err = err_out.getMat();
        Mat J;
        if (J_out.needed())
        {
            J_out.create(n_residuals_, 1, CV_64F);
            J = J_out.getMat();
        }
        int row = 0;
        Eigen::VectorXd err_v;
        PoseProblem::Rows J_v;
        for (size_t v = 0; v < views_.size(); ++v)
        {
            const FloorView& view = views_[v];
            const int n_points = (int)view.image_points.size();
            const PoseProblem inner(view.floor_points.data(), view.image_points.data(), n_points, floor_y_sign_,
                                    pp_, f);
            PoseProblem::Vector pose = poses_[v];
            detail::NormalEquations<6> at_pose;
            detail::runFixedSizeLM(inner, pose, max_iterations_, 1e-12, at_pose);
            // A trial focal far off may throw the pose away: keep warm starts finite.
            if (pose.allFinite())
                poses_[v] = pose;
            inner.residualsAndJacobian(poses_[v], err_v, J_v);
            const int n = (int)err_v.size();
            for (int i = 0; i < n; ++i)
                err.at<double>(row + i) = err_v(i);
            if (!J.empty())
            {
                // d(u, v)/df = (x/z, y/z) = (u - cx, v - cy) / f, in units of the focal parameter.
                Eigen::VectorXd J_f(n);
                for (int i = 0; i < n; i += 2)
                {
                    const Point2d& x = view.image_points[i / 2];
                    J_f(i) = (err_v(i) + x.x - pp_.x) / f * focal_unit_;
                    J_f(i + 1) = (err_v(i + 1) + x.y - pp_.y) / f * focal_unit_;
                }
                const Eigen::Matrix<double, 6, 6> JtJ = J_v.transpose() * J_v;
                const Eigen::Matrix<double, 6, 1> coef = detail::solveSymmetric<6>(JtJ, J_v.transpose() * J_f);
                const Eigen::VectorXd reduced = J_f - J_v * coef;
                for (int i = 0; i < n; ++i)
                    J.at<double>(row + i) = reduced(i);
            }
            row += n;
        }
        return true;
    }

    const std::vector<PoseProblem::Vector>& poses() const { return poses_; }

private:
    const std::vector<FloorView>& views_;
    int floor_y_sign_;
    Point2d pp_;
    double focal_unit_;
    mutable std::vector<PoseProblem::Vector> poses_;  // rvec, tvec of every view at the last focal seen: warm starts
    int max_iterations_;
    int n_residuals_ = 0;
};

class FloorCalibratorImpl CV_FINAL : public FloorCalibrator
{
public:
    explicit FloorCalibratorImpl(const Params& params) { setParams(params); }

    Params getParams() const CV_OVERRIDE { return params_; }

    void setParams(const Params& params) CV_OVERRIDE
    {
        CV_CheckGT(params.image_size.width, 0, "FloorCalibrator: image_size must be positive");
        CV_CheckGT(params.image_size.height, 0, "FloorCalibrator: image_size must be positive");
        if (params.use_principal_point &&
            (!std::isfinite(params.principal_point.x) || !std::isfinite(params.principal_point.y)))
            CV_Error(Error::StsBadArg, "FloorCalibrator: principal_point is not finite");
        if (!std::isfinite(params.focal) || params.focal < 0)
            CV_Error_(Error::StsOutOfRange,
                      ("FloorCalibrator: focal must be positive (fixed) or 0 (estimated), got %g", params.focal));
        CV_CheckGT(params.max_iterations, 0, "FloorCalibrator: max_iterations must be positive");
        if (!(params.principal_point_sigma >= 0) || !std::isfinite(params.principal_point_sigma))
            CV_Error_(Error::StsOutOfRange, ("FloorCalibrator: principal_point_sigma must be >= 0, got %g",
                                             params.principal_point_sigma));
        CV_CheckGT(params.point_noise_px, 0.0, "FloorCalibrator: point_noise_px must be positive");
        CV_CheckGT(params.max_relative_focal_std, 0.0, "FloorCalibrator: max_relative_focal_std must be positive");
        if (params.floor_y_sign != 0 && params.floor_y_sign != 1 && params.floor_y_sign != -1)
            CV_Error_(Error::StsOutOfRange, ("FloorCalibrator: floor_y_sign must be 0, +1 or -1, got %d", params.floor_y_sign));
        params_ = params;
    }

    // The single-view entry points check and convert their input once, onto the stack where it is the four
    // corners, and hand it to the fixed-size core (floor_single_view.cpp): no allocation on that path.
    FloorCalibration calibrate(InputArray image_corners, Size2d rect_size) const CV_OVERRIDE
    {
        const Mat image = pointsHeader(image_corners, "image_corners");
        if (image.rows != 4)
            CV_Error_(Error::StsBadSize, ("image_corners: a floor rectangle has exactly 4 corners, got %d", image.rows));
        Point2d image_points[4], floor_points[4];
        copyPoints(image, image_points);
        detail::rectangleFloorCorners(rect_size, floor_points);
        return detail::calibrateSingleView(floor_points, image_points, 4, params_, principalPoint(), "image_corners");
    }

    FloorCalibration calibrateFloorPoints(InputArray image_points, InputArray floor_points) const CV_OVERRIDE
    {
        std::vector<Point2d> floor = readPoints(floor_points, "floor_points");
        std::vector<Point2d> image = readPoints(image_points, "image_points");
        return solveOne(FloorView{std::move(floor), std::move(image)}, "image_points");
    }

    std::vector<FloorCalibration> calibrateViews(InputArrayOfArrays image_points,
                                                 InputArrayOfArrays floor_points) const CV_OVERRIDE
    {
        const int n = (int)image_points.total();
        if (n == 0)
            CV_Error(Error::StsBadArg, "image_points: no views given");
        if ((int)floor_points.total() != n)
            CV_Error_(Error::StsBadSize, ("floor_points: %d views, but image_points has %d",
                                          (int)floor_points.total(), n));
        std::vector<FloorView> views;
        for (int v = 0; v < n; ++v)
        {
            const std::string tag = cv::format("view %d", v);
            views.push_back(FloorView{readPoints(floor_points.getMat(v), (tag + " floor_points").c_str()),
                                      readPoints(image_points.getMat(v), (tag + " image_points").c_str())});
        }
        if (n == 1)
            return {solveOne(views[0], "image_points")};
        return solve(views, "image_points");
    }

    FloorCalibration calibrateFeatures(const FloorFeatures& features) const CV_OVERRIDE
    {
        return detail::calibrateFeatureView(features, params_, principalPoint(), "features");
    }

    std::vector<FloorCalibration> calibrateFeatureViews(const std::vector<FloorFeatures>& views,
                                                        int model) const CV_OVERRIDE;

private:
    Point2d principalPoint() const
    {
        if (params_.use_principal_point)
            return params_.principal_point;
        return Point2d((params_.image_size.width - 1) * 0.5, (params_.image_size.height - 1) * 0.5);
    }

    FloorCalibration solveOne(const FloorView& view, const char* what) const
    {
        detail::checkViewPointCounts((int)view.image_points.size(), (int)view.floor_points.size(), what);
        return detail::calibrateSingleView(view.floor_points.data(), view.image_points.data(),
                                           (int)view.image_points.size(), params_, principalPoint(), what);
    }

    // Two views or more, on cv::LMSolver: jointly with a shared focal (variable projection), else one by one.
    std::vector<FloorCalibration> solve(const std::vector<FloorView>& views, const std::string& what) const;

    Params params_;
};

std::vector<FloorCalibration> FloorCalibratorImpl::solve(const std::vector<FloorView>& views,
                                                         const std::string& what) const
{
    const int n_views = (int)views.size();
    const Point2d pp = principalPoint();
    // Pixels are divided by this scale in the closed form so that its equations are well conditioned.
    const double pixel_scale = std::max(params_.image_size.width, params_.image_size.height);

    std::vector<Matx33d> homographies(n_views);
    for (int v = 0; v < n_views; ++v)
    {
        const FloorView& view = views[v];
        const std::string tag = n_views > 1 ? cv::format("%s, view %d", what.c_str(), v) : what;
        detail::checkViewPointCounts((int)view.image_points.size(), (int)view.floor_points.size(), tag.c_str());
        detail::checkFirstFourInGeneralPosition(view.floor_points.data(), tag.c_str(), " (floor coordinates)");
        detail::checkFirstFourInGeneralPosition(view.image_points.data(), tag.c_str());
        const int n = (int)view.image_points.size();
        homographies[v] =
            detail::floorHomographyDLT(view.floor_points.data(), view.image_points.data(), n, tag.c_str());
        detail::checkAllOnOneSideOfTheHorizon(homographies[v], view.floor_points.data(), n, tag.c_str());
    }

    // Closed-form focal(s).
    const bool fixed_focal = params_.focal > 0;
    const bool shared = !params_.per_view_focal || n_views == 1;
    std::vector<double> focals(n_views, params_.focal);
    if (!fixed_focal)
    {
        detail::FocalNormalEquation equation;
        for (int v = 0; v < n_views; ++v)
        {
            if (!shared)
                equation = detail::FocalNormalEquation();
            detail::addFocalConstraints(detail::centredScaledHomography(homographies[v], pp, pixel_scale), equation);
            if (!shared)
            {
                focals[v] = detail::focalFromConstraints(equation, pixel_scale);
                if (!(focals[v] > 0))
                    CV_Error_(ERROR_UNSOLVABLE_GEOMETRY,
                              ("%s, view %d: the focal length cannot be observed (the floor is seen nearly "
                               "parallel to the image plane); give the focal", what.c_str(), v));
            }
        }
        if (shared)
        {
            const double f = detail::focalFromConstraints(equation, pixel_scale);
            if (!(f > 0))
                CV_Error_(ERROR_UNSOLVABLE_GEOMETRY,
                          ("%s: the focal length cannot be observed (the floor is seen nearly parallel to the "
                           "image plane); give the focal", what.c_str()));
            std::fill(focals.begin(), focals.end(), f);
        }
    }

    // Extrinsics per view, and the common orientation of the world frame.
    std::vector<FloorCalibration> results(n_views);
    std::vector<std::vector<Vec3d>> world(n_views);
    std::vector<std::vector<Point2d>> image(n_views);
    for (int v = 0; v < n_views; ++v)
    {
        const Matx33d K(focals[v], 0, pp.x, 0, focals[v], pp.y, 0, 0, 1);
        results[v].floor_y_sign = detail::extrinsicsFromHomography(homographies[v], K, views[v].floor_points[0],
                                                                   results[v].camera.rvec, results[v].camera.tvec);
        if (results[v].floor_y_sign != results[0].floor_y_sign)
            CV_Error_(Error::StsBadArg,
                      ("%s, view %d: the floor points turn the other way round than in view 0; mark the corners "
                       "in the same order in every view", what.c_str(), v));
        for (const Point2d& X : views[v].floor_points)
            world[v].push_back(results[v].floorToWorld(X));
        image[v] = views[v].image_points;
    }

    // LM refinement. The views are coupled only through a shared focal: views with their own (or a fixed) focal
    // are refined one at a time, a shared focal by variable projection (SharedFocalCallback); either way the
    // cost is linear in the number of views. Parameter layout as FloorReprojectionCallback's.
    const int n_focals = fixed_focal ? 0 : (shared ? 1 : n_views);
    std::vector<double> focal_units(std::max(n_focals, 1));
    for (int i = 0; i < (int)focal_units.size(); ++i)
        focal_units[i] = focals[std::min(i, n_views - 1)];
    Mat param(n_focals + 6 * n_views, 1, CV_64F);
    for (int i = 0; i < n_focals; ++i)
        param.at<double>(i) = 1.0;
    for (int v = 0; v < n_views; ++v)
        for (int k = 0; k < 3; ++k)
        {
            param.at<double>(n_focals + 6 * v + k) = results[v].camera.rvec[k];
            param.at<double>(n_focals + 6 * v + 3 + k) = results[v].camera.tvec[k];
        }
    Ptr<FloorReprojectionCallback> callback =
        makePtr<FloorReprojectionCallback>(world, image, pp, n_focals, focal_units);
    // Focal covariance sigma^2 (J'J)^-1 with the focal in pixels: its ff element only.
    std::vector<double> focal_std(n_views, std::numeric_limits<double>::quiet_NaN());
    std::vector<int> iterations(n_views);
    // cv::LMSolver::run returns -max_iterations when it stopped on the cap rather than on its tolerance.
    std::vector<bool> converged(n_views);
    if (n_focals == 1 && n_views > 1)
    {
        std::vector<SharedFocalCallback::PoseProblem::Vector> poses(n_views);
        for (int v = 0; v < n_views; ++v)
            for (int k = 0; k < 6; ++k)
                poses[v](k) = param.at<double>(1 + 6 * v + k);
        const Ptr<SharedFocalCallback> shared_cb = makePtr<SharedFocalCallback>(
            views, results[0].floor_y_sign, pp, focal_units[0], poses, params_.max_iterations);
        Mat focal_param(1, 1, CV_64F, Scalar(1.0));
        const int it = LMSolver::create(shared_cb, params_.max_iterations, 1e-12)->run(focal_param);
        // The poses of the focal LM settled on (its last call may have been a rejected trial).
        Mat err_reduced, J_reduced;
        shared_cb->compute(focal_param, err_reduced, J_reduced);
        param.at<double>(0) = focal_param.at<double>(0);
        for (int v = 0; v < n_views; ++v)
            for (int k = 0; k < 6; ++k)
                param.at<double>(1 + 6 * v + k) = shared_cb->poses()[v](k);
        // The reduced column's squared norm is the Schur complement of the poses in J'J.
        const double information = J_reduced.dot(J_reduced) / (focal_units[0] * focal_units[0]);
        std::fill(focal_std.begin(), focal_std.end(), params_.point_noise_px / std::sqrt(information));
        std::fill(iterations.begin(), iterations.end(), std::abs(it));
        std::fill(converged.begin(), converged.end(), it > 0);
    }
    else
    {
        for (int v = 0; v < n_views; ++v)
        {
            const int nf = n_focals > 0 ? 1 : 0;
            const int fi = callback->focalIndex(v);
            const std::vector<double> unit{fi >= 0 ? focal_units[fi] : focal_units[0]};
            const std::vector<std::vector<Vec3d>> world_v{world[v]};
            const std::vector<std::vector<Point2d>> image_v{image[v]};
            const Ptr<FloorReprojectionCallback> view_cb =
                makePtr<FloorReprojectionCallback>(world_v, image_v, pp, nf, unit);
            Mat p(nf + 6, 1, CV_64F);
            if (nf)
                p.at<double>(0) = param.at<double>(fi);
            param.rowRange(n_focals + 6 * v, n_focals + 6 * v + 6).copyTo(p.rowRange(nf, nf + 6));
            const int it = LMSolver::create(view_cb, params_.max_iterations, detail::kFloorStepTolerance)->run(p);
            iterations[v] = std::abs(it);
            converged[v] = it > 0;
            if (nf)
                param.at<double>(fi) = p.at<double>(0);
            p.rowRange(nf, nf + 6).copyTo(param.rowRange(n_focals + 6 * v, n_focals + 6 * v + 6));
            if (nf)
            {
                Mat err_v, J_v;
                view_cb->compute(p, err_v, J_v);
                focal_std[v] = params_.point_noise_px * std::sqrt(focalVariance(J_v)) * unit[0];
            }
        }
    }

    Mat err;
    callback->compute(param, err, noArray());
    for (int i = 0; i < param.rows; ++i)
        if (!std::isfinite(param.at<double>(i)))
            CV_Error_(ERROR_UNSOLVABLE_GEOMETRY, ("%s: the camera refinement diverged", what.c_str()));

    int row = 0;
    for (int v = 0; v < n_views; ++v)
    {
        FloorCalibration& r = results[v];
        const int fi = callback->focalIndex(v);
        const double f = fi >= 0 ? param.at<double>(fi) * focal_units[fi] : params_.focal;
        if (!(f > 0))
            CV_Error_(ERROR_UNSOLVABLE_GEOMETRY,
                      ("%s: the refined focal length is not positive: the focal cannot be observed; give it",
                       what.c_str()));
        r.camera.fx = r.camera.fy = f;
        r.camera.cx = pp.x;
        r.camera.cy = pp.y;
        for (int k = 0; k < 3; ++k)
        {
            r.camera.rvec[k] = param.at<double>(n_focals + 6 * v + k);
            r.camera.tvec[k] = param.at<double>(n_focals + 6 * v + 3 + k);
        }
        double sq = 0;
        const int n_points = (int)image[v].size();
        for (int i = 0; i < 2 * n_points; ++i, ++row)
            sq += err.at<double>(row) * err.at<double>(row);
        r.rms_px = std::sqrt(sq / n_points);
        r.focal_std_px = focal_std[v];
        r.iterations = iterations[v];
        r.converged = converged[v];
        if (n_focals > 0 && !(r.focal_std_px <= params_.max_relative_focal_std * f))
            CV_Error_(ERROR_UNSOLVABLE_GEOMETRY,
                      ("%s%s: the focal length is not observable from this view (%.0f px +- %.0f px at %g px "
                       "point noise); give the focal",
                       what.c_str(), n_views > 1 ? cv::format(", view %d", v).c_str() : "", f, r.focal_std_px,
                       params_.point_noise_px));
        for (const Vec3d& X : world[v])
            if (!(r.camera.toCamera(X)[2] > 0))
                CV_Error_(ERROR_UNSOLVABLE_GEOMETRY,
                          ("%s: after refinement a floor point lies behind the camera", what.c_str()));
    }
    return results;
}

std::vector<FloorCalibration> FloorCalibratorImpl::calibrateFeatureViews(const std::vector<FloorFeatures>& views,
                                                                       int model) const
{
    if (views.empty())
        CV_Error(Error::StsBadArg, "views: no views given");
    if (model != CAMERA_MODEL_FREE && model != CAMERA_MODEL_PTZ && model != CAMERA_MODEL_STATIC)
        CV_Error_(Error::StsOutOfRange, ("model: %d is not a CameraModel", model));
    const Point2d pp = principalPoint();
    const int n = (int)views.size();
    std::vector<FloorCalibration> alone(n);
    std::vector<bool> observed(n, true);
    for (int v = 0; v < n; ++v)
    {
        try
        {
            alone[v] = detail::calibrateFeatureView(views[v], params_, pp, format("view %d", v).c_str());
        }
        catch (const cv::Exception& e)
        {
            // A view whose focal is not observable alone may still be placed with the others' focal.
            const bool shared = params_.focal == 0 && (!params_.per_view_focal || model == CAMERA_MODEL_STATIC);
            if (!(shared && n > 1 && e.code == ERROR_UNSOLVABLE_GEOMETRY))
                throw;
            observed[v] = false;
        }
    }
    return detail::calibrateFeatureViewsFrom(views, alone, observed, model, params_, pp);
}

}  // namespace

Ptr<FloorCalibrator> FloorCalibrator::create(const FloorCalibrator::Params& params)
{
    return makePtr<FloorCalibratorImpl>(params);
}

}  // namespace sportpose
}  // namespace cv
