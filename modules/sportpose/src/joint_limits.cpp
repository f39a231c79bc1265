// This file is part of sportpose, a module in the style of OpenCV contrib.
// Joint limits: swing-twist cones and hinges, their projection and persistence.
#include "precomp.hpp"

#include "opencv2/sportpose/joint_limits.hpp"
#include "skeleton_internal.hpp"

namespace cv {
namespace sportpose {

using namespace detail;

namespace {

const char* typeName(int type)
{
    switch (type)
    {
    case JointLimit::BALL: return "ball";
    case JointLimit::HINGE: return "hinge";
    default: return "free";
    }
}

// Twist about unit axis d of q (w >= 0 made by the caller), and the rest (the swing): q = swing * twist.
void swingTwist(const Quat& q, const Vec3& d, Quat& swing, Quat& twist)
{
    const double p = q.vec().dot(d);
    const double n = std::sqrt(q.w() * q.w() + p * p);
    // n = 0 only for a swing of exactly pi: the twist is undefined there and any choice is a decomposition.
    twist = n > 1e-12 ? Quat(q.w() / n, p * d.x() / n, p * d.y() / n, p * d.z() / n) : Quat::Identity();
    swing = q * twist.conjugate();
}

double twistAngle(const Quat& twist, const Vec3& d)
{
    return wrapAngle(2.0 * std::atan2(twist.vec().dot(d), twist.w()));
}

// The nearer end of [lo, hi] on the circle for an angle outside it.
double clampAngle(double a, double lo, double hi)
{
    if (a >= lo && a <= hi)
        return a;
    return std::abs(wrapAngle(a - lo)) <= std::abs(wrapAngle(a - hi)) ? lo : hi;
}

double semiAxis(double s, const Vec2d& range)
{
    return s >= 0 ? range[1] : -range[0];
}

Quat canonical(const Vec4d& q)
{
    Quat r = toQuat(q);
    if (r.w() < 0)
        r.coeffs() = -r.coeffs();
    return r;
}

void checkRange(const Vec2d& r, const char* what, bool contains_zero)
{
    if (!std::isfinite(r[0]) || !std::isfinite(r[1]) || r[0] > r[1] || r[0] < -CV_PI || r[1] > CV_PI)
        CV_Error_(Error::StsBadArg, ("joint limit: %s range [%g, %g] must be finite, ordered and within [-pi, pi]",
                                     what, r[0], r[1]));
    if (contains_zero && (r[0] > 0 || r[1] < 0))
        CV_Error_(Error::StsBadArg, ("joint limit: %s range [%g, %g] must contain 0 (the rest direction)", what,
                                     r[0], r[1]));
}

Vec3 unitAxis(const Vec3d& a, const char* what)
{
    const Vec3 v = toVec(a);
    const double n = v.norm();
    if (!std::isfinite(n) || n < 1e-9)
        CV_Error_(Error::StsBadArg, ("joint limit: %s must be a finite non-zero vector", what));
    return v / n;
}

Vec3d readVec3(const FileNode& node, const char* key)
{
    const FileNode n = node[key];
    if (n.empty() || !n.isSeq() || n.size() != 3)
        CV_Error_(Error::StsBadArg, ("joint limit: '%s' must be a sequence of 3 numbers", key));
    return Vec3d((double)n[0], (double)n[1], (double)n[2]);
}

Vec2d readVec2(const FileNode& node, const char* key)
{
    const FileNode n = node[key];
    if (n.empty() || !n.isSeq() || n.size() != 2)
        CV_Error_(Error::StsBadArg, ("joint limit: '%s' must be a sequence of 2 numbers (radians)", key));
    return Vec2d((double)n[0], (double)n[1]);
}

double deg(double d)
{
    return d * CV_PI / 180.0;
}

// A left-side ball joint from its anatomical ranges in degrees.
JointLimit ballDeg(const Vec3d& bone, const Vec3d& e1, double s1_min, double s1_max, double s2_min,
                   double s2_max, double t_min, double t_max)
{
    return JointLimit::ball(bone, e1, Vec2d(deg(s1_min), deg(s1_max)), Vec2d(deg(s2_min), deg(s2_max)),
                            Vec2d(deg(t_min), deg(t_max)));
}

}  // namespace

// -------------------------------------------------------------------------------------------------- JointLimit

JointLimit::JointLimit() : type(FREE), axis(0, 0, 1), swing_axis(1, 0, 0) {}

JointLimit JointLimit::ball(const Vec3d& bone_axis, const Vec3d& swing_axis, const Vec2d& swing1,
                            const Vec2d& swing2, const Vec2d& twist)
{
    const Vec3 d = unitAxis(bone_axis, "the bone axis");
    const Vec3 e1 = unitAxis(swing_axis, "the swing axis");
    if (std::abs(d.dot(e1)) > 1e-9)
        CV_Error(Error::StsBadArg, "joint limit: the swing axis must be perpendicular to the bone axis");
    checkRange(swing1, "swing1", true);
    checkRange(swing2, "swing2", true);
    checkRange(twist, "twist", false);
    JointLimit l;
    l.type = BALL;
    l.axis = fromVec(d);
    l.swing_axis = fromVec(e1);
    l.swing1 = swing1;
    l.swing2 = swing2;
    l.twist = twist;
    return l;
}

JointLimit JointLimit::hinge(const Vec3d& axis, const Vec2d& angle_range)
{
    checkRange(angle_range, "hinge angle", false);
    JointLimit l;
    l.type = HINGE;
    l.axis = fromVec(unitAxis(axis, "the hinge axis"));
    l.twist = angle_range;
    return l;
}

Vec3d JointLimit::decompose(const Vec4d& qv) const
{
    if (type == FREE)
        return Vec3d(0, 0, 0);
    const Quat q = canonical(qv);
    const Vec3 d = toVec(axis).normalized();
    Quat swing, twist_q;
    swingTwist(q, d, swing, twist_q);
    const Vec3 s = logRotation(swing);
    const double t = twistAngle(twist_q, d);
    if (type == HINGE)
        return Vec3d(s.norm(), 0, t);
    const Vec3 e1 = toVec(swing_axis).normalized();
    const Vec3 e2 = d.cross(e1);
    return Vec3d(s.dot(e1), s.dot(e2), t);
}

Vec4d JointLimit::compose(const Vec3d& c) const
{
    const Vec3 d = toVec(axis).normalized();
    if (type == FREE)
        return Vec4d(1, 0, 0, 0);
    const Quat twist_q(Eigen::AngleAxisd(c[2], d));
    if (type == HINGE)
        return fromQuat(twist_q);
    const Vec3 e1 = toVec(swing_axis).normalized();
    const Vec3 e2 = d.cross(e1);
    return fromQuat(expRotation(c[0] * e1 + c[1] * e2) * twist_q);
}

bool JointLimit::isFeasible(const Vec4d& q, double tolerance) const
{
    if (type == FREE)
        return true;
    const Vec3d c = decompose(q);
    if (c[2] < twist[0] - tolerance || c[2] > twist[1] + tolerance)
        return false;
    if (type == HINGE)
        return c[0] <= tolerance;
    double r2 = 0;
    for (int k = 0; k < 2; ++k)
    {
        const double a = semiAxis(c[k], k == 0 ? swing1 : swing2);
        if (a <= 0)
        {
            if (std::abs(c[k]) > tolerance)
                return false;
            continue;
        }
        r2 += (c[k] / a) * (c[k] / a);
    }
    return r2 <= (1 + tolerance) * (1 + tolerance);
}

Vec4d JointLimit::project(const Vec4d& q) const
{
    // Feasible (up to round-off): unchanged, so that projecting twice gives exactly the same rotation.
    if (type == FREE || isFeasible(q, 1e-12))
        return fromQuat(canonical(q));
    Vec3d c = decompose(q);
    c[2] = clampAngle(c[2], twist[0], twist[1]);
    if (type == HINGE)
        return fromQuat(canonical(compose(c)));
    double r2 = 0;
    for (int k = 0; k < 2; ++k)
    {
        const double a = semiAxis(c[k], k == 0 ? swing1 : swing2);
        if (a <= 0)
            c[k] = 0;
        else
            r2 += (c[k] / a) * (c[k] / a);
    }
    if (r2 > 1)
    {
        // Radial scaling onto the cone's boundary: not the closest point, but a projection (idempotent) that
        // keeps the direction of the swing.
        const double s = 1.0 / std::sqrt(r2);
        c[0] *= s;
        c[1] *= s;
    }
    return fromQuat(canonical(compose(c)));
}

JointLimit JointLimit::mirrored() const
{
    // Through the plane X = 0 (M = diag(-1, 1, 1)): a polar vector v -> M v, an axial vector a -> -M a.
    JointLimit m = *this;
    if (type == FREE)
        return m;
    if (type == HINGE)
    {
        m.axis = Vec3d(axis[0], -axis[1], -axis[2]);
        return m;
    }
    m.axis = Vec3d(-axis[0], axis[1], axis[2]);
    m.swing_axis = Vec3d(swing_axis[0], -swing_axis[1], -swing_axis[2]);
    // e2' = d' x e1' = M e2 while the swing's axial vector is -M s: its e2 component changes sign, and so does
    // the twist about d' = M d.
    m.swing2 = Vec2d(-swing2[1], -swing2[0]);
    m.twist = Vec2d(-twist[1], -twist[0]);
    return m;
}

void JointLimit::write(FileStorage& fs) const
{
    fs << "type" << typeName(type);
    if (type == FREE)
        return;
    fs << "axis" << axis;
    if (type == BALL)
        fs << "swing_axis" << swing_axis << "swing1" << swing1 << "swing2" << swing2;
    fs << "twist" << twist;
}

void JointLimit::read(const FileNode& node)
{
    if (!node.isMap())
        CV_Error(Error::StsBadArg, "joint limit: expected a map with 'type'");
    const String t = (String)node["type"];
    if (t == "free")
        *this = JointLimit();
    else if (t == "hinge")
        *this = hinge(readVec3(node, "axis"), readVec2(node, "twist"));
    else if (t == "ball")
        *this = ball(readVec3(node, "axis"), readVec3(node, "swing_axis"), readVec2(node, "swing1"),
                     readVec2(node, "swing2"), readVec2(node, "twist"));
    else
        CV_Error_(Error::StsBadArg, ("joint limit: unknown type '%s' (free, ball or hinge)", t.c_str()));
}

// ------------------------------------------------------------------------------------------------- JointLimits

JointLimits::JointLimits() : joints(JOINT_COUNT)
{
    // Rest frames: X right, Y forwards, Z up. Left side given here, the right side mirrored. Values in degrees;
    // doc/skeleton.md lists them with their sources.
    const Vec3d X(1, 0, 0), Y(0, 1, 0), Z(0, 0, 1), down(0, 0, -1);
    // Spine (White & Panjabi, split over our joints). e1 = X: + is extension; e2 = Y: + bends to the right.
    joints[JOINT_LUMBAR] = ballDeg(Z, X, -55, 20, -25, 25, -10, 10);
    joints[JOINT_THORACIC] = ballDeg(Z, X, -40, 20, -30, 30, -35, 35);
    joints[JOINT_NECK] = ballDeg(Z, X, -45, 45, -45, 45, -30, 30);
    joints[JOINT_HEAD] = ballDeg(Z, X, -20, 25, -8, 8, -45, 45);
    // Left sterno-clavicular joint, bone along -X. e1 = Y: + elevation; e2 = -Z: + protraction; twist + anterior.
    joints[JOINT_L_CLAVICLE] = ballDeg(-X, Y, -10, 45, -20, 20, -35, 10);
    // Left shoulder. e1 = X: + flexion; e2 = -Y: + adduction; twist: + internal rotation.
    joints[JOINT_L_SHOULDER] = ballDeg(down, X, -60, 170, -170, 30, -90, 70);
    // Left elbow: flexion about +X brings the forearm forwards.
    joints[JOINT_L_ELBOW] = JointLimit::hinge(X, Vec2d(0, deg(150)));
    // Left wrist, thumb forwards at rest. e1 = X: + radial deviation; e2 = -Y: + flexion; twist: + pronation.
    joints[JOINT_L_WRIST] = ballDeg(down, X, -30, 20, -70, 80, -80, 80);
    // Left hip. e1 = X: + flexion; e2 = -Y: + adduction; twist: + internal rotation.
    joints[JOINT_L_HIP] = ballDeg(down, X, -30, 120, -45, 30, -45, 45);
    // Left knee: flexion about -X brings the shank backwards.
    joints[JOINT_L_KNEE] = JointLimit::hinge(-X, Vec2d(0, deg(150)));
    // Left ankle, foot along +Y. e1 = X: + dorsiflexion; e2 = -Z: + adduction; twist about +Y: + eversion.
    // Dorsiflexion 40: a player's weight bends the ankle twice as far as the AAOS's unloaded 20 (a crouch, a
    // take-off or a landing with the shank leaning 35-45 degrees over a flat foot; doc/skeleton.md). At 20 the foot of
    // such a shank had to dip its toe through the floor, so the fit stood the shank up and shortened it instead
    // (eval-mocap, CMU 13 jumps: shanks 20 % short, ankles 18 cm off).
    joints[JOINT_L_ANKLE] = ballDeg(Y, X, -50, 40, -10, 20, -35, 15);
    const int left[] = {JOINT_L_CLAVICLE, JOINT_L_SHOULDER, JOINT_L_ELBOW, JOINT_L_WRIST,
                        JOINT_L_HIP, JOINT_L_KNEE, JOINT_L_ANKLE};
    const int right[] = {JOINT_R_CLAVICLE, JOINT_R_SHOULDER, JOINT_R_ELBOW, JOINT_R_WRIST,
                         JOINT_R_HIP, JOINT_R_KNEE, JOINT_R_ANKLE};
    for (int i = 0; i < 7; ++i)
        joints[right[i]] = joints[left[i]].mirrored();
}

JointLimits JointLimits::defaults()
{
    return JointLimits();
}

JointLimit JointLimits::limit(int joint) const
{
    CV_CheckEQ((int)joints.size(), (int)JOINT_COUNT, "JointLimits: one limit per joint");
    CV_CheckGE(joint, 0, "JointLimits::limit: joint index must be >= 0");
    CV_CheckLT(joint, (int)JOINT_COUNT, "JointLimits::limit: joint index out of range");
    return joints[joint];
}

void JointLimits::setLimit(int joint, const JointLimit& l)
{
    CV_CheckEQ((int)joints.size(), (int)JOINT_COUNT, "JointLimits: one limit per joint");
    CV_CheckGE(joint, 0, "JointLimits::setLimit: joint index must be >= 0");
    CV_CheckLT(joint, (int)JOINT_COUNT, "JointLimits::setLimit: joint index out of range");
    joints[joint] = l;
}

BodyPose JointLimits::project(const BodyPose& pose) const
{
    CV_CheckEQ((int)joints.size(), (int)JOINT_COUNT, "JointLimits: one limit per joint");
    BodyPose out = fromPoseQ(toPoseQ(pose));
    for (int j = 1; j < JOINT_COUNT; ++j)
        out.rotations[j] = joints[j].project(out.rotations[j]);
    return out;
}

bool JointLimits::isFeasible(const BodyPose& pose, double tolerance) const
{
    CV_CheckEQ((int)joints.size(), (int)JOINT_COUNT, "JointLimits: one limit per joint");
    for (int j = 1; j < JOINT_COUNT; ++j)
        if (!joints[j].isFeasible(pose.rotation(j), tolerance))
            return false;
    return true;
}

void JointLimits::write(FileStorage& fs) const
{
    CV_CheckEQ((int)joints.size(), (int)JOINT_COUNT, "JointLimits: one limit per joint");
    for (int j = 0; j < JOINT_COUNT; ++j)
    {
        fs << jointName(j) << "{";
        joints[j].write(fs);
        fs << "}";
    }
}

void JointLimits::read(const FileNode& node)
{
    if (!node.isMap())
        CV_Error(Error::StsBadArg, "joint limits: expected a map from joint name to limit");
    JointLimits limits;
    for (FileNodeIterator it = node.begin(); it != node.end(); ++it)
    {
        const FileNode n = *it;
        const int j = jointIndex(n.name());
        if (j < 0)
            CV_Error_(Error::StsBadArg, ("joint limits: unknown joint '%s'", n.name().c_str()));
        limits.joints[j].read(n);
    }
    *this = limits;
}

void write(FileStorage& fs, const String& name, const JointLimits& limits)
{
    fs << name << "{";
    limits.write(fs);
    fs << "}";
}

void read(const FileNode& node, JointLimits& limits, const JointLimits& default_value)
{
    if (node.empty())
        limits = default_value;
    else
        limits.read(node);
}

}  // namespace sportpose
}  // namespace cv
