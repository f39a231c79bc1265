// This file is part of sportpose, a module in the style of OpenCV contrib.
// A limb of the constrained IK: analytic two-bone IK with the swivel angle (Tolani, Goswami & Badler 2000).
#include "precomp.hpp"

#include "ik_solvers.hpp"

namespace cv {
namespace sportpose {
namespace detail {

namespace {

// The geometry of one limb solve: the circle on which the middle joint (knee/elbow) may lie.
struct SwivelCircle
{
    Vec3 P;        // root joint (hip/shoulder), world
    Vec3 E;        // reached end-effector position, world
    Vec3 C;        // circle centre
    Vec3 u, v;     // circle basis, u along the natural bend direction
    double radius;
    double theta;  // hinge angle
};

struct LimbFrame
{
    const BodyTable& table;
    const JointLimit& root_limit;
    const JointLimit& mid_limit;
    Mat3 world_R_parent;  // frame of the root joint's parent
    Quat warm_root;       // warm-start local rotation of the root joint
    Vec3 b1, b2;          // rest directions of the upper and lower bone
    double L1, L2;
    Vec3 hinge;           // hinge axis in the root joint's frame (the middle joint's parent frame)
};

// The world rotation of the root joint that puts the upper bone along t and the lower bone along s, with the
// hinge bent by theta. Unique when the limb is bent; when it is straight, the warm start's twist is kept.
Quat rootRotation(const LimbFrame& f, const SwivelCircle& c, const Vec3& mid)
{
    const Vec3 t = (mid - c.P).normalized();
    const Vec3 s = (c.E - mid).normalized();
    Mat3 world_R_root;
    if (limbRootFromDirections(f.b1, f.b2, f.hinge, c.theta, t, s, world_R_root))
        return Quat(world_R_root);
    const Mat3 warm = f.world_R_parent * f.warm_root.toRotationMatrix();
    return minimalRotation(warm * f.b1, t) * Quat(warm);
}

Vec3 midAt(const SwivelCircle& c, double phi)
{
    return c.C + c.radius * (std::cos(phi) * c.u + std::sin(phi) * c.v);
}

double angleBetween(const Quat& a, const Quat& b)
{
    return 2.0 * std::acos(std::min(1.0, std::abs(a.dot(b))));
}

// A toe or heel through the floor while the ankle is high enough: turn the foot towards flat (within the ankle's
// limits), as little as needed, before moving the leg. Returns the new lowest point of the limb.
double levelFoot(const IKModel& model, const LimbChain& limb, PoseQ& pose, Kin& kin)
{
    const BodyTable& table = model.table;
    const JointLimit& limit = model.limits[limb.end];
    const Quat warm = pose.q[limb.end];
    const Mat3& world_R_foot = kin.R[limb.end];
    const Quat world_flat = minimalRotation(world_R_foot * Vec3::UnitZ(), Vec3::UnitZ()) * Quat(world_R_foot);
    const Quat flat = toQuat(limit.project(fromQuat(Quat(kin.R[limb.mid].transpose()) * world_flat)));
    auto lowestAt = [&](double t) {
        pose.q[limb.end] = toQuat(limit.project(fromQuat(warm.slerp(t, flat))));
        forwardJoint(table, pose, limb.end, kin);
        return lowestPoint(table, kin, limb.mid, limb.end);
    };
    Quat goal = flat;
    if (lowestAt(1.0) < 0)
    {
        // Flat is not always the highest a foot can be (a foot on its toes or heel near its limits is higher
        // than a flat one that the ankle can hardly reach): the highest foot over a grid of the ankle's range.
        double best = lowestAt(1.0);
        if (limit.type == JointLimit::BALL)
        {
            const double mid = 0.5 * (limit.twist[0] + limit.twist[1]), half = 0.5 * (limit.twist[1] - limit.twist[0]);
            for (int ir = 1; ir <= 4; ++ir)
                for (int ia = 0; ia < 16; ++ia)
                    for (int it = -2; it <= 2; ++it)
                    {
                        const double r = 0.25 * ir, a = 2 * CV_PI * ia / 16;
                        const double c = std::cos(a), s = std::sin(a);
                        const double a1 = c >= 0 ? limit.swing1[1] : -limit.swing1[0];
                        const double a2 = s >= 0 ? limit.swing2[1] : -limit.swing2[0];
                        const Quat q = toQuat(limit.compose(Vec3d(r * a1 * c, r * a2 * s, mid + 0.5 * it * half)));
                        pose.q[limb.end] = q;
                        forwardJoint(table, pose, limb.end, kin);
                        const double z = lowestPoint(table, kin, limb.mid, limb.end);
                        if (z > best)
                        {
                            best = z;
                            goal = q;
                        }
                    }
        }
        if (best < 0)
        {
            // No foot is high enough: the leg has to move (the highest foot found, so that it moves least).
            pose.q[limb.end] = toQuat(limit.project(fromQuat(goal)));
            forwardJoint(table, pose, limb.end, kin);
            return lowestPoint(table, kin, limb.mid, limb.end);
        }
    }
    // As little turn from the warm start as is needed towards the goal.
    auto lowestTowards = [&](double t) {
        pose.q[limb.end] = toQuat(limit.project(fromQuat(warm.slerp(t, goal))));
        forwardJoint(table, pose, limb.end, kin);
        return lowestPoint(table, kin, limb.mid, limb.end);
    };
    if (lowestTowards(1.0) < 0)
        return lowestTowards(1.0);
    double in = 1.0, out = 0.0;
    for (int b = 0; b < 20; ++b)
    {
        const double mid = 0.5 * (in + out);
        (lowestTowards(mid) >= 0 ? in : out) = mid;
    }
    return lowestTowards(in);
}

}  // namespace

void solveLimb(const IKModel& model, const LimbChain& limb, const Targets& targets, PoseQ& pose, Kin& kin)
{
    const BodyTable& table = model.table;
    const int parent = kJointParent[limb.root];
    LimbFrame f{table, model.limits[limb.root], model.limits[limb.mid], kin.R[parent], pose.q[limb.root],
                Vec3::Zero(), Vec3::Zero(), table.offset[limb.mid].norm(), table.offset[limb.end].norm(),
                toVec(model.limits[limb.mid].axis).normalized()};
    f.b1 = table.offset[limb.mid] / f.L1;
    f.b2 = table.offset[limb.end] / f.L2;
    const Quat parent_q(f.world_R_parent);
    const bool use_floor = model.params.use_floor;

    bool has_end = targets.has[limb.f_end];
    bool has_mid = targets.has[limb.f_mid];
    Vec3 end_target = targets.p[limb.f_end];
    const Vec3 mid_target = targets.p[limb.f_mid];
    // The end joint's own rotation (foot, hand) is observed by no feature: the warm start's, inside its limits.
    pose.q[limb.end] = toQuat(model.limits[limb.end].project(fromQuat(pose.q[limb.end])));

    for (int attempt = 0; attempt <= std::max(0, model.params.floor_retries); ++attempt)
    {
        forwardJoint(table, pose, limb.root, kin);
        const Vec3 P = kin.p[limb.root];
        if (!has_end)
        {
            // No end-effector: the limb keeps its warm-start shape; a marked middle joint turns the upper bone
            // towards it.
            if (has_mid && (mid_target - P).norm() > 1e-9)
            {
                const Mat3 world_R_root = f.world_R_parent * pose.q[limb.root].toRotationMatrix();
                const Quat turned = minimalRotation(world_R_root * f.b1, (mid_target - P).normalized()) *
                                    Quat(world_R_root);
                pose.q[limb.root] = (parent_q.conjugate() * turned).normalized();
            }
            pose.q[limb.root] = toQuat(f.root_limit.project(fromQuat(pose.q[limb.root])));
            pose.q[limb.mid] = toQuat(f.mid_limit.project(fromQuat(pose.q[limb.mid])));
        }
        else
        {
            // Reach: the hinge angle from the distance, clamped to what the bones and the hinge limits allow.
            double lo = f.mid_limit.twist[0], hi = f.mid_limit.twist[1];
            double sign = 1.0;
            if (hi <= 0 && lo < 0)
            {
                sign = -1.0;
                std::swap(lo, hi);
                lo = -lo;
                hi = -hi;
            }
            lo = std::max(lo, 0.0);
            hi = std::min(hi, CV_PI);
            auto reach = [&](double th) {
                return std::sqrt(std::max(0.0, f.L1 * f.L1 + f.L2 * f.L2 + 2 * f.L1 * f.L2 * std::cos(th)));
            };
            Vec3 D = end_target - P;
            double d = D.norm();
            Vec3 n;
            if (d > 1e-12)
                n = D / d;
            else
            {
                // The target is on the root joint: keep the warm start's direction to the end.
                forwardJoint(table, pose, limb.mid, kin);
                forwardJoint(table, pose, limb.end, kin);
                const Vec3 w = kin.p[limb.end] - P;
                n = w.norm() > 1e-12 ? Vec3(w.normalized()) : Vec3(f.world_R_parent * f.b1);
            }
            const double dmax = reach(lo), dmin = reach(hi);
            d = std::min(std::max(d, dmin), dmax);
            double cos_theta = (d * d - f.L1 * f.L1 - f.L2 * f.L2) / (2 * f.L1 * f.L2);
            double theta = std::acos(std::min(1.0, std::max(-1.0, cos_theta)));
            theta = std::min(std::max(theta, lo), hi);
            // At full reach theta grows with the square root of the round-off in d: snap it to the straight limb.
            if (d >= dmax - 1e-12 * (f.L1 + f.L2))
                theta = lo;
            d = reach(theta);
            SwivelCircle c;
            c.P = P;
            c.E = P + d * n;
            c.theta = sign * theta;
            // The angle at the root from theta itself (not from the distances again): exact and well conditioned
            // when the limb is nearly straight.
            double cos_alpha = 1.0, sin_alpha = 0.0;
            if (d > 1e-12)
            {
                cos_alpha = (f.L1 + f.L2 * std::cos(theta)) / d;
                sin_alpha = f.L2 * std::sin(theta) / d;
            }
            c.C = P + f.L1 * cos_alpha * n;
            c.radius = f.L1 * sin_alpha;
            // phi = 0 where the middle joint goes when the hinge bends from the rest pose (knee forwards, elbow
            // backwards), relative to the parent frame.
            Vec3 natural = f.world_R_parent * (sign * f.b1.cross(f.hinge));
            natural -= natural.dot(n) * n;
            c.u = natural.norm() > 1e-9 ? Vec3(natural.normalized()) : anyPerpendicular(n);
            c.v = n.cross(c.u);

            // Rule 5: the swivel that best matches the middle feature, else the warm start's.
            double phi_star = 0;
            Vec3 reference = has_mid ? mid_target
                                     : Vec3(P + f.world_R_parent * (pose.q[limb.root] * (f.L1 * f.b1)));
            Vec3 w = reference - c.C;
            const double wu = w.dot(c.u), wv = w.dot(c.v);
            if (std::hypot(wu, wv) > 1e-12)
                phi_star = std::atan2(wv, wu);
            else if (has_mid)
            {
                w = Vec3(P + f.world_R_parent * (pose.q[limb.root] * (f.L1 * f.b1))) - c.C;
                if (std::hypot(w.dot(c.u), w.dot(c.v)) > 1e-12)
                    phi_star = std::atan2(w.dot(c.v), w.dot(c.u));
            }
            auto localRoot = [&](double phi) {
                return (parent_q.conjugate() * rootRotation(f, c, midAt(c, phi))).normalized();
            };
            auto feasible = [&](double phi) {
                if (use_floor && midAt(c, phi).z() < 0)
                    return false;
                return f.root_limit.isFeasible(fromQuat(localRoot(phi)), 1e-9);
            };
            double phi = phi_star;
            if (!feasible(phi_star))
            {
                // The feasible swivel interval nearest phi*: walk outwards from phi* on both sides, then bisect
                // the first boundary found.
                const int N = std::max(8, model.params.swivel_samples);
                const double step = 2 * CV_PI / N;
                bool found = false;
                for (int k = 1; k <= N / 2 && !found; ++k)
                    for (int side = -1; side <= 1 && !found; side += 2)
                    {
                        const double candidate = phi_star + side * k * step;
                        if (!feasible(candidate))
                            continue;
                        double in = candidate, out = candidate - side * step;
                        for (int b = 0; b < 24; ++b)
                        {
                            const double mid = 0.5 * (in + out);
                            (feasible(mid) ? in : out) = mid;
                        }
                        phi = in;
                        found = true;
                    }
                if (!found)
                {
                    // No swivel is feasible: the least violating one, then the root joint projected into its
                    // limits (the end-effector then misses its target: the nearest feasible pose we find).
                    double best = std::numeric_limits<double>::infinity();
                    for (int k = 0; k < N; ++k)
                    {
                        const double candidate = phi_star + k * step;
                        const Quat q = localRoot(candidate);
                        const double violation = angleBetween(q, toQuat(f.root_limit.project(fromQuat(q)))) +
                                                 std::max(0.0, -midAt(c, candidate).z()) / f.L1;
                        if (violation < best)
                        {
                            best = violation;
                            phi = candidate;
                        }
                    }
                }
            }
            pose.q[limb.root] = toQuat(f.root_limit.project(fromQuat(localRoot(phi))));
            pose.q[limb.mid] = Quat(Eigen::AngleAxisd(c.theta, f.hinge));
        }
        forwardJoint(table, pose, limb.root, kin);
        forwardJoint(table, pose, limb.mid, kin);
        forwardJoint(table, pose, limb.end, kin);
        if (!use_floor)
            break;
        double lowest = lowestPoint(table, kin, limb.mid, limb.end);
        if (lowest >= 0)
            break;
        if (limb.end == JOINT_L_ANKLE || limb.end == JOINT_R_ANKLE)
            lowest = levelFoot(model, limb, pose, kin);
        if (lowest >= 0)
            break;
        // Through the floor: raise the end-effector by the depth of the lowest point and solve the limb again.
        if (!has_end)
        {
            has_end = true;
            end_target = kin.p[limb.end];
        }
        end_target.z() += -lowest + 1e-9;
    }
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
