// This file is part of sportpose. Property tests of the body model, forward kinematics and constrained IK.
#include <gtest/gtest.h>
#include <opencv2/sportpose/skeleton.hpp>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>

#include "test_budget.hpp"

using namespace cv;
using namespace cv::sportpose;
using sportpose_test::longTests;

namespace {

const double kPi = CV_PI;

Vec4d axisAngle(const Vec3d& axis, double angle)
{
    const Vec3d a = normalize(axis) * std::sin(0.5 * angle);
    return Vec4d(std::cos(0.5 * angle), a[0], a[1], a[2]);
}

Vec4d multiply(const Vec4d& a, const Vec4d& b)
{
    return Vec4d(a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
                 a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
                 a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
                 a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]);
}

double rotationDistance(const Vec4d& a, const Vec4d& b)
{
    return std::min(norm(a - b), norm(a + b));
}

// Swing-twist coordinates drawn inside a fraction of a joint's feasible set.
Vec4d randomFeasibleRotation(const JointLimit& l, std::mt19937& rng, double fraction)
{
    std::uniform_real_distribution<double> u(0.0, 1.0);
    if (l.type == JointLimit::HINGE)
    {
        const double lo = l.twist[0] + 0.02, hi = l.twist[1];
        return l.compose(Vec3d(0, 0, lo + fraction * (hi - lo) * u(rng)));
    }
    const double phi = 2 * kPi * u(rng), r = fraction * std::sqrt(u(rng));
    const double c = std::cos(phi), s = std::sin(phi);
    const double a1 = c >= 0 ? l.swing1[1] : -l.swing1[0];
    const double a2 = s >= 0 ? l.swing2[1] : -l.swing2[0];
    const double mid = 0.5 * (l.twist[0] + l.twist[1]), half = 0.5 * (l.twist[1] - l.twist[0]);
    return l.compose(Vec3d(r * a1 * c, r * a2 * s, mid + fraction * half * (2 * u(rng) - 1)));
}

double lowest(const BodyDimensions& body, const BodyPose& pose)
{
    double z = 1e9;
    for (const Vec3d& p : forwardKinematics(body, pose).floor_points)
        z = std::min(z, p[2]);
    return z;
}

// A random feasible pose standing somewhere above the floor, turned to any heading.
BodyPose randomFeasiblePose(const BodyDimensions& body, const JointLimits& limits, std::mt19937& rng,
                            double fraction)
{
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    BodyPose pose;
    for (int j = 1; j < JOINT_COUNT; ++j)
        pose.setRotation(j, randomFeasibleRotation(limits.joints[j], rng, fraction));
    const Vec4d heading = axisAngle(Vec3d(0, 0, 1), kPi * u(rng));
    const Vec4d tilt = axisAngle(Vec3d(u(rng), u(rng), 0.0) + Vec3d(1e-3, 0, 0), 0.4 * u(rng));
    pose.setRootOrientation(multiply(heading, tilt));
    pose.root_position = Vec3d(5 * u(rng), 5 * u(rng), 0.0);
    pose.root_position[2] += 0.01 + 0.1 * (u(rng) + 1) - lowest(body, pose);
    return pose;
}

double maxFeatureError(const std::vector<Vec3d>& a, const std::vector<Vec3d>& b)
{
    double e = 0;
    for (size_t i = 0; i < a.size(); ++i)
        e = std::max(e, norm(a[i] - b[i]));
    return e;
}

bool allFinite(const BodyPose& pose)
{
    if (!std::isfinite(norm(pose.root_position)))
        return false;
    for (const Vec4d& q : pose.rotations)
        if (!std::isfinite(norm(q)) || std::abs(norm(q) - 1) > 1e-9)
            return false;
    return true;
}

}  // namespace

TEST(Sportpose_BodyModel, namesAreTheContractsAndRoundTrip)
{
    const char* contract[] = {"pelvis", "head", "l_hip", "r_hip", "l_knee", "r_knee", "l_ankle", "r_ankle",
                              "l_shoulder", "r_shoulder", "l_elbow", "r_elbow", "l_wrist", "r_wrist"};
    for (int f = 0; f < FEATURE_COUNT; ++f)
    {
        EXPECT_EQ(posingFeatureName(f), contract[f]);
        EXPECT_EQ(posingFeatureIndex(contract[f]), f);
    }
    EXPECT_EQ(posingFeatureIndex("left_wrist"), -1);
    for (int j = 0; j < JOINT_COUNT; ++j)
    {
        EXPECT_EQ(jointIndex(jointName(j)), j);
        EXPECT_LT(jointParent(j), j) << "parents come before their children";
    }
    EXPECT_EQ(jointParent(JOINT_PELVIS), -1);
    EXPECT_EQ(jointParent(JOINT_L_ELBOW), JOINT_L_SHOULDER);
    EXPECT_EQ(jointParent(JOINT_L_ANKLE), JOINT_L_KNEE);
    EXPECT_EQ(jointParent(JOINT_L_SHOULDER), JOINT_L_CLAVICLE);
    EXPECT_THROW(jointName(JOINT_COUNT), cv::Exception);
}

