// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal helpers of the body model: Eigen rotations, the joint table and a fast forward kinematics.
#ifndef OPENCV_SPORTPOSE_SKELETON_INTERNAL_HPP
#define OPENCV_SPORTPOSE_SKELETON_INTERNAL_HPP

#include "opencv2/sportpose/body_model.hpp"
#include "opencv2/sportpose/joint_limits.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>

namespace cv {
namespace sportpose {
namespace detail {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

inline Quat toQuat(const Vec4d& q)
{
    Quat r(q[0], q[1], q[2], q[3]);
    const double n = r.norm();
    if (!(n > 1e-300) || !std::isfinite(n))
        return Quat::Identity();
    r.coeffs() /= n;
    return r;
}
inline Vec4d fromQuat(const Quat& q)
{
    return Vec4d(q.w(), q.x(), q.y(), q.z());
}
inline Vec3 toVec(const Vec3d& v) { return Vec3(v[0], v[1], v[2]); }
inline Vec3d fromVec(const Vec3& v) { return Vec3d(v.x(), v.y(), v.z()); }

//! exp of a rotation vector.
inline Quat expRotation(const Vec3& w)
{
    const double a = w.norm();
    if (a < 1e-12)
        return Quat(1.0, 0.5 * w.x(), 0.5 * w.y(), 0.5 * w.z()).normalized();
    const double s = std::sin(0.5 * a) / a;
    return Quat(std::cos(0.5 * a), s * w.x(), s * w.y(), s * w.z());
}
//! log of a unit quaternion: the rotation vector with angle in [0, pi].
inline Vec3 logRotation(Quat q)
{
    if (q.w() < 0)
        q.coeffs() = -q.coeffs();
    const Vec3 v = q.vec();
    const double s = v.norm();
    if (s < 1e-12)
        return 2.0 * v;
    return (2.0 * std::atan2(s, q.w()) / s) * v;
}
//! The smallest rotation taking unit vector a to unit vector b (b = R a); a stable choice when they oppose.
inline Quat minimalRotation(const Vec3& a, const Vec3& b)
{
    return Quat::FromTwoVectors(a, b);
}
//! An angle wrapped into (-pi, pi].
inline double wrapAngle(double a)
{
    a = std::remainder(a, 2.0 * CV_PI);
    return a <= -CV_PI ? a + 2.0 * CV_PI : a;
}
//! A unit vector perpendicular to a unit vector.
inline Vec3 anyPerpendicular(const Vec3& n)
{
    const Vec3 t = std::abs(n.x()) < 0.8 ? Vec3::UnitX() : Vec3::UnitY();
    return (t - t.dot(n) * n).normalized();
}

//! The joint table: parents and which joints are end-effectors of which limb.
extern const std::array<int, JOINT_COUNT> kJointParent;

//! A limb of the five chains: root (hip/shoulder), mid (knee/elbow), end (ankle/wrist) and their features.
struct LimbChain
{
    int root, mid, end;
    int f_root, f_mid, f_end;
};
extern const std::array<LimbChain, 4> kLimbs;  // left leg, left arm, right leg, right arm (solving order)

//! Rest offsets of every joint and end site, precomputed for a body.
struct BodyTable
{
    explicit BodyTable(const BodyDimensions& body);
    std::array<Vec3, JOINT_COUNT> offset;    //!< joint in its parent's frame
    std::array<Vec3, JOINT_COUNT> end_site;  //!< end site in the joint's frame (zero if none)
    Vec3 l_heel, r_heel;                     //!< heels in the ankle frames
};

//! An internal pose: root position and JOINT_COUNT unit quaternions (q[0] = world_R_pelvis).
struct PoseQ
{
    Vec3 root = Vec3::Zero();
    std::array<Quat, JOINT_COUNT> q;
    PoseQ() { q.fill(Quat::Identity()); }
};
PoseQ toPoseQ(const BodyPose& pose);
BodyPose fromPoseQ(const PoseQ& pose);

//! World joint frames of an internal pose.
struct Kin
{
    std::array<Vec3, JOINT_COUNT> p;
    std::array<Mat3, JOINT_COUNT> R;
};
//! Forward kinematics of joints [0, JOINT_COUNT) (all) into @p kin.
void forward(const BodyTable& table, const PoseQ& pose, Kin& kin);
//! Forward kinematics of one joint from its (already computed) parent.
inline void forwardJoint(const BodyTable& table, const PoseQ& pose, int j, Kin& kin)
{
    const int parent = kJointParent[j];
    if (parent < 0)
    {
        kin.p[j] = pose.root;
        kin.R[j] = pose.q[j].toRotationMatrix();
        return;
    }
    kin.p[j] = kin.p[parent] + kin.R[parent] * table.offset[j];
    kin.R[j] = kin.R[parent] * pose.q[j].toRotationMatrix();
}
//! The world position of a posing feature.
Vec3 featurePosition(const BodyTable& table, const Kin& kin, int feature);
//! The lowest Z of the floor points of the given joints' segments (the joint, its end site, heel).
double lowestPoint(const BodyTable& table, const Kin& kin, int first_joint, int last_joint);

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
