// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "precomp.hpp"
#include "floor_homography.hpp"

#include <Eigen/Dense>

namespace cv {
namespace sportpose {

namespace {

struct FloorView
{
    std::vector<Point2d> floor_points;  // (a, b), metres
    std::vector<Point2d> image_points;  // pixels
};

std::vector<Point2d> readPoints(InputArray points, const std::string& what)
{
    if (points.empty())
        CV_Error_(Error::StsBadArg, ("%s: no points given", what.c_str()));
    const Mat m = points.getMat();
    std::vector<Point2d> out;
    if (m.checkVector(2, CV_64F) >= 0)
        m.reshape(2, (int)m.total() * m.channels() / 2).copyTo(out);
    else if (m.checkVector(2, CV_32F) >= 0)
    {
        std::vector<Point2f> f;
        m.reshape(2, (int)m.total() * m.channels() / 2).copyTo(f);
        out.assign(f.begin(), f.end());
    }
    else
        CV_Error_(Error::StsBadArg, ("%s: expected N x 2 points of type CV_32F or CV_64F", what.c_str()));
    for (size_t i = 0; i < out.size(); ++i)
        if (!std::isfinite(out[i].x) || !std::isfinite(out[i].y))
            CV_Error_(Error::StsBadArg, ("%s: point %d is not finite (%g, %g)", what.c_str(), (int)i + 1,
                                         out[i].x, out[i].y));
    return out;
}

// LM stops when no parameter moves by more than this: the focal is a factor near 1, rotations are radians and
// translations metres, so this is far below any noise; a tighter value only buys iterations (each one costs a
// 7 x 7 eigen-decomposition inside cv::LMSolver, the bulk of a calibration's time).
const double kStepTolerance = 1e-9;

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

// Twice the signed area of the triangle p q r.
double cross(const Point2d& p, const Point2d& q, const Point2d& r)
{
    return (q.x - p.x) * (r.y - p.y) - (q.y - p.y) * (r.x - p.x);
}

// The first four points fix the homography exactly: no three of them may be (nearly) collinear.
void checkFirstFourInGeneralPosition(const std::vector<Point2d>& pts, const std::string& what)
{
    double extent = 0;
    for (int i = 0; i < 4; ++i)
        for (int j = i + 1; j < 4; ++j)
            extent = std::max(extent, norm(pts[i] - pts[j]));
    for (int i = 0; i < 4; ++i)
        for (int j = i + 1; j < 4; ++j)
        {
            if (norm(pts[i] - pts[j]) <= 1e-9 * extent || extent == 0)
                CV_Error_(ERROR_UNSOLVABLE_GEOMETRY,
                          ("%s: points %d and %d coincide", what.c_str(), i + 1, j + 1));
            for (int k = j + 1; k < 4; ++k)
                if (std::abs(cross(pts[i], pts[j], pts[k])) <= 1e-9 * extent * extent)
                    CV_Error_(ERROR_UNSOLVABLE_GEOMETRY,
                              ("%s: points %d, %d and %d are collinear", what.c_str(), i + 1, j + 1, k + 1));
        }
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
    SharedFocalCallback(const std::vector<std::vector<Vec3d>>& world, const std::vector<std::vector<Point2d>>& image,
                        const Point2d& pp, double focal_unit, const std::vector<Mat>& poses, int max_iterations)
        : pp_(pp), focal_unit_(focal_unit), poses_(poses), max_iterations_(max_iterations)
    {
        for (size_t v = 0; v < world.size(); ++v)
        {
            world_.push_back({world[v]});
            image_.push_back({image[v]});
            n_residuals_ += 2 * (int)image[v].size();
        }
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
        for (size_t v = 0; v < world_.size(); ++v)
        {
            const Ptr<FloorReprojectionCallback> inner =
                makePtr<FloorReprojectionCallback>(world_[v], image_[v], pp_, 0, std::vector<double>{f});
            Mat pose = poses_[v].clone();
            LMSolver::create(inner, max_iterations_, 1e-12)->run(pose);
            // A trial focal far off may throw the pose away: keep warm starts finite.
            if (checkRange(pose))
                poses_[v] = pose;
            Mat err_v, J_v;
            inner->compute(poses_[v], err_v, J_v);
            const int n = err_v.rows;
            err_v.copyTo(err.rowRange(row, row + n));
            if (!J.empty())
            {
                // d(u, v)/df = (x/z, y/z) = (u - cx, v - cy) / f, in units of the focal parameter.
                Mat J_f(n, 1, CV_64F);
                for (int i = 0; i < n; i += 2)
                {
                    const Point2d& x = image_[v][0][i / 2];
                    J_f.at<double>(i) = (err_v.at<double>(i) + x.x - pp_.x) / f * focal_unit_;
                    J_f.at<double>(i + 1) = (err_v.at<double>(i + 1) + x.y - pp_.y) / f * focal_unit_;
                }
                Mat coef;
                solve(J_v.t() * J_v, J_v.t() * J_f, coef, DECOMP_SVD);
                Mat reduced = J_f - J_v * coef;
                reduced.copyTo(J.rowRange(row, row + n));
            }
            row += n;
        }
        return true;
    }

    const std::vector<Mat>& poses() const { return poses_; }

private:
    std::vector<std::vector<std::vector<Vec3d>>> world_;     // per view, as a one-view problem
    std::vector<std::vector<std::vector<Point2d>>> image_;
    Point2d pp_;
    double focal_unit_;
    mutable std::vector<Mat> poses_;  // rvec, tvec of every view at the last focal seen: the warm starts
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
        CV_CheckGT(params.point_noise_px, 0.0, "FloorCalibrator: point_noise_px must be positive");
        CV_CheckGT(params.max_relative_focal_std, 0.0, "FloorCalibrator: max_relative_focal_std must be positive");
        params_ = params;
    }

