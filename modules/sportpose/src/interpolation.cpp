// This file is part of sportpose, a module in the style of OpenCV contrib.
// Interpolation between key-frames: SLERP, squad, non-uniform Catmull-Rom, cameras and body poses (paper section 2).
#include "precomp.hpp"

#include "opencv2/sportpose/interpolation.hpp"

namespace cv {
namespace sportpose {

namespace {

// Quaternions are [w, x, y, z] as Vec4d, as everywhere in the module.

Vec4d unitQuaternion(const Vec4d& q, const char* function, const char* name)
{
    const double n = norm(q);
    if (!std::isfinite(n) || !(n > 0))
        CV_Error_(Error::StsBadArg, ("%s: the quaternion %s is zero or not finite", function, name));
    return q * (1.0 / n);
}

void checkParameter(double t, const char* function)
{
    if (!(t >= 0.0 && t <= 1.0))  // also rejects NaN
        CV_Error_(Error::StsOutOfRange, ("%s: the parameter t = %g is outside [0, 1]", function, t));
}

void checkFinite(const Vec3d& v, const char* function, const char* name)
{
    if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2]))
        CV_Error_(Error::StsBadArg, ("%s: %s is not finite", function, name));
}

Vec4d multiply(const Vec4d& a, const Vec4d& b)
{
    return Vec4d(a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
                 a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
                 a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
                 a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]);
}

Vec4d conjugate(const Vec4d& q)
{
    return Vec4d(q[0], -q[1], -q[2], -q[3]);
}

//! @p q moved to the hemisphere of @p reference (the same rotation).
Vec4d sameHemisphere(const Vec4d& q, const Vec4d& reference)
{
    return q.dot(reference) < 0 ? -q : q;
}

//! log of a unit quaternion: half the rotation vector (the pure quaternion's vector part).
Vec3d logUnit(const Vec4d& q)
{
    const Vec3d v(q[1], q[2], q[3]);
    const double s = norm(v);
    if (s < 1e-12)
        return v * (1.0 / std::max(q[0], 1e-300));  // atan2(s, w) / s -> 1 / w
    return v * (std::atan2(s, q[0]) / s);
}

//! exp of a pure quaternion (0, v): a unit quaternion.
Vec4d expPure(const Vec3d& v)
{
    const double a = norm(v);
    if (a < 1e-12)
        return Vec4d(1.0, v[0], v[1], v[2]) * (1.0 / std::sqrt(1.0 + a * a));
    const double s = std::sin(a) / a;
    return Vec4d(std::cos(a), s * v[0], s * v[1], s * v[2]);
}

//! slerp of two unit quaternions, without checks (t already in [0, 1]).
Vec4d slerpUnit(const Vec4d& q0, Vec4d q1, double t)
{
    q1 = sameHemisphere(q1, q0);
    // The angle between the two unit 4-vectors from atan2 of the chord lengths: accurate for every angle, unlike
    // acos(dot), which loses half the digits near 0.
    const double phi = 2.0 * std::atan2(norm(q0 - q1), norm(q0 + q1));
    const double s = std::sin(phi);
    Vec4d r;
    if (s < 1e-9)
        r = q0 * (1.0 - t) + q1 * t;  // nearly equal: the chord is the arc to within 1e-18
    else
        r = q0 * (std::sin((1.0 - t) * phi) / s) + q1 * (std::sin(t * phi) / s);
    return r * (1.0 / norm(r));
}

void checkCamera(const PinholeCamera& c, const char* name)
{
    const double v[4] = {c.fx, c.fy, c.cx, c.cy};
    for (double x : v)
        if (!std::isfinite(x))
            CV_Error_(Error::StsBadArg, ("interpolateCamera: the intrinsics of camera %s are not finite", name));
    if (!(c.fx > 0 && c.fy > 0))
        CV_Error_(Error::StsBadArg, ("interpolateCamera: the focal lengths of camera %s must be > 0", name));
    checkFinite(c.rvec, "interpolateCamera", name[0] == 'a' ? "a.rvec" : "b.rvec");
    checkFinite(c.tvec, "interpolateCamera", name[0] == 'a' ? "a.tvec" : "b.tvec");
}

}  // namespace

Vec4d quaternionFromRvec(const Vec3d& r)
{
    const double a = norm(r);
    if (!std::isfinite(a))
        CV_Error(Error::StsBadArg, "quaternionFromRvec: the rotation vector is not finite");
    if (a < 1e-12)
        return Vec4d(1.0, 0.5 * r[0], 0.5 * r[1], 0.5 * r[2]) * (1.0 / std::sqrt(1.0 + 0.25 * a * a));
    const double s = std::sin(0.5 * a) / a;
    return Vec4d(std::cos(0.5 * a), s * r[0], s * r[1], s * r[2]);
}