TEST(Sportpose_BodyDimensions, staturePropotionsAndVector)
{
    const BodyDimensions body(1.80);
    EXPECT_NEAR(body.stature(), 1.80, 1e-12);
    // The head's top, which no feature sees, is what the stature adds to the sole-to-head-centre chain.
    EXPECT_NEAR(body.stature() - body.headTop(),
                body.ankle_height + body.shank + body.thigh + body.sacrum + body.lumbar + body.thoracic + body.neck +
                    body.head,
                1e-12);
    EXPECT_GT(body.headTop(), 0.0);
    EXPECT_LT(body.headTop(), body.head * 1.2);
    EXPECT_NEAR(body.thigh, 0.245 * 1.80, 1e-12);
    EXPECT_NEAR(body.upper_arm, 0.186 * 1.80, 1e-12);
    EXPECT_NEAR(body.sc_width + 2 * body.clavicle, 0.259 * 1.80, 1e-12);
    const std::vector<String> names = BodyDimensions::segmentNames();
    const std::vector<double> v = body.toVector();
    ASSERT_EQ(names.size(), v.size());
    for (size_t i = 0; i < names.size(); ++i)
        EXPECT_EQ(body.length(names[i]), v[i]);
    std::vector<double> w = v;
    w[3] *= 1.1;
    const BodyDimensions b2 = BodyDimensions::fromVector(w);
    EXPECT_EQ(b2.toVector(), w);
    w[0] = -1;
    EXPECT_THROW(BodyDimensions::fromVector(w), cv::Exception);
    EXPECT_THROW(BodyDimensions(0.0), cv::Exception);
    BodyDimensions b3 = body;
    b3.setLength("shank", 0.5);
    EXPECT_EQ(b3.shank, 0.5);
    EXPECT_THROW(b3.setLength("tibia", 0.5), cv::Exception);
    EXPECT_THROW(b3.setLength("shank", std::nan("")), cv::Exception);
}

TEST(Sportpose_BodyDimensions, fileStorageRoundTrip)
{
    BodyDimensions body(1.67);
    body.forearm = 0.2512345678901234;
    FileStorage out("body.json", FileStorage::WRITE | FileStorage::MEMORY);
    write(out, "body", body);
    FileStorage in(out.releaseAndGetString(), FileStorage::READ | FileStorage::MEMORY);
    BodyDimensions back;
    read(in["body"], back);
    EXPECT_EQ(back.toVector(), body.toVector());
    FileStorage bad("{\"body\": {\"thigh\": 0.4}}", FileStorage::READ | FileStorage::MEMORY | FileStorage::FORMAT_JSON);
    EXPECT_THROW(read(bad["body"], back), cv::Exception);
}

TEST(Sportpose_BodyPose, fileStorageRoundTrip)
{
    const BodyDimensions body;
    const JointLimits limits;
    std::mt19937 rng(1);
    const BodyPose pose = randomFeasiblePose(body, limits, rng, 0.8);
    FileStorage out("pose.yml", FileStorage::WRITE | FileStorage::MEMORY);
    write(out, "pose", pose);
    FileStorage in(out.releaseAndGetString(), FileStorage::READ | FileStorage::MEMORY);
    BodyPose back;
    read(in["pose"], back);
    EXPECT_EQ(back.root_position, pose.root_position);
    for (int j = 0; j < JOINT_COUNT; ++j)
        EXPECT_LT(norm(back.rotation(j) - pose.rotation(j)), 1e-15);
}

TEST(Sportpose_BodyModel, restPoseStandsOnTheFloor)
{
    const BodyDimensions body(1.80);
    const BodyKinematics k = forwardKinematics(body, BodyPose::rest(body));
    double low = 1e9;
    for (const Vec3d& p : k.floor_points)
        low = std::min(low, p[2]);
    EXPECT_NEAR(low, 0.0, 1e-12) << "heels and toes on the floor";
    EXPECT_NEAR(k.positions[JOINT_L_ANKLE][2], body.ankle_height, 1e-12);
    EXPECT_LT(norm(k.features[FEATURE_PELVIS] - 0.5 * (k.features[FEATURE_L_HIP] + k.features[FEATURE_R_HIP])), 1e-15);
    EXPECT_NEAR(k.features[FEATURE_HEAD][2], 0.936 * 1.80, 1e-12);
    EXPECT_NEAR(k.features[FEATURE_L_SHOULDER][2], 0.818 * 1.80, 1e-12);
    EXPECT_LT(k.features[FEATURE_L_HIP][0], 0.0) << "the player's left is -X when facing +Y";
    EXPECT_GT(k.positions[JOINT_L_ANKLE + 0][1] + endSiteOffset(body, JOINT_L_ANKLE)[1], 0.0) << "toes forwards";
    // Symmetry about X = 0.
    for (int f = FEATURE_L_HIP; f < FEATURE_COUNT; f += 2)
    {
        EXPECT_NEAR(k.features[f][0], -k.features[f + 1][0], 1e-15);
        EXPECT_NEAR(k.features[f][2], k.features[f + 1][2], 1e-15);
    }
    const std::vector<Vec3d> local = restPelvisFrameFeatures(body);
    EXPECT_LT(norm(local[FEATURE_PELVIS]), 1e-15);
    EXPECT_LT(norm(local[FEATURE_HEAD] + BodyPose::rest(body).root_position - k.features[FEATURE_HEAD]), 1e-12);
}