    FloorCalibration calibrate(InputArray image_corners, Size2d rect_size) const CV_OVERRIDE
    {
        const std::vector<Point2d> image = readPoints(image_corners, "image_corners");
        if (image.size() != 4)
            CV_Error_(Error::StsBadSize,
                      ("image_corners: a floor rectangle has exactly 4 corners, got %d", (int)image.size()));
        return solve({FloorView{rectangleFloorPoints(rect_size), image}}, "image_corners").front();
    }

    FloorCalibration calibrateFloorPoints(InputArray image_points, InputArray floor_points) const CV_OVERRIDE
    {
        FloorView view{readPoints(floor_points, "floor_points"), readPoints(image_points, "image_points")};
        return solve({view}, "image_points").front();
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
            views.push_back(FloorView{readPoints(floor_points.getMat(v), tag + " floor_points"),
                                      readPoints(image_points.getMat(v), tag + " image_points")});
        }
        return solve(views, "image_points");
    }

private:
    Point2d principalPoint() const
    {
        if (params_.use_principal_point)
            return params_.principal_point;
        return Point2d((params_.image_size.width - 1) * 0.5, (params_.image_size.height - 1) * 0.5);
    }

    std::vector<FloorCalibration> solve(const std::vector<FloorView>& views, const std::string& what) const;

    Params params_;
};

// Rotation and translation from K^-1 H = lambda [r1 r2 t], orthonormalised, with the floor in front of the
// camera. Returns the floor_y_sign that puts the camera on the +Z side of the world.
int extrinsicsFromHomography(const Matx33d& H, const Matx33d& K, const std::vector<Point2d>& floor_points,
                             Matx33d& camera_R_world, Vec3d& t)
{
    const Matx33d M = K.inv() * H;
    const Vec3d m1(M(0, 0), M(1, 0), M(2, 0)), m2(M(0, 1), M(1, 1), M(2, 1)), m3(M(0, 2), M(1, 2), M(2, 2));
    double lambda = 2.0 / (norm(m1) + norm(m2));
    // Depth of the first floor point must be positive.
    const Vec3d x0 = M * Vec3d(floor_points[0].x, floor_points[0].y, 1.0);
    if (x0[2] < 0)
        lambda = -lambda;
    const Vec3d r1 = lambda * m1, r2 = lambda * m2;
    t = lambda * m3;
    const Vec3d r3 = r1.cross(r2);
    const Matx33d approx(r1[0], r2[0], r3[0], r1[1], r2[1], r3[1], r1[2], r2[2], r3[2]);
    // The nearest rotation (SVD), by Eigen's fixed-size 3 x 3 Jacobi SVD: cv::SVD's allocations cost more.
    const Eigen::Matrix3d approx_e = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(approx.val);
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(approx_e, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d U = svd.matrixU();
    if ((U * svd.matrixV().transpose()).determinant() < 0)
        U.col(2) = -U.col(2);
    const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> nearest = U * svd.matrixV().transpose();
    camera_R_world = Matx33d(nearest.data());
    // Camera centre in the (a, b, a x b) frame; on the negative side the corners turn clockwise seen from
    // above: then world Y = -b and Z = -(a x b) keep the frame right-handed with the camera above the floor.
    const Vec3d centre = -(camera_R_world.t() * t);
    if (centre[2] >= 0)
        return 1;
    for (int r = 0; r < 3; ++r)
    {
        camera_R_world(r, 1) = -camera_R_world(r, 1);
        camera_R_world(r, 2) = -camera_R_world(r, 2);
    }
    return -1;
}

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
        if (view.floor_points.size() != view.image_points.size())
            CV_Error_(Error::StsBadSize, ("%s: %d image points but %d floor points", tag.c_str(),
                                          (int)view.image_points.size(), (int)view.floor_points.size()));
        if (view.image_points.size() < 4)
            CV_Error_(Error::StsBadSize,
                      ("%s: at least 4 floor points are needed, got %d", tag.c_str(), (int)view.image_points.size()));
        checkFirstFourInGeneralPosition(view.floor_points, tag + " (floor coordinates)");
        checkFirstFourInGeneralPosition(view.image_points, tag);
        homographies[v] = detail::floorHomographyDLT(view.floor_points, view.image_points, tag.c_str());
        // All points must be on the same side of the horizon, i.e. all in front of the camera. A rectangle
        // whose corners are not in order around it (a bow tie) fails here.
        int sign = 0;
        for (const Point2d& X : view.floor_points)
        {
            const double w = (homographies[v] * Vec3d(X.x, X.y, 1))[2];
            const int s = w > 0 ? 1 : -1;
            if (sign == 0)
                sign = s;
            else if (s != sign)
                CV_Error_(Error::StsBadArg,
                          ("%s: the points cannot all lie on a floor in front of the camera (are the corners given "
                           "in order around the rectangle?)", tag.c_str()));
        }
    }

