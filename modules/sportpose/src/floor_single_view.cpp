// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "floor_single_view.hpp"

#include "floor_extrinsics.hpp"
#include "floor_homography.hpp"
#include "floor_single_view_lm.hpp"

namespace cv {
namespace sportpose {
namespace detail {

namespace {

/** The reprojection error of the floor points of one view as a function of the camera: parameters
[focal factor | rvec | tvec] (kParams = 7, the focal is focal_unit * factor so that its parameter is of order
one like the others) or [rvec | tvec] (kParams = 6, the focal fixed at focal_unit). The same cost and
parameterisation as FloorReprojectionCallback of the multi-view path. */
template <int NParams>
class FloorViewReprojection
{
public:
    static constexpr int kParams = NParams;
    static constexpr bool kFreeFocal = NParams == 7;
    using Vector = Eigen::Matrix<double, kParams, 1>;

    FloorViewReprojection(const Point2d* floor_points, const Point2d* image_points, int n, int floor_y_sign,
                          const Point2d& pp, double focal_unit)
        : floor_(floor_points), image_(image_points), n_(n), floor_y_sign_(floor_y_sign), pp_(pp),
          focal_unit_(focal_unit)
    {
    }

    double focal(const Vector& x) const { return kFreeFocal ? x(0) * focal_unit_ : focal_unit_; }
    static Eigen::Vector3d rvec(const Vector& x) { return x.template segment<3>(kFreeFocal ? 1 : 0); }
    static Eigen::Vector3d tvec(const Vector& x) { return x.template segment<3>(kFreeFocal ? 4 : 3); }

    //! The world point (a, floor_y_sign * b, 0) of floor point i.
    Eigen::Vector3d worldPoint(int i) const { return Eigen::Vector3d(floor_[i].x, floor_y_sign_ * floor_[i].y, 0); }

    double cost(const Vector& x, double* max_abs_residual) const
    {
        NormalEquations<kParams> unused;
        return evaluate<false>(x, unused, max_abs_residual);
    }

    void normalEquations(const Vector& x, NormalEquations<kParams>& out) const
    {
        out.JtJ.setZero();
        out.Jtr.setZero();
        out.cost = evaluate<true>(x, out, &out.max_abs_residual);
    }

private:
    // Sum of squared residuals; with kJacobian also J'J and J'r accumulated point by point (J is never stored).
    template <bool kJacobian>
    double evaluate(const Vector& x, NormalEquations<kParams>& ne, double* max_abs_residual) const
    {
        const double f = focal(x);
        const Eigen::Vector3d r = rvec(x), t = tvec(x);
        const Eigen::Matrix3d camera_R_world = rotationFromRvec(r);
        Eigen::Matrix3d J_left;
        if (kJacobian)
            J_left = leftJacobianSO3(r);
        double cost = 0, max_abs = 0;
        for (int i = 0; i < n_; ++i)
        {
            const Eigen::Vector3d R_X = camera_R_world * worldPoint(i);
            const Eigen::Vector3d x_cam = R_X + t;
            const double iz = 1.0 / x_cam(2);
            const double xn = x_cam(0) * iz, yn = x_cam(1) * iz;
            const double e0 = f * xn + pp_.x - image_[i].x, e1 = f * yn + pp_.y - image_[i].y;
            cost += e0 * e0 + e1 * e1;
            max_abs = std::max(max_abs, std::max(std::abs(e0), std::abs(e1)));
            if (!kJacobian)
                continue;
            // d(u, v) / d x_cam, then through x_cam = R(r) X + t: d x_cam / d r = -[R X]x J_l(r).
            Eigen::Matrix<double, 2, 3> du_dxcam;
            du_dxcam << f * iz, 0, -f * xn * iz, 0, f * iz, -f * yn * iz;
            Eigen::Matrix3d minus_skew_RX;
            minus_skew_RX << 0, R_X(2), -R_X(1), -R_X(2), 0, R_X(0), R_X(1), -R_X(0), 0;
            Eigen::Matrix<double, 2, kParams> J;
            if (kFreeFocal)
                J.col(0) << xn * focal_unit_, yn * focal_unit_;
            const Eigen::Matrix<double, 2, 3> du_dxcam_dR = du_dxcam.lazyProduct(minus_skew_RX);
            J.template middleCols<3>(kFreeFocal ? 1 : 0) = du_dxcam_dR.lazyProduct(J_left);
            J.template middleCols<3>(kFreeFocal ? 4 : 3) = du_dxcam;
            // J'J += J_i' J_i on the upper triangle, by plain loops: Eigen's rank update takes its general
            // (blocked, dynamic) product path even here.
            for (int a = 0; a < kParams; ++a)
            {
                for (int b = a; b < kParams; ++b)
                    ne.JtJ(a, b) += J(0, a) * J(0, b) + J(1, a) * J(1, b);
                ne.Jtr(a) += J(0, a) * e0 + J(1, a) * e1;
            }
        }
        if (kJacobian)
            for (int a = 0; a < kParams; ++a)
                for (int b = 0; b < a; ++b)
                    ne.JtJ(a, b) = ne.JtJ(b, a);
        if (max_abs_residual)
            *max_abs_residual = max_abs;
        return cost;
    }

