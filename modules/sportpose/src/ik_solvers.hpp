// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: the chain solvers of ConstrainedIKSkeleton (trunk by damped least squares, limbs analytically).
#ifndef OPENCV_SPORTPOSE_IK_SOLVERS_HPP
#define OPENCV_SPORTPOSE_IK_SOLVERS_HPP

#include "opencv2/sportpose/skeleton.hpp"
#include "skeleton_internal.hpp"

namespace cv {
namespace sportpose {
namespace detail {

//! Feature targets with a presence mask, world frame.
struct Targets
{
    std::array<Vec3, FEATURE_COUNT> p;
    std::array<bool, FEATURE_COUNT> has;
    Targets()
    {
        p.fill(Vec3::Zero());
        has.fill(false);
    }
};

//! Everything a chain solver reads.
struct IKModel
{
    const BodyTable& table;
    const std::vector<JointLimit>& limits;
    const ConstrainedIKSkeleton::Params& params;
};

/** The world rotation of a limb's root joint (hip/shoulder) that puts the upper bone (rest direction b1) along
t and the lower bone (rest direction b2 in the middle joint's frame, bent by theta about the hinge axis) along s.
Returns false when the limb is straight (the twist about the bone is then undefined). */
inline bool limbRootFromDirections(const Vec3& b1, const Vec3& b2, const Vec3& hinge, double theta, const Vec3& t,
                                   const Vec3& s, Mat3& world_R_root)
{
    const Vec3 c0 = Eigen::AngleAxisd(theta, hinge) * b2;
    const Vec3 n0 = b1.cross(c0), n = t.cross(s);
    if (n0.norm() < 1e-9 || n.norm() < 1e-9)
        return false;
    const Vec3 n0u = n0.normalized(), nu = n.normalized();
    Mat3 F0, F;
    F0 << b1, n0u, b1.cross(n0u);
    F << t, nu, t.cross(nu);
    world_R_root = F * F0.transpose();
    return true;
}

/** Rules 1-3: places the root at the pelvis feature (or the hips' midpoint), then fits the root orientation,
the spine and the clavicles to the hips, head and shoulders by projected Levenberg-Marquardt. Updates @p pose
and the trunk joints of @p kin. */
void solveTrunk(const IKModel& model, const Targets& targets, PoseQ& pose, Kin& kin);

/** Rules 4-5 for one limb: two-bone IK to the end-effector with the swivel chosen by the middle feature inside
the feasible swivel interval; the floor by raising the end-effector and solving again. @p kin must hold the
limb root's parent; on return it holds the limb's joints. */
void solveLimb(const IKModel& model, const LimbChain& limb, const Targets& targets, PoseQ& pose, Kin& kin);

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