TEST(Sportpose_BodyModel, forwardKinematicsKeepsBoneLengths)
{
    const BodyDimensions body(1.72);
    const JointLimits limits;
    std::mt19937 rng(2);
    for (int i = 0; i < 50; ++i)
    {
        const BodyPose pose = randomFeasiblePose(body, limits, rng, 1.0);
        const BodyKinematics k = forwardKinematics(body, pose);
        for (int j = 1; j < JOINT_COUNT; ++j)
            EXPECT_NEAR(norm(k.positions[j] - k.positions[jointParent(j)]), norm(jointRestOffset(body, j)), 1e-12);
        EXPECT_NEAR(norm(k.features[FEATURE_HEAD] - k.positions[JOINT_HEAD]), body.head, 1e-12);
        EXPECT_LT(norm(k.features[FEATURE_PELVIS] - 0.5 * (k.features[FEATURE_L_HIP] + k.features[FEATURE_R_HIP])),
                  1e-12);
        EXPECT_LT(rotationDistance(k.orientations[JOINT_PELVIS], pose.rootOrientation()), 1e-12);
    }
}

TEST(Sportpose_ConstrainedIK, roundTripOfRandomFeasiblePoses)
{
    // random feasible pose -> FK -> features -> IK from the rest pose -> the same features, inside the limits.
    const BodyDimensions body(1.78);
    const JointLimits limits;
    const Ptr<ConstrainedIKSkeleton> ik = ConstrainedIKSkeleton::create(body, limits);
    std::mt19937 rng(42);
    int failures = 0;
    double worst = 0;
    for (int i = 0; i < 300; ++i)
    {
        const BodyPose truth = randomFeasiblePose(body, limits, rng, 0.6);
        const std::vector<Vec3d> features = posingFeatures(body, truth);
        const BodyPose solved = ik->solve(features, noArray(), BodyPose::rest(body));
        ASSERT_TRUE(allFinite(solved));
        EXPECT_TRUE(limits.isFeasible(solved, 1e-9));
        const double e = maxFeatureError(posingFeatures(body, solved), features);
        worst = std::max(worst, e);
        failures += e > 1e-9 ? 1 : 0;
    }
    EXPECT_EQ(failures, 0) << "worst feature error " << worst << " m";
}

// Cold-start round trips (random feasible pose -> FK -> features -> IK from the rest pose): how many end on the
// features to 1e-9 m and how many more than 5 cm off; every solution must be feasible.
void coldRoundTrips(double fraction, unsigned seed, int n, int& exact, int& far,
                    const ConstrainedIKSkeleton::Params& params = ConstrainedIKSkeleton::Params())
{
    const BodyDimensions body(1.70);
    const JointLimits limits;
    const Ptr<ConstrainedIKSkeleton> ik = ConstrainedIKSkeleton::create(body, limits, params);
    std::mt19937 rng(seed);
    exact = far = 0;
    for (int i = 0; i < n; ++i)
    {
        const BodyPose truth = randomFeasiblePose(body, limits, rng, fraction);
        const std::vector<Vec3d> features = posingFeatures(body, truth);
        const BodyPose solved = ik->solve(features, noArray(), BodyPose::rest(body));
        EXPECT_TRUE(limits.isFeasible(solved, 1e-9)) << "fraction " << fraction << " pose " << i;
        const double e = maxFeatureError(posingFeatures(body, solved), features);
        far += e > 0.05 ? 1 : 0;
        exact += e < 1e-9 ? 1 : 0;
    }
}

TEST(Sportpose_ConstrainedIK, roundTripNearTheLimitsIsMostlyExact)
{
    // Poses using up to 90 % of every range: measured 99.8-100 % exact over 1000-3000 poses (seeds 5, 17), at
    // most 0.03 % more than 5 cm off; the rare misses are local minima of the trunk least squares.
    int exact = 0, far = 0;
    const int n = 200;
    coldRoundTrips(0.9, 17, n, exact, far);
    EXPECT_GE(exact, n * 995 / 1000);
    EXPECT_EQ(far, 0);
}

TEST(Sportpose_ConstrainedIK, roundTripOnTheWholeRangesIsMostlyExact)
{
    // Poses using all of every range (targets on the boundary of the feasible set included): measured 98.5-98.8 %
    // exact over 1000-3000 poses, about 1 % more than 5 cm off (a spine bent against a neck on its limits).
    int exact = 0, far = 0;
    const int n = 200;
    coldRoundTrips(1.0, 29, n, exact, far);
    EXPECT_GE(exact, n * 98 / 100);
    EXPECT_LE(far, n * 2 / 100);
}

