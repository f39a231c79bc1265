// This file is part of sportpose. Property tests of the joint limits: swing-twist cones, hinges, projection.
#include <gtest/gtest.h>
#include <opencv2/sportpose/joint_limits.hpp>

#include <cmath>
#include <random>

using namespace cv;
using namespace cv::sportpose;

namespace {

double deg(double d)
{
    return d * CV_PI / 180.0;
}

Vec4d axisAngle(const Vec3d& axis, double angle)
{
    const Vec3d a = normalize(axis) * std::sin(0.5 * angle);
    return Vec4d(std::cos(0.5 * angle), a[0], a[1], a[2]);
}

Vec4d randomQuaternion(std::mt19937& rng)
{
    std::normal_distribution<double> g;
    Vec4d q(g(rng), g(rng), g(rng), g(rng));
    return q * (1.0 / norm(q));
}

// Quaternions equal as rotations (q and -q are the same rotation).
double rotationDistance(const Vec4d& a, const Vec4d& b)
{
    return std::min(norm(a - b), norm(a + b));
}

// The rotation of a joint that moves its bone from the rest direction to "dir" by the smallest rotation.
Vec4d swingTo(const Vec3d& rest, const Vec3d& dir)
{
    const Vec3d a = normalize(rest), b = normalize(dir);
    const Vec3d axis = a.cross(b);
    return axisAngle(axis, std::acos(std::max(-1.0, std::min(1.0, a.dot(b)))));
}

}  // namespace

TEST(Sportpose_JointLimit, decomposeComposeRoundTrip)
{
    const JointLimits limits;
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int j = 1; j < JOINT_COUNT; ++j)
    {
        const JointLimit& l = limits.joints[j];
        for (int i = 0; i < 50; ++i)
        {
            // swing vectors of norm below pi (their log is unique), twists inside (-pi, pi)
            Vec3d c(2.1 * u(rng), 2.1 * u(rng), 3.0 * u(rng));
            if (l.type == JointLimit::HINGE)
                c = Vec3d(0, 0, c[2]);
            const Vec4d q = l.compose(c);
            const Vec3d back = l.decompose(q);
            if (l.type == JointLimit::HINGE)
            {
                EXPECT_NEAR(back[0], 0.0, 1e-12);
                EXPECT_NEAR(back[2], c[2], 1e-12);
            }
            else
                EXPECT_LT(norm(back - c), 1e-10) << jointName(j) << " " << c << " -> " << back;
        }
    }
}

TEST(Sportpose_JointLimit, projectionIsFeasibleAndIdempotent)
{
    const JointLimits limits;
    std::mt19937 rng(11);
    for (int j = 1; j < JOINT_COUNT; ++j)
    {
        const JointLimit& l = limits.joints[j];
        for (int i = 0; i < 400; ++i)
        {
            const Vec4d q = randomQuaternion(rng);
            const Vec4d p = l.project(q);
            ASSERT_TRUE(std::isfinite(norm(p)));
            EXPECT_NEAR(norm(p), 1.0, 1e-12);
            EXPECT_TRUE(l.isFeasible(p, 1e-9)) << jointName(j) << " " << q << " -> " << p;
            EXPECT_LT(rotationDistance(l.project(p), p), 1e-12) << jointName(j);
            if (l.isFeasible(q, 0.0))
            {
                EXPECT_LT(rotationDistance(p, q), 1e-12) << jointName(j) << ": a feasible rotation must stay";
            }
        }
    }
}

TEST(Sportpose_JointLimit, projectionOfDegenerateRotationsIsFinite)
{
    const JointLimits limits;
    // Half turns about the bone's perpendicular (the swing-twist singularity), identity, and exact boundaries.
    for (int j = 1; j < JOINT_COUNT; ++j)
    {
        const JointLimit& l = limits.joints[j];
        const Vec3d perp = l.type == JointLimit::BALL ? l.swing_axis : Vec3d(l.axis[1], l.axis[2], l.axis[0]);
        const Vec4d cases[] = {Vec4d(1, 0, 0, 0), axisAngle(perp, CV_PI), axisAngle(l.axis, CV_PI),
                               Vec4d(0, 0, 0, 1), Vec4d(-1, 0, 0, 0)};
        for (const Vec4d& q : cases)
        {
            const Vec4d p = l.project(q);
            ASSERT_TRUE(std::isfinite(norm(p))) << jointName(j);
            EXPECT_TRUE(l.isFeasible(p)) << jointName(j);
        }
    }
}

