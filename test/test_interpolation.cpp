// This file is part of sportpose. Property tests of the key-frame interpolation pieces (SLERP, squad,
// non-uniform Catmull-Rom, cameras, body poses).
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/sportpose.hpp>
#include <opencv2/sportpose/interpolation.hpp>

#include <cmath>
#include <random>

using namespace cv;
using namespace cv::sportpose;

namespace {

Vec4d mul(const Vec4d& a, const Vec4d& b)
{
    return Vec4d(a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
                 a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
                 a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
                 a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]);
}

Vec4d conj(const Vec4d& q)
{
    return Vec4d(q[0], -q[1], -q[2], -q[3]);
}

Vec4d axisAngle(Vec3d axis, double angle)
{
    axis *= 1.0 / norm(axis);
    const double s = std::sin(0.5 * angle);
    return Vec4d(std::cos(0.5 * angle), s * axis[0], s * axis[1], s * axis[2]);
}

//! Rotation vector of a unit quaternion (angle in [0, pi]).
Vec3d rotationVector(Vec4d q)
{
    if (q[0] < 0)
        q = -q;
    const Vec3d v(q[1], q[2], q[3]);
    const double s = norm(v);
    if (s < 1e-15)
        return 2.0 * v;
    return v * (2.0 * std::atan2(s, q[0]) / s);
}

Vec4d randomQuaternion(RNG& rng)
{
    Vec4d q(rng.gaussian(1), rng.gaussian(1), rng.gaussian(1), rng.gaussian(1));
    return q * (1.0 / norm(q));
}

//! Same rotation: q1 = +-q0.
void expectSameRotation(const Vec4d& a, const Vec4d& b, double tol)
{
    EXPECT_LT(std::min(norm(a - b), norm(a + b)), tol) << a << " vs " << b;
}

//! Body-frame angular velocity of a curve at a point, one-sided finite difference: from q(s - h) to q(s) or
//! from q(s) to q(s + h), per unit of the curve's parameter.
Vec3d velocity(const Vec4d& from, const Vec4d& to, double h)
{
    return rotationVector(mul(conj(from), to)) * (1.0 / h);
}

PinholeCamera broadcastCamera(double pan)
{
    PinholeCamera c;
    c.fx = c.fy = 2100;
    c.cx = 960;
    c.cy = 540;
    // Looking down the field from the stand: base orientation plus a pan about the world vertical.
    Matx33d base;
    Rodrigues(Vec3d(1.9, 0.1, -0.2), base);
    Matx33d panR;
    Rodrigues(Vec3d(0, 0, pan), panR);
    Rodrigues(base * panR, c.rvec);
    c.tvec = Vec3d(-3.0, 1.2, 25.0);
    return c;
}

}  // namespace

TEST(Sportpose_Interpolation, slerpHitsItsEndpointsAndStaysUnit)
{
    RNG rng(11);
    for (int k = 0; k < 50; ++k)
    {
        const Vec4d q0 = randomQuaternion(rng), q1 = randomQuaternion(rng);
        EXPECT_LT(norm(slerp(q0, q1, 0.0) - q0), 1e-15);
        expectSameRotation(slerp(q0, q1, 1.0), q1, 1e-14);
        for (double t = 0.0; t <= 1.0; t += 0.125)
            EXPECT_NEAR(norm(slerp(q0, q1, t)), 1.0, 1e-14);
        // Non-unit inputs are normalised first.
        EXPECT_LT(norm(slerp(3.0 * q0, 0.5 * q1, 0.0) - q0), 1e-15);
    }
}

TEST(Sportpose_Interpolation, slerpTurnsAtConstantAngularSpeed)
{
    RNG rng(12);
    for (int k = 0; k < 50; ++k)
    {
        const Vec4d q0 = randomQuaternion(rng), q1 = randomQuaternion(rng);
        const double total = rotationAngle(q0, q1);
        ASSERT_LE(total, CV_PI + 1e-12);
        for (double t = 0.0; t <= 1.0; t += 0.1)
        {
            const Vec4d q = slerp(q0, q1, t);
            EXPECT_NEAR(rotationAngle(q0, q), t * total, 1e-12);
            EXPECT_NEAR(rotationAngle(q, q1), (1.0 - t) * total, 1e-12);
        }
    }
}