TEST(Sportpose_ConstrainedIK, trunkRestartsFindWhatAColdStartMisses)
{
    // The same cold round trips on the whole ranges without the trunk's restarts from other starts
    // (Params::trunk_restart_above beyond any body): more of them end in a local minimum.
    ConstrainedIKSkeleton::Params no_restarts;
    no_restarts.trunk_restart_above = 1e9;
    int exact = 0, far = 0, exact_without = 0, far_without = 0;
    const int n = 200;
    coldRoundTrips(1.0, 29, n, exact, far);
    coldRoundTrips(1.0, 29, n, exact_without, far_without, no_restarts);
    std::cout << "[ restarts] cold round trips exact " << exact << " of " << n << ", " << far << " over 5 cm off; "
              << "without the restarts " << exact_without << " and " << far_without << std::endl;
    EXPECT_LT(exact_without, exact);
    EXPECT_GE(far_without, far);
}

namespace {

// A smooth path of feasible poses from a (t = 0) to b (t = 1): per-joint interpolation of the swing-twist
// coordinates, the root interpolated and raised to keep the body 1 cm above the floor.
BodyPose pathPose(const BodyDimensions& body, const JointLimits& limits, const BodyPose& a, const BodyPose& b,
                  double t)
{
    BodyPose p = a;
    p.root_position = (1 - t) * a.root_position + t * b.root_position;
    for (int j = 1; j < JOINT_COUNT; ++j)
        p.setRotation(j, limits.joints[j].compose((1 - t) * limits.joints[j].decompose(a.rotation(j)) +
                                                   t * limits.joints[j].decompose(b.rotation(j))));
    p.root_position[2] += std::max(0.0, 0.01 - lowest(body, p));
    return p;
}

}  // namespace

TEST(Sportpose_ConstrainedIK, warmStartOnATrajectoryIsExact)
{
    const BodyDimensions body;
    const JointLimits limits;
    const Ptr<ConstrainedIKSkeleton> ik = ConstrainedIKSkeleton::create(body, limits);
    std::mt19937 rng(9);
    const BodyPose a = randomFeasiblePose(body, limits, rng, 0.6);
    const BodyPose b = randomFeasiblePose(body, limits, rng, 0.6);
    BodyPose previous = a;
    for (int k = 0; k <= 20; ++k)
    {
        const std::vector<Vec3d> f = posingFeatures(body, pathPose(body, limits, a, b, k / 20.0));
        previous = ik->solve(f, noArray(), previous);
        EXPECT_LT(maxFeatureError(posingFeatures(body, previous), f), 1e-9) << "step " << k;
        EXPECT_TRUE(limits.isFeasible(previous));
    }
}

TEST(Sportpose_ConstrainedIK, warmStartOnATrajectoryOverTheWholeRangesIsExact)
{
    // Paths between poses that use all of every range, as above: a step that would take a trunk joint past its
    // limits holds it on them and meets the targets with the others.
    const BodyDimensions body;
    const JointLimits limits;
    const Ptr<ConstrainedIKSkeleton> ik = ConstrainedIKSkeleton::create(body, limits);
    std::mt19937 rng(31);
    int steps = 0, exact = 0;
    for (int path = 0; path < 10; ++path)
    {
        const BodyPose a = randomFeasiblePose(body, limits, rng, 1.0);
        const BodyPose b = randomFeasiblePose(body, limits, rng, 1.0);
        BodyPose previous = a;
        for (int k = 0; k <= 20; ++k, ++steps)
        {
            const std::vector<Vec3d> f = posingFeatures(body, pathPose(body, limits, a, b, k / 20.0));
            previous = ik->solve(f, noArray(), previous);
            EXPECT_TRUE(limits.isFeasible(previous, 1e-9)) << "path " << path << " step " << k;
            exact += maxFeatureError(posingFeatures(body, previous), f) < 1e-9 ? 1 : 0;
        }
    }
    EXPECT_GE(exact, steps * 99 / 100) << exact << " of " << steps << " steps exact";
}