Vec3d rvecFromQuaternion(const Vec4d& q_in)
{
    Vec4d q = unitQuaternion(q_in, "rvecFromQuaternion", "q");
    if (q[0] < 0)
        q = -q;  // angle in [0, pi]
    return 2.0 * logUnit(q);
}

double rotationAngle(const Vec4d& q0, const Vec4d& q1)
{
    const Vec4d a = unitQuaternion(q0, "rotationAngle", "q0");
    const Vec4d b = sameHemisphere(unitQuaternion(q1, "rotationAngle", "q1"), a);
    // Rotation angle = 2 * (angle between the unit 4-vectors), computed stably.
    return 4.0 * std::atan2(norm(a - b), norm(a + b));
}

Vec4d slerp(const Vec4d& q0, const Vec4d& q1, double t)
{
    checkParameter(t, "slerp");
    return slerpUnit(unitQuaternion(q0, "slerp", "q0"), unitQuaternion(q1, "slerp", "q1"), t);
}

void squadControlPoints(const Vec4d& q_prev, const Vec4d& q, const Vec4d& q_next, double dt_prev,
                        double dt_next, Vec4d& incoming, Vec4d& outgoing)
{
    if (!(dt_prev > 0 && dt_next > 0) || !std::isfinite(dt_prev) || !std::isfinite(dt_next))
        CV_Error_(Error::StsBadArg, ("squadControlPoints: the segment durations (%g, %g) must be finite and > 0",
                                     dt_prev, dt_next));
    const Vec4d qc = unitQuaternion(q, "squadControlPoints", "q");
    const Vec4d qp = sameHemisphere(unitQuaternion(q_prev, "squadControlPoints", "q_prev"), qc);
    const Vec4d qn = sameHemisphere(unitQuaternion(q_next, "squadControlPoints", "q_next"), qc);
    const Vec4d q_inv = conjugate(qc);
    // Log-space offsets to the neighbours, in the frame of q.
    const Vec3d l_prev = logUnit(multiply(q_inv, qp));
    const Vec3d l_next = logUnit(multiply(q_inv, qn));
    // Velocity at q (log units per time unit): the parabola-derivative blend of the two one-sided velocities,
    // exactly as the Catmull-Rom tangent.
    const Vec3d w = ((-l_prev) * (dt_next / dt_prev) + l_next * (dt_prev / dt_next)) * (1.0 / (dt_prev + dt_next));
    // squad's derivative at its start is log(q0^-1 q1) + 2 log(q0^-1 a0) per unit of its parameter, and at its end
    // -(log(q1^-1 q0) + 2 log(q1^-1 a1)); the parameter runs dt times faster than time, so solve for the points.
    outgoing = multiply(qc, expPure((w * dt_next - l_next) * 0.5));
    incoming = multiply(qc, expPure((w * dt_prev + l_prev) * -0.5));
}

Vec4d squadControlPoint(const Vec4d& q_prev, const Vec4d& q, const Vec4d& q_next)
{
    const Vec4d qc = unitQuaternion(q, "squadControlPoint", "q");
    const Vec4d qp = sameHemisphere(unitQuaternion(q_prev, "squadControlPoint", "q_prev"), qc);
    const Vec4d qn = sameHemisphere(unitQuaternion(q_next, "squadControlPoint", "q_next"), qc);
    const Vec4d q_inv = conjugate(qc);
    const Vec3d l = logUnit(multiply(q_inv, qn)) + logUnit(multiply(q_inv, qp));
    return multiply(qc, expPure(l * -0.25));
}

Vec4d squad(const Vec4d& q0, const Vec4d& q1, const Vec4d& a0, const Vec4d& a1, double t)
{
    checkParameter(t, "squad");
    const Vec4d k0 = unitQuaternion(q0, "squad", "q0");
    const Vec4d k1 = unitQuaternion(q1, "squad", "q1");
    const Vec4d c0 = unitQuaternion(a0, "squad", "a0");
    const Vec4d c1 = unitQuaternion(a1, "squad", "a1");
    return slerpUnit(slerpUnit(k0, k1, t), slerpUnit(c0, c1, t), 2.0 * t * (1.0 - t));
}