TEST(Sportpose_Interpolation, slerpTakesTheShortArcWhateverTheSign)
{
    const Vec4d q0(1, 0, 0, 0);
    // 300 degrees about +Z is -60 degrees: the short way is 30 degrees clockwise at the midpoint, not 150.
    const Vec4d q1 = axisAngle(Vec3d(0, 0, 1), 300.0 * CV_PI / 180.0);
    ASSERT_LT(q0.dot(q1), 0.0);
    const Vec4d mid = slerp(q0, q1, 0.5);
    expectSameRotation(mid, axisAngle(Vec3d(0, 0, 1), -30.0 * CV_PI / 180.0), 1e-14);
    EXPECT_NEAR(rotationAngle(q0, q1), 60.0 * CV_PI / 180.0, 1e-12);

    RNG rng(13);
    for (int k = 0; k < 20; ++k)
    {
        const Vec4d a = randomQuaternion(rng), b = randomQuaternion(rng);
        for (double t = 0.0; t <= 1.0; t += 0.25)
        {
            expectSameRotation(slerp(a, b, t), slerp(a, -b, t), 1e-14);
            expectSameRotation(slerp(a, b, t), slerp(-a, b, t), 1e-14);
        }
    }
}

TEST(Sportpose_Interpolation, slerpOfNearlyEqualRotationsIsFinite)
{
    RNG rng(14);
    const Vec4d q0 = randomQuaternion(rng);
    for (double eps : {0.0, 1e-17, 1e-13, 1e-9, 1e-6})
    {
        Vec4d q1 = q0 + Vec4d(eps, -eps, 0.5 * eps, 0);
        q1 *= 1.0 / norm(q1);
        for (double t = 0.0; t <= 1.0; t += 0.25)
        {
            const Vec4d q = slerp(q0, q1, t);
            for (int i = 0; i < 4; ++i)
                ASSERT_TRUE(std::isfinite(q[i]));
            EXPECT_NEAR(norm(q), 1.0, 1e-15);
            EXPECT_LE(rotationAngle(q0, q), rotationAngle(q0, q1) + 1e-15);
        }
        // Also the antipodal copy (q1 ~ -q0 is the same rotation).
        const Vec4d q = slerp(q0, -q1, 0.5);
        EXPECT_LT(rotationAngle(q0, q), 1e-5);
    }
}

TEST(Sportpose_Interpolation, rejectsBadQuaternionsAndParameters)
{
    const Vec4d q(1, 0, 0, 0), nan(std::numeric_limits<double>::quiet_NaN(), 0, 0, 0);
    EXPECT_THROW(slerp(Vec4d(0, 0, 0, 0), q, 0.5), cv::Exception);
    EXPECT_THROW(slerp(q, nan, 0.5), cv::Exception);
    EXPECT_THROW(slerp(q, Vec4d(std::numeric_limits<double>::infinity(), 0, 0, 0), 0.5), cv::Exception);
    EXPECT_THROW(slerp(q, q, -0.01), cv::Exception);
    EXPECT_THROW(slerp(q, q, 1.01), cv::Exception);
    EXPECT_THROW(slerp(q, q, std::numeric_limits<double>::quiet_NaN()), cv::Exception);
    EXPECT_THROW(squad(q, q, q, Vec4d(0, 0, 0, 0), 0.5), cv::Exception);
    EXPECT_THROW(squad(q, q, q, q, 2.0), cv::Exception);
    EXPECT_THROW(squadControlPoint(q, nan, q), cv::Exception);
    Vec4d in, out;
    EXPECT_THROW(squadControlPoints(q, q, q, 0.0, 1.0, in, out), cv::Exception);
    EXPECT_THROW(rotationAngle(q, Vec4d(0, 0, 0, 0)), cv::Exception);
}