    // Closed-form focal(s).
    const bool fixed_focal = params_.focal > 0;
    const bool shared = !params_.per_view_focal || n_views == 1;
    std::vector<double> focals(n_views, params_.focal);
    if (!fixed_focal)
    {
        const Matx33d centre_and_scale =
            Matx33d(1 / pixel_scale, 0, -pp.x / pixel_scale, 0, 1 / pixel_scale, -pp.y / pixel_scale, 0, 0, 1);
        std::vector<double> alphas, betas;
        for (int v = 0; v < n_views; ++v)
        {
            Matx33d Hn = centre_and_scale * homographies[v];
            Hn *= 1.0 / norm(Hn, NORM_L2);
            if (!shared)
            {
                alphas.clear();
                betas.clear();
            }
            detail::focalConstraints(Hn, alphas, betas);
            if (!shared)
            {
                focals[v] = detail::focalFromConstraints(alphas, betas, pixel_scale);
                if (!(focals[v] > 0))
                    CV_Error_(ERROR_UNSOLVABLE_GEOMETRY,
                              ("%s, view %d: the focal length cannot be observed (the floor is seen nearly "
                               "parallel to the image plane); give the focal", what.c_str(), v));
            }
        }
        if (shared)
        {
            const double f = detail::focalFromConstraints(alphas, betas, pixel_scale);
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
        Matx33d R;
        Vec3d t;
        results[v].floor_y_sign = extrinsicsFromHomography(homographies[v], K, views[v].floor_points, R, t);
        if (results[v].floor_y_sign != results[0].floor_y_sign)
            CV_Error_(Error::StsBadArg,
                      ("%s, view %d: the floor points turn the other way round than in view 0; mark the corners "
                       "in the same order in every view", what.c_str(), v));
        Vec3d rvec;
        Rodrigues(R, rvec);
        results[v].camera.rvec = rvec;
        results[v].camera.tvec = t;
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
    if (n_focals == 1 && n_views > 1)
    {
        std::vector<Mat> poses;
        for (int v = 0; v < n_views; ++v)
            poses.push_back(param.rowRange(1 + 6 * v, 7 + 6 * v).clone());
        const Ptr<SharedFocalCallback> shared_cb =
            makePtr<SharedFocalCallback>(world, image, pp, focal_units[0], poses, params_.max_iterations);
        Mat focal_param(1, 1, CV_64F, Scalar(1.0));
        const int it = LMSolver::create(shared_cb, params_.max_iterations, 1e-12)->run(focal_param);
        // The poses of the focal LM settled on (its last call may have been a rejected trial).
        Mat err_reduced, J_reduced;
        shared_cb->compute(focal_param, err_reduced, J_reduced);
        param.at<double>(0) = focal_param.at<double>(0);
        for (int v = 0; v < n_views; ++v)
            shared_cb->poses()[v].copyTo(param.rowRange(1 + 6 * v, 7 + 6 * v));
        // The reduced column's squared norm is the Schur complement of the poses in J'J.
        const double information = J_reduced.dot(J_reduced) / (focal_units[0] * focal_units[0]);
        std::fill(focal_std.begin(), focal_std.end(), params_.point_noise_px / std::sqrt(information));
        std::fill(iterations.begin(), iterations.end(), std::abs(it));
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
            iterations[v] = std::abs(LMSolver::create(view_cb, params_.max_iterations, kStepTolerance)->run(p));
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

}  // namespace

Ptr<FloorCalibrator> FloorCalibrator::create(const FloorCalibrator::Params& params)
{
    return makePtr<FloorCalibratorImpl>(params);
}

}  // namespace sportpose
}  // namespace cv
