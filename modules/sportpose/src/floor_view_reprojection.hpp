// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: the reprojection error of one view's floor points as a function of its camera, in fixed-size Eigen,
// for floor_single_view_lm.hpp's Levenberg-Marquardt.
#ifndef OPENCV_SPORTPOSE_FLOOR_VIEW_REPROJECTION_HPP
#define OPENCV_SPORTPOSE_FLOOR_VIEW_REPROJECTION_HPP

#include "precomp.hpp"
#include "floor_extrinsics.hpp"
#include "floor_single_view_lm.hpp"

#include <Eigen/Dense>

namespace cv {
namespace sportpose {
namespace detail {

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
    using Rows = Eigen::Matrix<double, Eigen::Dynamic, kParams>;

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

    //! The residuals (u, v per point, pixels) and their Jacobian rows at x, stored.
    void residualsAndJacobian(const Vector& x, Eigen::VectorXd& r, Rows& J) const
    {
        NormalEquations<kParams> unused;
        r.resize(2 * n_);
        J.resize(2 * n_, kParams);
        evaluate<true>(x, unused, nullptr, &r, &J);
    }

private:
    // Sum of squared residuals; with kJacobian also J'J and J'r accumulated point by point, and the residuals and
    // Jacobian rows stored where `r_out` and `J_out` are given.
    template <bool kJacobian>
    double evaluate(const Vector& x, NormalEquations<kParams>& ne, double* max_abs_residual,
                    Eigen::VectorXd* r_out = nullptr, Rows* J_out = nullptr) const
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
            if (r_out)
            {
                r_out->template segment<2>(2 * i) << e0, e1;
                J_out->template middleRows<2>(2 * i) = J;
            }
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

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