    const Point2d* floor_;
    const Point2d* image_;
    int n_;
    int floor_y_sign_;
    Point2d pp_;
    double focal_unit_;
};

// [(J'J)^-1]_00 by a Cholesky factorisation of the small normal matrix; infinite when J'J is not positive
// definite, i.e. the first parameter is not observed.
template <int N>
double firstParameterVariance(const Eigen::Matrix<double, N, N>& JtJ)
{
    FixedCholesky<N> cholesky;
    if (!cholesky.compute(JtJ))
        return std::numeric_limits<double>::infinity();
    const double var = cholesky.solve(Eigen::Matrix<double, N, 1>::Unit(0))(0);
    return var > 0 && std::isfinite(var) ? var : std::numeric_limits<double>::infinity();
}

// Refines the camera of `out` (focal `focal0`, rvec, tvec from the closed form) and fills the quality figures.
template <int NParams>
void refine(const Point2d* floor_points, const Point2d* image_points, int n, const FloorCalibrator::Params& params,
            const Point2d& pp, double focal0, const char* what, FloorCalibration& out)
{
    using Problem = FloorViewReprojection<NParams>;
    const Problem problem(floor_points, image_points, n, out.floor_y_sign, pp, focal0);
    typename Problem::Vector x;
    const int pose = Problem::kFreeFocal ? 1 : 0;
    if (Problem::kFreeFocal)
        x(0) = 1.0;
    for (int k = 0; k < 3; ++k)
    {
        x(pose + k) = out.camera.rvec[k];
        x(pose + 3 + k) = out.camera.tvec[k];
    }
    NormalEquations<NParams> at_x;
    const LMOutcome outcome = runFixedSizeLM(problem, x, params.max_iterations, kFloorStepTolerance, at_x);
    if (!x.allFinite())
        CV_Error_(ERROR_UNSOLVABLE_GEOMETRY, ("%s: the camera refinement diverged", what));

    const double f = problem.focal(x);
    if (!(f > 0))
        CV_Error_(ERROR_UNSOLVABLE_GEOMETRY,
                  ("%s: the refined focal length is not positive: the focal cannot be observed; give it", what));
    out.camera.fx = out.camera.fy = f;
    out.camera.cx = pp.x;
    out.camera.cy = pp.y;
    const Eigen::Vector3d r = Problem::rvec(x), t = Problem::tvec(x);
    out.camera.rvec = Vec3d(r(0), r(1), r(2));
    out.camera.tvec = Vec3d(t(0), t(1), t(2));
    out.rms_px = std::sqrt(at_x.cost / n);
    out.iterations = outcome.iterations;
    out.converged = outcome.converged;
    out.focal_std_px = std::numeric_limits<double>::quiet_NaN();
    if (Problem::kFreeFocal)
    {
        // Focal covariance sigma^2 (J'J)^-1 with the focal in pixels: its ff element only.
        out.focal_std_px = params.point_noise_px * std::sqrt(firstParameterVariance<NParams>(at_x.JtJ)) * focal0;
        if (!(out.focal_std_px <= params.max_relative_focal_std * f))
            CV_Error_(ERROR_UNSOLVABLE_GEOMETRY,
                      ("%s: the focal length is not observable from this view (%.0f px +- %.0f px at %g px point "
                       "noise); give the focal", what, f, out.focal_std_px, params.point_noise_px));
    }
    const Eigen::Matrix3d camera_R_world = rotationFromRvec(r);
    for (int i = 0; i < n; ++i)
        if (!((camera_R_world * problem.worldPoint(i) + t)(2) > 0))
            CV_Error_(ERROR_UNSOLVABLE_GEOMETRY, ("%s: after refinement a floor point lies behind the camera", what));
}

}  // namespace

FloorCalibration calibrateSingleView(const Point2d* floor_points, const Point2d* image_points, int n,
                                     const FloorCalibrator::Params& params, const Point2d& pp, const char* what)
{
    checkFirstFourInGeneralPosition(floor_points, what, " (floor coordinates)");
    checkFirstFourInGeneralPosition(image_points, what);
    const Matx33d image_H_floor = floorHomographyDLT(floor_points, image_points, n, what);
    checkAllOnOneSideOfTheHorizon(image_H_floor, floor_points, n, what);

    const bool fixed_focal = params.focal > 0;
    // Pixels are divided by this scale in the closed form so that its equations are well conditioned.
    const double pixel_scale = std::max(params.image_size.width, params.image_size.height);
    const double focal0 = fixed_focal ? params.focal : closedFormFocal(image_H_floor, pp, pixel_scale);
    if (!(focal0 > 0))
        CV_Error_(ERROR_UNSOLVABLE_GEOMETRY, ("%s: the focal length cannot be observed (the floor is seen nearly "
                                              "parallel to the image plane); give the focal", what));

    FloorCalibration out;
    const Matx33d K(focal0, 0, pp.x, 0, focal0, pp.y, 0, 0, 1);
    out.floor_y_sign = extrinsicsFromHomography(image_H_floor, K, floor_points[0], out.camera.rvec, out.camera.tvec);
    if (fixed_focal)
        refine<6>(floor_points, image_points, n, params, pp, focal0, what, out);
    else
        refine<7>(floor_points, image_points, n, params, pp, focal0, what, out);
    return out;
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