TEST(Sportpose_ConstrainedIK, elbowAndKneeChooseTheSwivel)
{
    const BodyDimensions body;
    const Ptr<ConstrainedIKSkeleton> ik = ConstrainedIKSkeleton::create(body);
    const BodyPose rest = BodyPose::rest(body);
    std::vector<Vec3d> f = posingFeatures(body, rest);
    // Left arm: the wrist in front of the shoulder at 80 % reach, the elbow swung out sideways (a feasible swivel).
    const Vec3d S = f[FEATURE_L_SHOULDER];
    const double L1 = body.upper_arm, L2 = body.forearm, d = 0.8 * (L1 + L2);
    const Vec3d n(0, 1, 0);
    const double ca = (L1 * L1 + d * d - L2 * L2) / (2 * L1 * d);
    for (double swivel_deg : {-60.0, -20.0, 0.0})
    {
        // swivel measured from straight down around the shoulder-wrist axis, towards the player's left (-X)
        const double s = swivel_deg * kPi / 180.0;
        const Vec3d out = std::cos(s) * Vec3d(0, 0, -1) + std::sin(s) * Vec3d(1, 0, 0);
        std::vector<Vec3d> t = f;
        t[FEATURE_L_WRIST] = S + d * n;
        t[FEATURE_L_ELBOW] = S + L1 * ca * n + L1 * std::sqrt(1 - ca * ca) * out;
        const BodyPose solved = ik->solve(t, noArray(), rest);
        const std::vector<Vec3d> g = posingFeatures(body, solved);
        EXPECT_LT(norm(g[FEATURE_L_WRIST] - t[FEATURE_L_WRIST]), 1e-9) << swivel_deg;
        EXPECT_LT(norm(g[FEATURE_L_ELBOW] - t[FEATURE_L_ELBOW]), 1e-9) << swivel_deg;
    }
    // An elbow target off the circle: the wrist is still reached exactly (priority), the elbow lands on the
    // circle in the target's direction.
    std::vector<Vec3d> t = f;
    t[FEATURE_L_WRIST] = S + d * n;
    t[FEATURE_L_ELBOW] = S + Vec3d(0, 0.1, -0.5);
    const std::vector<Vec3d> g = posingFeatures(body, ik->solve(t, noArray(), rest));
    EXPECT_LT(norm(g[FEATURE_L_WRIST] - t[FEATURE_L_WRIST]), 1e-9);
    const Vec3d to_elbow = g[FEATURE_L_ELBOW] - S;
    EXPECT_NEAR(norm(to_elbow), L1, 1e-12);
    EXPECT_NEAR(to_elbow.dot(Vec3d(1, 0, 0)), 0.0, 1e-9) << "swivel in the plane of the target";
    EXPECT_LT(to_elbow[2], 0.0);
}

TEST(Sportpose_ConstrainedIK, infeasibleSwivelIsRestrictedToTheLimits)
{
    // A knee target that would need the hip far outside its rotation range: the ankle is still reached and
    // the hip stays feasible.
    const BodyDimensions body;
    const JointLimits limits;
    const Ptr<ConstrainedIKSkeleton> ik = ConstrainedIKSkeleton::create(body, limits);
    const BodyPose rest = BodyPose::rest(body);
    std::vector<Vec3d> t = posingFeatures(body, rest);
    const Vec3d H = t[FEATURE_L_HIP];
    t[FEATURE_L_ANKLE] = H + Vec3d(0, 0, -0.75);
    t[FEATURE_L_KNEE] = H + Vec3d(0, -0.3, -0.35);  // knee backwards: the hinge bends the other way
    const BodyPose solved = ik->solve(t, noArray(), rest);
    const std::vector<Vec3d> g = posingFeatures(body, solved);
    EXPECT_LT(norm(g[FEATURE_L_ANKLE] - t[FEATURE_L_ANKLE]), 1e-9);
    EXPECT_TRUE(limits.isFeasible(solved));
    EXPECT_GT(g[FEATURE_L_KNEE][1] - H[1], -0.3 + 0.05) << "the knee cannot point backwards";
}

TEST(Sportpose_ConstrainedIK, unreachableTargetsGiveTheNearestReach)
{
    const BodyDimensions body;
    const Ptr<ConstrainedIKSkeleton> ik = ConstrainedIKSkeleton::create(body);
    const BodyPose rest = BodyPose::rest(body);
    std::vector<Vec3d> t = posingFeatures(body, rest);
    const Vec3d S = t[FEATURE_R_SHOULDER];
    t[FEATURE_R_WRIST] = S + Vec3d(0, 3.0, 0);  // far beyond the arm
    std::vector<uchar> present(FEATURE_COUNT, 1);
    present[FEATURE_R_ELBOW] = 0;
    const std::vector<Vec3d> g = posingFeatures(body, ik->solve(t, present, rest));
    const Vec3d reach = g[FEATURE_R_WRIST] - g[FEATURE_R_SHOULDER];
    EXPECT_NEAR(norm(reach), body.upper_arm + body.forearm, 1e-9) << "straight arm";
    EXPECT_GT(normalize(reach).dot(Vec3d(0, 1, 0)), 1 - 1e-9) << "pointing at the target";
}