TEST(Sportpose_Interpolation, squadPassesThroughTheKeys)
{
    RNG rng(21);
    std::vector<Vec4d> keys;
    for (int k = 0; k < 5; ++k)
        keys.push_back(randomQuaternion(rng));
    for (int i = 1; i + 2 < (int)keys.size(); ++i)
    {
        const Vec4d a0 = squadControlPoint(keys[i - 1], keys[i], keys[i + 1]);
        const Vec4d a1 = squadControlPoint(keys[i], keys[i + 1], keys[i + 2]);
        expectSameRotation(squad(keys[i], keys[i + 1], a0, a1, 0.0), keys[i], 1e-14);
        expectSameRotation(squad(keys[i], keys[i + 1], a0, a1, 1.0), keys[i + 1], 1e-14);
        EXPECT_NEAR(norm(squad(keys[i], keys[i + 1], a0, a1, 0.37)), 1.0, 1e-14);
    }
}

TEST(Sportpose_Interpolation, squadIsC1AtAKeyWhereSlerpIsNot)
{
    // Three key rotations turning about different axes: a kink for piecewise SLERP.
    const Vec4d q0(1, 0, 0, 0);
    const Vec4d q1 = axisAngle(Vec3d(0, 0, 1), 0.8);
    const Vec4d q2 = mul(q1, axisAngle(Vec3d(1, 0, 0), 0.6));
    const Vec4d q3 = mul(q2, axisAngle(Vec3d(0, 1, 1), 0.4));
    const Vec4d a0 = squadControlPoint(q0, q0, q1);
    const Vec4d a1 = squadControlPoint(q0, q1, q2);
    const Vec4d a2 = squadControlPoint(q1, q2, q3);
    const double h = 1e-6;
    // Before the key (end of segment q0 -> q1) and after it (start of q1 -> q2), per unit of segment parameter.
    const Vec3d w_before = velocity(squad(q0, q1, a0, a1, 1.0 - h), squad(q0, q1, a0, a1, 1.0), h);
    const Vec3d w_after = velocity(squad(q1, q2, a1, a2, 0.0), squad(q1, q2, a1, a2, h), h);
    EXPECT_LT(norm(w_before - w_after), 1e-4 * norm(w_after)) << w_before << " vs " << w_after;

    // The same check on plain SLERP fails: the test can tell a kink.
    const Vec3d s_before = velocity(slerp(q0, q1, 1.0 - h), slerp(q0, q1, 1.0), h);
    const Vec3d s_after = velocity(slerp(q1, q2, 0.0), slerp(q1, q2, h), h);
    EXPECT_GT(norm(s_before - s_after), 0.5);
}

TEST(Sportpose_Interpolation, squadControlPointsAreC1InTimeOnUnevenKeys)
{
    const Vec4d q0 = axisAngle(Vec3d(1, 2, 0), 0.3);
    const Vec4d q1 = mul(q0, axisAngle(Vec3d(0, 0, 1), 0.9));
    const Vec4d q2 = mul(q1, axisAngle(Vec3d(1, 0, 0), 0.5));
    const double dt_prev = 0.4, dt_next = 1.6;  // seconds: the segment after the key is four times longer
    Vec4d in1, out1, in0, out0, in2, out2;
    squadControlPoints(q0, q1, q2, dt_prev, dt_next, in1, out1);
    squadControlPoints(q0, q0, q1, 1.0, dt_prev, in0, out0);  // first key: no previous neighbour
    squadControlPoints(q1, q2, q2, dt_next, 1.0, in2, out2);  // last key: no next neighbour
    const double h = 1e-6;
    // Per second: divide the per-parameter velocity by the segment duration.
    const Vec3d w_before =
        velocity(squad(q0, q1, out0, in1, 1.0 - h), squad(q0, q1, out0, in1, 1.0), h) * (1.0 / dt_prev);
    const Vec3d w_after = velocity(squad(q1, q2, out1, in2, 0.0), squad(q1, q2, out1, in2, h), h) * (1.0 / dt_next);
    EXPECT_LT(norm(w_before - w_after), 1e-4 * norm(w_after)) << w_before << " vs " << w_after;
    expectSameRotation(squad(q0, q1, out0, in1, 1.0), q1, 1e-14);
    expectSameRotation(squad(q1, q2, out1, in2, 0.0), q1, 1e-14);

    // Even spacing gives Shoemake's single control point on both sides.
    Vec4d in_even, out_even;
    squadControlPoints(q0, q1, q2, 0.7, 0.7, in_even, out_even);
    expectSameRotation(in_even, squadControlPoint(q0, q1, q2), 1e-14);
    expectSameRotation(out_even, squadControlPoint(q0, q1, q2), 1e-14);
}