TEST(Sportpose_JointLimit, defaultLeftHipMatchesAnatomicalRanges)
{
    const JointLimit hip = JointLimits().joints[JOINT_L_HIP];
    const Vec3d down(0, 0, -1);
    auto legTowards = [&](double forward_deg, double lateral_deg) {
        // lateral > 0: away from the midline, to the player's left (-X)
        const double f = deg(forward_deg), s = deg(lateral_deg);
        return swingTo(down, Vec3d(-std::sin(s), std::sin(f), -std::cos(f) * std::cos(s)));
    };
    EXPECT_TRUE(hip.isFeasible(legTowards(110, 0)));    // flexion 120
    EXPECT_FALSE(hip.isFeasible(legTowards(130, 0)));
    EXPECT_TRUE(hip.isFeasible(legTowards(-25, 0)));    // extension 30
    EXPECT_FALSE(hip.isFeasible(legTowards(-35, 0)));
    EXPECT_TRUE(hip.isFeasible(legTowards(0, 40)));     // abduction 45
    EXPECT_FALSE(hip.isFeasible(legTowards(0, 50)));
    EXPECT_TRUE(hip.isFeasible(legTowards(0, -25)));    // adduction 30
    EXPECT_FALSE(hip.isFeasible(legTowards(0, -35)));
    EXPECT_TRUE(hip.isFeasible(axisAngle(down, deg(40))));  // rotation 45 either way
    EXPECT_FALSE(hip.isFeasible(axisAngle(down, deg(50))));
    // The right hip is the mirror image: abduction goes to +X.
    const JointLimit rhip = JointLimits().joints[JOINT_R_HIP];
    const double s = deg(40);
    EXPECT_TRUE(rhip.isFeasible(swingTo(down, Vec3d(std::sin(s), 0, -std::cos(s)))));
    EXPECT_FALSE(rhip.isFeasible(swingTo(down, Vec3d(-std::sin(s), 0, -std::cos(s)))));
}

TEST(Sportpose_JointLimit, defaultHingesAndClavicle)
{
    const JointLimits limits;
    const JointLimit knee = limits.joints[JOINT_L_KNEE], elbow = limits.joints[JOINT_R_ELBOW];
    ASSERT_EQ(knee.type, JointLimit::HINGE);
    // Knee flexion brings the shank backwards; the elbow's brings the forearm forwards.
    const Vec4d knee90 = knee.compose(Vec3d(0, 0, deg(90)));
    const double w = knee90[0], x = knee90[1];
    EXPECT_NEAR(w, std::cos(deg(45)), 1e-12);
    EXPECT_LT(x, 0.0);  // about -X
    EXPECT_TRUE(knee.isFeasible(knee90));
    EXPECT_FALSE(knee.isFeasible(knee.compose(Vec3d(0, 0, deg(-10)))));  // no hyperextension
    EXPECT_FALSE(knee.isFeasible(knee.compose(Vec3d(0, 0, deg(160)))));
    EXPECT_FALSE(knee.isFeasible(axisAngle(Vec3d(0, 1, 0), deg(20))));   // a hinge has no other freedom
    EXPECT_TRUE(elbow.isFeasible(axisAngle(Vec3d(1, 0, 0), deg(140))));
    EXPECT_FALSE(elbow.isFeasible(axisAngle(Vec3d(1, 0, 0), deg(-5))));
    // Left clavicle (bone along -X): elevation 45, depression 10.
    const JointLimit clav = limits.joints[JOINT_L_CLAVICLE];
    auto elevate = [&](double a) { return swingTo(Vec3d(-1, 0, 0), Vec3d(-std::cos(deg(a)), 0, std::sin(deg(a)))); };
    EXPECT_TRUE(clav.isFeasible(elevate(40)));
    EXPECT_FALSE(clav.isFeasible(elevate(50)));
    EXPECT_TRUE(clav.isFeasible(elevate(-8)));
    EXPECT_FALSE(clav.isFeasible(elevate(-15)));
}

TEST(Sportpose_JointLimit, mirroredLimitAcceptsMirroredRotations)
{
    const JointLimits limits;
    std::mt19937 rng(5);
    const int pairs[][2] = {{JOINT_L_CLAVICLE, JOINT_R_CLAVICLE}, {JOINT_L_SHOULDER, JOINT_R_SHOULDER},
                            {JOINT_L_ELBOW, JOINT_R_ELBOW},       {JOINT_L_WRIST, JOINT_R_WRIST},
                            {JOINT_L_HIP, JOINT_R_HIP},           {JOINT_L_KNEE, JOINT_R_KNEE},
                            {JOINT_L_ANKLE, JOINT_R_ANKLE}};
    for (const auto& p : pairs)
    {
        const JointLimit& l = limits.joints[p[0]];
        const JointLimit& r = limits.joints[p[1]];
        for (int i = 0; i < 500; ++i)
        {
            const Vec4d q = l.project(randomQuaternion(rng));
            const Vec4d m(q[0], q[1], -q[2], -q[3]);
            EXPECT_TRUE(r.isFeasible(m, 1e-9)) << jointName(p[1]);
            const Vec4d raw = randomQuaternion(rng);
            EXPECT_EQ(l.isFeasible(raw, 0.0), r.isFeasible(Vec4d(raw[0], raw[1], -raw[2], -raw[3]), 0.0));
        }
    }
}