TEST(Sportpose_ConstrainedIK, missingFeaturesKeepTheWarmStart)
{
    const BodyDimensions body;
    const JointLimits limits;
    const Ptr<ConstrainedIKSkeleton> ik = ConstrainedIKSkeleton::create(body, limits);
    std::mt19937 rng(4);
    const BodyPose warm = randomFeasiblePose(body, limits, rng, 0.6);
    BodyPose moved = warm;
    moved.root_position += Vec3d(0.3, -0.2, 0.05);
    const std::vector<Vec3d> f = posingFeatures(body, moved);
    std::vector<uchar> present(FEATURE_COUNT, 0);
    present[FEATURE_PELVIS] = 1;  // only the pelvis: the whole body moves rigidly (rule 1)
    const BodyPose solved = ik->solve(f, present, warm);
    EXPECT_LT(maxFeatureError(posingFeatures(body, solved), f), 1e-12);
    for (int j = 0; j < JOINT_COUNT; ++j)
        EXPECT_LT(rotationDistance(solved.rotation(j), warm.rotation(j)), 1e-12) << jointName(j);
    // A left arm without features keeps its local rotations while the rest follows its targets.
    const BodyPose other = randomFeasiblePose(body, limits, rng, 0.6);
    const std::vector<Vec3d> g = posingFeatures(body, other);
    std::vector<uchar> some(FEATURE_COUNT, 1);
    some[FEATURE_L_ELBOW] = some[FEATURE_L_WRIST] = 0;
    const BodyPose s2 = ik->solve(g, some, warm);
    for (int j : {JOINT_L_SHOULDER, JOINT_L_ELBOW, JOINT_L_WRIST})
        EXPECT_LT(rotationDistance(s2.rotation(j), warm.rotation(j)), 1e-12) << jointName(j);
    const std::vector<Vec3d> h = posingFeatures(body, s2);
    for (int fi : {FEATURE_L_ANKLE, FEATURE_R_WRIST, FEATURE_HEAD, FEATURE_L_SHOULDER})
        EXPECT_LT(norm(h[fi] - g[fi]), 1e-9) << posingFeatureName(fi);
}

TEST(Sportpose_ConstrainedIK, theFloorIsRespected)
{
    const BodyDimensions body;
    const Ptr<ConstrainedIKSkeleton> ik = ConstrainedIKSkeleton::create(body);
    const BodyPose rest = BodyPose::rest(body);
    std::vector<Vec3d> t = posingFeatures(body, rest);
    t[FEATURE_L_ANKLE][2] = -0.2;  // an ankle under the floor
    t[FEATURE_R_WRIST] = Vec3d(t[FEATURE_R_WRIST][0], 0.4, -0.1);
    std::vector<uchar> present(FEATURE_COUNT, 1);
    present[FEATURE_R_ELBOW] = 0;
    BodyPose solved = ik->solve(t, present, rest);
    EXPECT_GE(lowest(body, solved), -1e-12);
    const std::vector<Vec3d> g = posingFeatures(body, solved);
    EXPECT_GE(g[FEATURE_L_ANKLE][2], body.ankle_height - 0.03) << "the foot stands on the floor";
    EXPECT_LT(std::abs(g[FEATURE_PELVIS][2] - t[FEATURE_PELVIS][2]), 1e-9) << "the body was not lifted";
    // A pelvis in the floor lifts the whole body.
    std::vector<Vec3d> u = posingFeatures(body, rest);
    for (Vec3d& p : u)
        p[2] -= 1.5;
    solved = ik->solve(u, noArray(), rest);
    EXPECT_GE(lowest(body, solved), -1e-12);
    EXPECT_TRUE(JointLimits().isFeasible(solved));
    // Without the floor the same targets are matched exactly.
    ConstrainedIKSkeleton::Params p;
    p.use_floor = false;
    const Ptr<ConstrainedIKSkeleton> free_ik = ConstrainedIKSkeleton::create(body, JointLimits(), p);
    EXPECT_LT(maxFeatureError(posingFeatures(body, free_ik->solve(u, noArray(), rest)), u), 1e-9);
}

namespace {

// Random target sets: uniform points (mostly unreachable), all at one point, under the floor, near each other
// with coincident joints, and partial masks. Checks that every result is finite, feasible and above the floor.
int countBadSolutions(const Ptr<ConstrainedIKSkeleton>& ik, int n, unsigned seed)
{
    const BodyDimensions body = ik->getBody();
    const JointLimits limits = ik->getLimits();
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::uniform_int_distribution<int> kind(0, 4), coin(0, 3);
    BodyPose warm = BodyPose::rest(body);
    int bad = 0;
    for (int i = 0; i < n; ++i)
    {
        std::vector<Vec3d> t(FEATURE_COUNT);
        std::vector<uchar> present(FEATURE_COUNT, 1);
        const Vec3d centre(u(rng), u(rng), 1 + u(rng));
        const int k = kind(rng);
        for (int f = 0; f < FEATURE_COUNT; ++f)
        {
            if (k == 0)
                t[f] = centre + 1.5 * Vec3d(u(rng), u(rng), u(rng));
            else if (k == 1)
                t[f] = centre;  // everything at one point
            else if (k == 2)
                t[f] = centre + Vec3d(0, 0, -2.5 + 0.3 * u(rng));  // under the floor
            else
                t[f] = centre + 0.6 * Vec3d(u(rng), u(rng), u(rng));
            if (k == 4)
                present[f] = coin(rng) != 0;
        }
        if (k == 3)
            t[FEATURE_L_KNEE] = t[FEATURE_L_HIP];  // degenerate: coincident joints
        const BodyPose solved = ik->solve(t, present, warm);
        const bool ok = allFinite(solved) && limits.isFeasible(solved, 1e-9) && lowest(body, solved) >= -1e-9;
        bad += ok ? 0 : 1;
        if (!ok && bad < 5)
            ADD_FAILURE() << "case " << i << " kind " << k;
        if (i % 7 == 0)
            warm = solved;  // warm starts from earlier, odd solutions too
    }
    return bad;
}

}  // namespace