TEST(Sportpose_Interpolation, catmullRomPassesThroughTheKeysAndReproducesParabolas)
{
    const double t[4] = {0.0, 0.5, 2.0, 2.3};
    // A parabola in time: the non-uniform tangents are its exact derivatives, so the cubic is the parabola.
    auto parabola = [](double s) { return Vec3d(1.0 + 2.0 * s - 0.7 * s * s, -3.0 * s * s, 0.5 + s); };
    Vec3d p[4];
    for (int i = 0; i < 4; ++i)
        p[i] = parabola(t[i]);
    EXPECT_LT(norm(catmullRom(p[0], p[1], p[2], p[3], t[0], t[1], t[2], t[3], t[1]) - p[1]), 1e-15);
    EXPECT_LT(norm(catmullRom(p[0], p[1], p[2], p[3], t[0], t[1], t[2], t[3], t[2]) - p[2]), 1e-14);
    for (double s = t[1]; s <= t[2]; s += 0.1)
        EXPECT_LT(norm(catmullRom(p[0], p[1], p[2], p[3], t[0], t[1], t[2], t[3], s) - parabola(s)), 1e-12) << s;
    // Without neighbours: the straight segment.
    const Vec3d mid = catmullRom(Vec3d(9, 9, 9), p[1], p[2], Vec3d(-9, 0, 9), t[1], t[1], t[2], t[2], 1.25);
    EXPECT_LT(norm(mid - 0.5 * (p[1] + p[2])), 1e-14);
}

TEST(Sportpose_Interpolation, catmullRomIsC1OnUnevenKeyTimes)
{
    RNG rng(31);
    const double t[5] = {0.0, 0.5, 2.0, 2.3, 4.0};
    Vec3d p[5];
    for (int i = 0; i < 5; ++i)
        p[i] = Vec3d(rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0), rng.uniform(0.0, 2.0));
    const double h = 1e-6;
    for (int key = 1; key <= 3; ++key)
    {
        // Segment ending at the key and segment starting at it (a missing neighbour repeats the end time).
        const int a = key - 1, c = key + 1;
        const double ta0 = a > 0 ? t[a - 1] : t[a];
        const Vec3d pa0 = a > 0 ? p[a - 1] : p[a];
        const double tc1 = c < 4 ? t[c + 1] : t[c];
        const Vec3d pc1 = c < 4 ? p[c + 1] : p[c];
        const Vec3d before = (catmullRom(pa0, p[a], p[key], p[c], ta0, t[a], t[key], t[c], t[key]) -
                              catmullRom(pa0, p[a], p[key], p[c], ta0, t[a], t[key], t[c], t[key] - h)) * (1.0 / h);
        const Vec3d after = (catmullRom(p[a], p[key], p[c], pc1, t[a], t[key], t[c], tc1, t[key] + h) -
                             catmullRom(p[a], p[key], p[c], pc1, t[a], t[key], t[c], tc1, t[key])) * (1.0 / h);
        EXPECT_LT(norm(before - after), 1e-4 * (1.0 + norm(after))) << "key " << key << ": " << before << " vs "
                                                                     << after;
    }
    EXPECT_THROW(catmullRom(p[0], p[1], p[2], p[3], 0, 1, 2, 3, 2.5), cv::Exception);
    EXPECT_THROW(catmullRom(p[0], p[1], p[2], p[3], 0, 2, 2, 3, 2.0), cv::Exception);
    EXPECT_THROW(catmullRom(p[0], p[1], p[2], p[3], 1.5, 1, 2, 3, 1.5), cv::Exception);
    EXPECT_THROW(catmullRom(p[0], Vec3d(0, std::nan(""), 0), p[2], p[3], 0, 1, 2, 3, 1.5), cv::Exception);
}

