// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "floor_extrinsics.hpp"

#include <Eigen/Dense>

namespace cv {
namespace sportpose {
namespace detail {

namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& v)
{
    Eigen::Matrix3d S;
    S << 0, -v(2), v(1), v(2), 0, -v(0), -v(1), v(0), 0;
    return S;
}

}  // namespace

Eigen::Matrix3d rotationFromRvec(const Eigen::Vector3d& rvec)
{
    const double angle = rvec.norm();
    if (!(angle > 0))
        return Eigen::Matrix3d::Identity();
    return Eigen::AngleAxisd(angle, rvec / angle).toRotationMatrix();
}

Eigen::Vector3d rvecFromRotation(const Eigen::Matrix3d& R)
{
    // Through the quaternion (Eigen's robust conversion), which stays accurate near 0 and near pi.
    const Eigen::AngleAxisd angle_axis(R);
    return angle_axis.angle() * angle_axis.axis();
}

Eigen::Matrix3d leftJacobianSO3(const Eigen::Vector3d& rvec)
{
    const double angle2 = rvec.squaredNorm(), angle = std::sqrt(angle2);
    // J_l = I + (1 - cos a) / a^2 [r]x + (a - sin a) / a^3 [r]x^2; below 1e-4 rad the series (to a^2) is exact
    // to round-off where the closed form would cancel.
    double c1, c2;
    if (angle < 1e-4)
    {
        c1 = 0.5 - angle2 / 24;
        c2 = 1.0 / 6 - angle2 / 120;
    }
    else
    {
        c1 = (1 - std::cos(angle)) / angle2;
        c2 = (angle - std::sin(angle)) / (angle2 * angle);
    }
    const Eigen::Matrix3d S = skew(rvec);
    return Eigen::Matrix3d::Identity() + c1 * S + c2 * (S * S);
}

int extrinsicsFromHomography(const Matx33d& H, const Matx33d& K, const Point2d& first_floor_point, Vec3d& rvec,
                             Vec3d& tvec)
{
    const Matx33d M = K.inv() * H;
    const Vec3d m1(M(0, 0), M(1, 0), M(2, 0)), m2(M(0, 1), M(1, 1), M(2, 1)), m3(M(0, 2), M(1, 2), M(2, 2));
    double lambda = 2.0 / (norm(m1) + norm(m2));
    // Depth of the first floor point must be positive.
    const Vec3d x0 = M * Vec3d(first_floor_point.x, first_floor_point.y, 1.0);
    if (x0[2] < 0)
        lambda = -lambda;
    const Vec3d r1 = lambda * m1, r2 = lambda * m2;
    const Vec3d t = lambda * m3;
    const Vec3d r3 = r1.cross(r2);
    Eigen::Matrix3d approx;
    approx << r1[0], r2[0], r3[0], r1[1], r2[1], r3[1], r1[2], r2[2], r3[2];
    // The nearest rotation (SVD), by Eigen's fixed-size 3 x 3 Jacobi SVD: cv::SVD's allocations cost more.
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(approx, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d U = svd.matrixU();
    if ((U * svd.matrixV().transpose()).determinant() < 0)
        U.col(2) = -U.col(2);
    Eigen::Matrix3d camera_R_floor = U * svd.matrixV().transpose();
    const Eigen::Vector3d t_e(t[0], t[1], t[2]);
    tvec = t;
    // Camera centre in the (a, b, a x b) frame; on the negative side the corners turn clockwise seen from
    // above: then world Y = -b and Z = -(a x b) keep the frame right-handed with the camera above the floor.
    const Eigen::Vector3d centre = -(camera_R_floor.transpose() * t_e);
    int floor_y_sign = 1;
    if (centre(2) < 0)
    {
        camera_R_floor.col(1) = -camera_R_floor.col(1);
        camera_R_floor.col(2) = -camera_R_floor.col(2);
        floor_y_sign = -1;
    }
    const Eigen::Vector3d r = rvecFromRotation(camera_R_floor);
    rvec = Vec3d(r(0), r(1), r(2));
    return floor_y_sign;
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