TEST(Sportpose_JointLimits, fileStorageRoundTrip)
{
    JointLimits limits;
    limits.setLimit(JOINT_L_KNEE, JointLimit::hinge(Vec3d(-1, 0, 0), Vec2d(0.1, 2.2)));
    limits.setLimit(JOINT_NECK, JointLimit::ball(Vec3d(0, 0, 1), Vec3d(1, 0, 0), Vec2d(-0.5, 0.4),
                                                 Vec2d(-0.3, 0.3), Vec2d(-0.2, 0.25)));
    for (const char* ext : {".yml", ".json"})
    {
        FileStorage out(String("limits") + ext, FileStorage::WRITE | FileStorage::MEMORY);
        write(out, "limits", limits);
        const std::string text = out.releaseAndGetString();
        FileStorage in(text, FileStorage::READ | FileStorage::MEMORY);
        JointLimits back;
        read(in["limits"], back);
        ASSERT_EQ(back.joints.size(), limits.joints.size());
        for (int j = 0; j < JOINT_COUNT; ++j)
        {
            const JointLimit &a = limits.joints[j], &b = back.joints[j];
            EXPECT_EQ(a.type, b.type) << jointName(j);
            if (a.type == JointLimit::FREE)
                continue;
            EXPECT_LT(norm(a.axis - b.axis), 1e-15);
            EXPECT_LT(norm(a.twist - b.twist), 1e-15);
            if (a.type == JointLimit::BALL)
            {
                EXPECT_LT(norm(a.swing_axis - b.swing_axis), 1e-15);
                EXPECT_LT(norm(a.swing1 - b.swing1), 1e-15);
                EXPECT_LT(norm(a.swing2 - b.swing2), 1e-15);
            }
        }
    }
}

TEST(Sportpose_JointLimits, readRejectsMalformedLimits)
{
    const char* bad[] = {
        "{\"limits\": {\"l_kne\": {\"type\": \"hinge\", \"axis\": [1, 0, 0], \"twist\": [0, 1]}}}",
        "{\"limits\": {\"l_knee\": {\"type\": \"hinge\", \"axis\": [0, 0, 0], \"twist\": [0, 1]}}}",
        "{\"limits\": {\"l_knee\": {\"type\": \"hinge\", \"axis\": [1, 0, 0], \"twist\": [1, 0]}}}",
        "{\"limits\": {\"neck\": {\"type\": \"ball\", \"axis\": [0, 0, 1], \"swing_axis\": [0, 0, 1], "
        "\"swing1\": [-1, 1], \"swing2\": [-1, 1], \"twist\": [-1, 1]}}}",
        "{\"limits\": {\"neck\": {\"type\": \"ball\", \"axis\": [0, 0, 1], \"swing_axis\": [1, 0, 0], "
        "\"swing1\": [0.2, 1], \"swing2\": [-1, 1], \"twist\": [-1, 1]}}}",
        "{\"limits\": {\"neck\": {\"type\": \"cone\"}}}",
    };
    for (const char* text : bad)
    {
        FileStorage in(text, FileStorage::READ | FileStorage::MEMORY | FileStorage::FORMAT_JSON);
        JointLimits l;
        EXPECT_THROW(read(in["limits"], l), cv::Exception) << text;
    }
}

TEST(Sportpose_JointLimits, projectMakesAnyPoseFeasible)
{
    const JointLimits limits;
    std::mt19937 rng(3);
    for (int i = 0; i < 50; ++i)
    {
        BodyPose pose;
        for (int j = 0; j < JOINT_COUNT; ++j)
            pose.setRotation(j, randomQuaternion(rng));
        EXPECT_FALSE(limits.isFeasible(pose, 0.0));
        const BodyPose p = limits.project(pose);
        EXPECT_TRUE(limits.isFeasible(p));
        EXPECT_LT(rotationDistance(p.rootOrientation(), pose.rootOrientation()), 1e-12) << "the root is free";
        const BodyPose pp = limits.project(p);
        for (int j = 0; j < JOINT_COUNT; ++j)
            EXPECT_LT(rotationDistance(pp.rotation(j), p.rotation(j)), 1e-12);
    }
}