TEST(Sportpose_Interpolation, cameraCentreStaysOnTheSegmentAndTheRotationARotation)
{
    const PinholeCamera a = broadcastCamera(0.0);
    PinholeCamera b = broadcastCamera(0.6);
    b.fx = b.fy = 3000;
    b.cx = 955;
    b.tvec = Vec3d(4.0, -0.5, 31.0);
    const Vec3d ca = a.position(), cb = b.position();
    const Matx33d Ra = a.R(), Rb = b.R();
    Vec3d r_ab;
    Rodrigues(Rb * Ra.t(), r_ab);
    const double turn = norm(r_ab);
    ASSERT_GT(turn, 0.3);
    for (double t = 0.0; t <= 1.0; t += 0.125)
    {
        const PinholeCamera c = interpolateCamera(a, b, t);
        EXPECT_LT(norm(c.position() - (ca * (1 - t) + cb * t)), 1e-9) << t;
        const Matx33d R = c.R();
        EXPECT_LT(norm(Mat(R * R.t() - Matx33d::eye()), NORM_INF), 1e-12);
        EXPECT_NEAR(determinant(R), 1.0, 1e-12);
        EXPECT_NEAR(c.fx, 2100 + t * 900, 1e-9);
        EXPECT_NEAR(c.cx, 960 - t * 5, 1e-9);
        // Constant angular speed of the orientation.
        Vec3d r;
        Rodrigues(R * Ra.t(), r);
        EXPECT_NEAR(norm(r), t * turn, 1e-9);
    }
    // Endpoints: the same cameras (same image of a field point).
    const Vec3d X(10, 5, 1.8);
    const Point2d ua = interpolateCamera(a, b, 0.0).project(X), ub = interpolateCamera(a, b, 1.0).project(X);
    EXPECT_LT(norm(ua - a.project(X)), 1e-8);
    EXPECT_LT(norm(ub - b.project(X)), 1e-8);

    PinholeCamera bad = a;
    bad.fx = 0;
    EXPECT_THROW(interpolateCamera(bad, b, 0.5), cv::Exception);
    bad = a;
    bad.tvec[1] = std::numeric_limits<double>::infinity();
    EXPECT_THROW(interpolateCamera(a, bad, 0.5), cv::Exception);
    EXPECT_THROW(interpolateCamera(a, b, 1.5), cv::Exception);
}