TEST(Sportpose_ConstrainedIK, randomTargetsGiveFiniteFeasiblePosesAboveTheFloor)
{
    // Finiteness, feasibility and the floor hold by construction (projections and lifts after every step), not
    // by convergence: most of the cases run with a few iterations only, to keep the suite fast. The full 10^5
    // cases run with SPORTPOSE_LONG_TESTS=1 in the environment.
    const bool long_run = longTests();
    const BodyDimensions body;
    EXPECT_EQ(countBadSolutions(ConstrainedIKSkeleton::create(body), long_run ? 20000 : 300, 123), 0);
    ConstrainedIKSkeleton::Params quick;
    quick.max_trunk_iterations = 2;
    quick.swivel_samples = 8;
    quick.floor_retries = 1;
    EXPECT_EQ(countBadSolutions(ConstrainedIKSkeleton::create(body, JointLimits(), quick),
                                long_run ? 80000 : 3000, 321), 0);
}

TEST(Sportpose_ConstrainedIK, enforceConstraintsRepairsAnyPose)
{
    const BodyDimensions body;
    const JointLimits limits;
    const Ptr<ConstrainedIKSkeleton> ik = ConstrainedIKSkeleton::create(body, limits);
    std::mt19937 rng(8);
    std::normal_distribution<double> g;
    for (int i = 0; i < 50; ++i)
    {
        BodyPose pose;
        for (int j = 0; j < JOINT_COUNT; ++j)
            pose.setRotation(j, Vec4d(g(rng), g(rng), g(rng), g(rng)));
        pose.root_position = Vec3d(g(rng), g(rng), 0.3 * g(rng));
        const BodyPose fixed = ik->enforceConstraints(pose);
        EXPECT_TRUE(allFinite(fixed));
        EXPECT_TRUE(limits.isFeasible(fixed));
        EXPECT_GE(lowest(body, fixed), -1e-9);
    }
    // A feasible pose above the floor is returned as it is.
    const BodyPose ok = randomFeasiblePose(body, limits, rng, 0.7);
    const BodyPose same = ik->enforceConstraints(ok);
    EXPECT_LT(maxFeatureError(posingFeatures(body, same), posingFeatures(body, ok)), 1e-9);
}

// A feasible pose a little below the floor: only the limbs through the floor may move, and then upwards, never the
// trunk more than the lift. Solving the trunk again from the pose's own features could slide it by decimetres (and
// take milliseconds).
TEST(Sportpose_ConstrainedIK, enforceConstraintsMovesOnlyTheLimbsThroughTheFloor)
{
    const BodyDimensions body;
    const JointLimits limits;
    const Ptr<ConstrainedIKSkeleton> ik = ConstrainedIKSkeleton::create(body, limits);
    std::mt19937 rng(81);
    const int trunk[] = {FEATURE_PELVIS, FEATURE_HEAD, FEATURE_L_HIP, FEATURE_R_HIP, FEATURE_L_SHOULDER,
                         FEATURE_R_SHOULDER};
    std::uniform_real_distribution<double> u(-0.6, 0.6);
    for (int i = 0; i < 100; ++i)
    {
        SCOPED_TRACE(i);
        // Clavicles and limbs anywhere in a box of their swing-twist coordinates, then projected: arms raised or
        // crossed whose shoulders sit at the edge of what the trunk allows.
        BodyPose pose = BodyPose::rest(body);
        for (int j = JOINT_L_CLAVICLE; j < JOINT_COUNT; ++j)
        {
            const JointLimit& l = limits.joints[j];
            Vec3d c(0, 0, 0.5 * (l.twist[0] + l.twist[1]) + 0.5 * u(rng) * (l.twist[1] - l.twist[0]));
            if (l.type != JointLimit::HINGE)
                c = Vec3d((u(rng) > 0 ? l.swing1[1] : -l.swing1[0]) * std::abs(u(rng)),
                          (u(rng) > 0 ? l.swing2[1] : -l.swing2[0]) * std::abs(u(rng)), c[2]);
            pose.setRotation(j, l.compose(c));
        }
        pose = limits.project(pose);
        pose.root_position[2] -= lowest(body, pose) + 0.02;  // 2 cm through the floor
        const std::vector<Vec3d> before = posingFeatures(body, pose);
        const BodyPose fixed = ik->enforceConstraints(pose);
        EXPECT_TRUE(limits.isFeasible(fixed));
        EXPECT_GE(lowest(body, fixed), -1e-9);
        const std::vector<Vec3d> after = posingFeatures(body, fixed);
        const Vec3d lift = after[FEATURE_PELVIS] - before[FEATURE_PELVIS];
        EXPECT_LT(std::abs(lift[0]) + std::abs(lift[1]), 1e-9);  // the trunk moves straight up if at all
        EXPECT_GE(lift[2], -1e-9);
        EXPECT_LE(lift[2], 0.02 + 1e-9);
        for (int f : trunk)
            EXPECT_LT(norm(after[f] - before[f] - lift), 1e-9) << posingFeatureName(f);
    }
}