Vec3d catmullRom(const Vec3d& p0, const Vec3d& p1, const Vec3d& p2, const Vec3d& p3, double t0, double t1,
                 double t2, double t3, double t)
{
    const double times[5] = {t0, t1, t2, t3, t};
    for (double x : times)
        if (!std::isfinite(x))
            CV_Error(Error::StsBadArg, "catmullRom: a key time or the evaluation time is not finite");
    if (!(t0 <= t1 && t1 < t2 && t2 <= t3))
        CV_Error_(Error::StsBadArg, ("catmullRom: the key times must satisfy t0 <= t1 < t2 <= t3 (got %g, %g, %g, %g)",
                                     t0, t1, t2, t3));
    if (!(t >= t1 && t <= t2))
        CV_Error_(Error::StsOutOfRange, ("catmullRom: the time %g is outside the segment [%g, %g]", t, t1, t2));
    checkFinite(p1, "catmullRom", "p1");
    checkFinite(p2, "catmullRom", "p2");
    const double h = t2 - t1;
    const Vec3d chord = (p2 - p1) * (1.0 / h);
    // Tangent at a key: derivative of the parabola through it and its two neighbours, which is the blend of the
    // two one-sided slopes weighted by the length of the other interval; the chord slope without a neighbour.
    Vec3d m1 = chord, m2 = chord;
    if (t0 < t1)
    {
        checkFinite(p0, "catmullRom", "p0");
        const Vec3d s01 = (p1 - p0) * (1.0 / (t1 - t0));
        m1 = (s01 * h + chord * (t1 - t0)) * (1.0 / (t2 - t0));
    }
    if (t3 > t2)
    {
        checkFinite(p3, "catmullRom", "p3");
        const Vec3d s23 = (p3 - p2) * (1.0 / (t3 - t2));
        m2 = (chord * (t3 - t2) + s23 * h) * (1.0 / (t3 - t1));
    }
    const double s = (t - t1) / h, s2 = s * s, s3 = s2 * s;
    const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
    return p1 * h00 + m1 * (h10 * h) + p2 * h01 + m2 * (h11 * h);
}

PinholeCamera interpolateCamera(const PinholeCamera& a, const PinholeCamera& b, double t)
{
    checkParameter(t, "interpolateCamera");
    checkCamera(a, "a");
    checkCamera(b, "b");
    PinholeCamera c;
    c.fx = (1 - t) * a.fx + t * b.fx;
    c.fy = (1 - t) * a.fy + t * b.fy;
    c.cx = (1 - t) * a.cx + t * b.cx;
    c.cy = (1 - t) * a.cy + t * b.cy;
    const Vec3d world_centre = a.position() * (1 - t) + b.position() * t;
    c.rvec = rvecFromQuaternion(slerpUnit(quaternionFromRvec(a.rvec), quaternionFromRvec(b.rvec), t));
    // x_cam = R X + t vanishes at the centre: t = -R C.
    c.tvec = -(c.R() * world_centre);
    return c;
}

BodyPose interpolatePose(const BodyPose& a, const BodyPose& b, double t)
{
    checkParameter(t, "interpolatePose");
    checkFinite(a.root_position, "interpolatePose", "a.root_position");
    checkFinite(b.root_position, "interpolatePose", "b.root_position");
    if (!a.rotations.empty() && a.rotations.size() != (size_t)JOINT_COUNT)
        CV_Error_(Error::StsBadArg, ("interpolatePose: pose a holds %d rotations, expected %d or none",
                                     (int)a.rotations.size(), (int)JOINT_COUNT));
    if (!b.rotations.empty() && b.rotations.size() != (size_t)JOINT_COUNT)
        CV_Error_(Error::StsBadArg, ("interpolatePose: pose b holds %d rotations, expected %d or none",
                                     (int)b.rotations.size(), (int)JOINT_COUNT));
    BodyPose r;
    r.root_position = a.root_position * (1 - t) + b.root_position * t;
    r.rotations.assign(JOINT_COUNT, Vec4d(1, 0, 0, 0));
    for (int j = 0; j < JOINT_COUNT; ++j)
    {
        const Vec4d qa = a.rotation(j), qb = b.rotation(j);
        const double na = norm(qa), nb = norm(qb);
        if (!std::isfinite(na) || !(na > 0) || !std::isfinite(nb) || !(nb > 0))
            CV_Error_(Error::StsBadArg, ("interpolatePose: the rotation of joint '%s' is zero or not finite in pose %s",
                                         jointName(j).c_str(), (!std::isfinite(na) || !(na > 0)) ? "a" : "b"));
        r.rotations[j] = slerpUnit(qa * (1.0 / na), qb * (1.0 / nb), t);
    }
    return r;
}

}  // namespace sportpose
}  // namespace cv