TEST(Sportpose_Interpolation, poseEndpointsAreTheInputs)
{
    RNG rng(41);
    const BodyDimensions body(1.8);
    BodyPose a = BodyPose::rest(body), b = BodyPose::rest(body);
    a.root_position = Vec3d(1.0, 2.0, 0.95);
    b.root_position = Vec3d(3.0, -1.0, 1.0);
    for (int j = 0; j < JOINT_COUNT; ++j)
    {
        a.setRotation(j, axisAngle(Vec3d(rng.gaussian(1), rng.gaussian(1), rng.gaussian(1)), rng.uniform(0.0, 1.0)));
        b.setRotation(j, axisAngle(Vec3d(rng.gaussian(1), rng.gaussian(1), rng.gaussian(1)), rng.uniform(0.0, 1.0)));
    }
    b.rotations[JOINT_L_KNEE] *= -1.0;  // the sign of a stored quaternion must not matter
    const BodyKinematics fa = forwardKinematics(body, a), fb = forwardKinematics(body, b);
    const BodyKinematics f0 = forwardKinematics(body, interpolatePose(a, b, 0.0));
    const BodyKinematics f1 = forwardKinematics(body, interpolatePose(a, b, 1.0));
    for (int j = 0; j < JOINT_COUNT; ++j)
    {
        EXPECT_LT(norm(f0.positions[j] - fa.positions[j]), 1e-12) << jointName(j);
        EXPECT_LT(norm(f1.positions[j] - fb.positions[j]), 1e-12) << jointName(j);
    }
    const BodyPose mid = interpolatePose(a, b, 0.5);
    ASSERT_EQ((int)mid.rotations.size(), (int)JOINT_COUNT);
    EXPECT_LT(norm(mid.root_position - Vec3d(2.0, 0.5, 0.975)), 1e-15);
    for (int j = 0; j < JOINT_COUNT; ++j)
    {
        // Every joint halfway along its own short arc.
        EXPECT_NEAR(rotationAngle(a.rotation(j), mid.rotation(j)), 0.5 * rotationAngle(a.rotation(j), b.rotation(j)),
                    1e-12) << jointName(j);
        EXPECT_NEAR(norm(mid.rotation(j)), 1.0, 1e-14);
    }
    // An empty rotation list is the rest pose.
    BodyPose rest = BodyPose::rest(body);
    rest.rotations.clear();
    const BodyPose half = interpolatePose(rest, b, 0.5);
    EXPECT_NEAR(rotationAngle(Vec4d(1, 0, 0, 0), half.rotation(JOINT_R_HIP)),
                0.5 * rotationAngle(Vec4d(1, 0, 0, 0), b.rotation(JOINT_R_HIP)), 1e-12);

    BodyPose bad = a;
    bad.rotations[JOINT_R_ELBOW] = Vec4d(0, 0, 0, 0);
    EXPECT_THROW(interpolatePose(a, bad, 0.5), cv::Exception);
    bad = a;
    bad.rotations.resize(3);
    EXPECT_THROW(interpolatePose(bad, a, 0.5), cv::Exception);
    EXPECT_THROW(interpolatePose(a, b, -0.5), cv::Exception);
}

TEST(Sportpose_Interpolation, rvecQuaternionRoundTripAgreesWithRodrigues)
{
    std::mt19937 rng(77);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int trial = 0; trial < 200; ++trial)
    {
        const cv::Vec3d axis = cv::normalize(cv::Vec3d(u(rng), u(rng), u(rng)) + cv::Vec3d(1e-6, 0, 0));
        const double angle = trial == 0 ? 0.0 : (trial == 1 ? 1e-14 : CV_PI * 0.999 * (u(rng) + 1) / 2);
        const cv::Vec3d r = axis * angle;
        const cv::Vec4d q = quaternionFromRvec(r);
        EXPECT_NEAR(cv::norm(q), 1.0, 1e-12);
        EXPECT_LT(cv::norm(rvecFromQuaternion(q) - r), 1e-12) << "trial " << trial;
        EXPECT_LT(cv::norm(rvecFromQuaternion(-q) - r), 1e-12) << "q and -q are one rotation";
        // The quaternion's rotation matrix equals cv::Rodrigues'.
        cv::Matx33d R;
        cv::Rodrigues(r, R);
        const double w = q[0], x = q[1], y = q[2], z = q[3];
        const cv::Matx33d Rq(1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
                             2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                             2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y));
        EXPECT_LT(cv::norm(R - Rq), 1e-12);
    }
    EXPECT_THROW(rvecFromQuaternion(cv::Vec4d(0, 0, 0, 0)), cv::Exception);
    EXPECT_THROW(quaternionFromRvec(cv::Vec3d(NAN, 0, 0)), cv::Exception);
}