TEST(Sportpose_ConstrainedIK, solveLimbsKeepsTheTrunkAndReachesTheLimbs)
{
    // A random feasible pose whose limbs are replaced by another pose's: solveLimbs() on the first pose's features
    // gives its limbs back exactly and leaves the trunk as it was given.
    const BodyDimensions body(1.70);
    const JointLimits limits;
    const Ptr<ConstrainedIKSkeleton> ik = ConstrainedIKSkeleton::create(body, limits);
    const int trunk_joints[] = {JOINT_PELVIS, JOINT_LUMBAR, JOINT_THORACIC, JOINT_NECK, JOINT_HEAD,
                                JOINT_L_CLAVICLE, JOINT_R_CLAVICLE};
    std::mt19937 rng(7);
    int failures = 0;
    double worst = 0;
    for (int i = 0; i < 200; ++i)
    {
        const BodyPose truth = randomFeasiblePose(body, limits, rng, 0.6);
        const BodyPose other = randomFeasiblePose(body, limits, rng, 0.6);
        BodyPose initial = truth;
        for (int j = 0; j < JOINT_COUNT; ++j)
            if (std::find(std::begin(trunk_joints), std::end(trunk_joints), j) == std::end(trunk_joints))
                initial.setRotation(j, other.rotation(j));
        const std::vector<Vec3d> features = posingFeatures(body, truth);
        const BodyPose solved = ik->solveLimbs(features, noArray(), initial);
        ASSERT_TRUE(allFinite(solved));
        EXPECT_TRUE(limits.isFeasible(solved, 1e-9));
        EXPECT_LT(norm(solved.root_position - initial.root_position), 1e-12);
        for (int j : trunk_joints)
            EXPECT_LT(rotationDistance(solved.rotation(j), initial.rotation(j)), 1e-12) << jointName(j);
        const double e = maxFeatureError(posingFeatures(body, solved), features);
        worst = std::max(worst, e);
        failures += e > 1e-9 ? 1 : 0;
    }
    EXPECT_EQ(failures, 0) << "worst feature error " << worst << " m";
    EXPECT_THROW(ik->solveLimbs(std::vector<Vec3d>(13), noArray(), BodyPose::rest(body)), cv::Exception);
}

TEST(Sportpose_ConstrainedIK, namedFeaturesAndBadInput)
{
    const BodyDimensions body;
    const Ptr<ConstrainedIKSkeleton> ik = ConstrainedIKSkeleton::create(body);
    const BodyPose rest = BodyPose::rest(body);
    std::map<String, Vec3d> named;
    named["pelvis"] = Vec3d(1, 2, 1.0);
    const BodyPose moved = ik->solve(named, rest);
    EXPECT_LT(norm(moved.root_position - Vec3d(1, 2, 1.0)), 1e-15);
    named["left_wrist"] = Vec3d(0, 0, 0);
    EXPECT_THROW(ik->solve(named, rest), cv::Exception);
    std::vector<Vec3d> t = posingFeatures(body, rest);
    t[3][1] = std::nan("");
    EXPECT_THROW(ik->solve(t, noArray(), rest), cv::Exception);
    EXPECT_THROW(ik->solve(std::vector<Vec3d>(13), noArray(), rest), cv::Exception);
    for (double above : {-0.1, std::nan("")})
    {
        ConstrainedIKSkeleton::Params p;
        p.trunk_restart_above = above;
        EXPECT_THROW(ConstrainedIKSkeleton::create(body, JointLimits(), p), cv::Exception) << above;
    }
}

TEST(Sportpose_ConstrainedIK, algorithmPersistence)
{
    BodyDimensions body(1.66);
    JointLimits limits;
    limits.setLimit(JOINT_R_KNEE, JointLimit::hinge(Vec3d(-1, 0, 0), Vec2d(0, 2.0)));
    ConstrainedIKSkeleton::Params params;
    params.swivel_samples = 36;
    params.use_floor = false;
    params.trunk_restart_above = 0.15;
    const Ptr<ConstrainedIKSkeleton> ik = ConstrainedIKSkeleton::create(body, limits, params);
    FileStorage out("ik.yml", FileStorage::WRITE | FileStorage::MEMORY);
    ik->write(out);
    FileStorage in(out.releaseAndGetString(), FileStorage::READ | FileStorage::MEMORY);
    const Ptr<ConstrainedIKSkeleton> back = ConstrainedIKSkeleton::create();
    back->read(in.root());
    EXPECT_EQ(back->getBody().toVector(), body.toVector());
    EXPECT_EQ(back->getLimits().joints[JOINT_R_KNEE].twist, Vec2d(0, 2.0));
    EXPECT_EQ(back->getParams().swivel_samples, 36);
    EXPECT_FALSE(back->getParams().use_floor);
    EXPECT_EQ(back->getParams().trunk_restart_above, 0.15);
}
