// This file is part of sportpose. Tests of the limbs' mirror images used as starts by the fitter's choice of limb
// sides, and of what tells two fits' sides apart (detail::mirroredLimbTargets, detail::changesASide,
// FitterSettings::choose_limb_sides).
#include <gtest/gtest.h>

#include <random>

#include "fit/limb_sides.hpp"
#include "opencv2/sportpose/body_model.hpp"

using namespace cv;
using namespace cv::sportpose;
using cv::sportpose::detail::changesASide;
using cv::sportpose::detail::mirroredLimbTargets;
using cv::sportpose::detail::mirroredOnRay;

namespace {

const int kRoots[4] = {FEATURE_L_HIP, FEATURE_R_HIP, FEATURE_L_SHOULDER, FEATURE_R_SHOULDER};
const int kMids[4] = {FEATURE_L_KNEE, FEATURE_R_KNEE, FEATURE_L_ELBOW, FEATURE_R_ELBOW};
const int kEnds[4] = {FEATURE_L_ANKLE, FEATURE_R_ANKLE, FEATURE_L_WRIST, FEATURE_R_WRIST};

// A random body's posing features 30-50 m from a camera at the origin, and the rays of their marks: a little off
// the features, as a fit's features are off its marks' rays.
void randomView(std::mt19937& rng, std::vector<Vec3d>& features, std::vector<Vec3d>& rays)
{
    std::uniform_real_distribution<double> u(-1, 1), far(30, 50);
    const Vec3d centre(5 * u(rng), far(rng), 5 * u(rng));
    features.resize(FEATURE_COUNT);
    rays.resize(FEATURE_COUNT);
    for (int f = 0; f < FEATURE_COUNT; ++f)
    {
        features[f] = centre + 0.6 * Vec3d(u(rng), u(rng), u(rng));
        rays[f] = normalize(features[f] + 0.01 * Vec3d(u(rng), u(rng), u(rng)));
    }
}

double offRay(const Vec3d& p, const Vec3d& ray)
{
    return norm(p - ray.dot(p) * ray);
}

}  // namespace

TEST(Sportpose_LimbSides, mirrorOnTheRayKeepsTheDistanceToItsParentAndUndoesItself)
{
    std::mt19937 rng(3);
    const Vec3d eye(0, 0, 0);
    for (int trial = 0; trial < 50; ++trial)
    {
        std::vector<Vec3d> f, rays;
        randomView(rng, f, rays);
        const Vec3d ray = rays[FEATURE_L_KNEE], hip = f[FEATURE_L_HIP];
        const Vec3d knee = ray.dot(f[FEATURE_L_KNEE]) * ray;  // on the ray
        const Vec3d m = mirroredOnRay(eye, ray, knee, hip);
        EXPECT_LT(offRay(m, ray), 1e-9);
        EXPECT_NEAR(norm(m - hip), norm(knee - hip), 1e-9);
        EXPECT_LT(norm(mirroredOnRay(eye, ray, m, hip) - knee), 1e-9);
        // The side swaps: the depth along the ray relative to the parent's point changes sign.
        EXPECT_NEAR(ray.dot(m - hip), -ray.dot(knee - hip), 1e-9);
    }
}

TEST(Sportpose_LimbSides, targetsTurnEachLimbThreeWaysAndThePairsAlike)
{
    std::mt19937 rng(5);
    const std::vector<uchar> all(FEATURE_COUNT, 1), none(FEATURE_COUNT, 0);
    for (int trial = 0; trial < 30; ++trial)
    {
        std::vector<Vec3d> f, rays;
        randomView(rng, f, rays);
        const std::vector<std::vector<Vec3d> > t = mirroredLimbTargets(f, Vec3d(0, 0, 0), rays, all, all, none);
        // Every limb three ways (its middle joint, both joints, its end), then both legs and both arms three ways.
        ASSERT_EQ(t.size(), 4u * 3 + 2 * 3);
        for (const std::vector<Vec3d>& targets : t)
        {
            ASSERT_EQ(targets.size(), (size_t)FEATURE_COUNT);
            for (int f_ : {FEATURE_PELVIS, FEATURE_HEAD, FEATURE_L_HIP, FEATURE_R_HIP, FEATURE_L_SHOULDER,
                           FEATURE_R_SHOULDER})
                EXPECT_LT(norm(targets[f_] - f[f_]), 1e-12);  // the trunk never moves
        }
        for (int l = 0; l < 4; ++l)
        {
            const Vec3d mid_ray = rays[kMids[l]], end_ray = rays[kEnds[l]];
            const Vec3d root = f[kRoots[l]], mid = f[kMids[l]], end = f[kEnds[l]];
            // The middle joint turned: on its ray, on the other side of its root's point of it; the end moved
            // along its own ray as far as the middle joint moved along it (its depth kept relative to it).
            const std::vector<Vec3d>& mid_turned = t[3 * l];
            EXPECT_LT(offRay(mid_turned[kMids[l]], mid_ray), 1e-9);
            EXPECT_NEAR(mid_ray.dot(mid_turned[kMids[l]] - root), -mid_ray.dot(mid - root), 1e-9);
            EXPECT_NEAR(end_ray.dot(mid_turned[kEnds[l]] - end), end_ray.dot(mid_turned[kMids[l]] - mid), 1e-9);
            EXPECT_LT(offRay(mid_turned[kEnds[l]] - end, end_ray), 1e-9);  // moved along its ray only
            // Both turned: the end on its ray, mirrored about the middle joint's new place.
            const std::vector<Vec3d>& both = t[3 * l + 1];
            EXPECT_LT(norm(both[kMids[l]] - mid_turned[kMids[l]]), 1e-12);
            EXPECT_LT(offRay(both[kEnds[l]], end_ray), 1e-9);
            EXPECT_NEAR(end_ray.dot(both[kEnds[l]] - both[kMids[l]]),
                        -end_ray.dot(mid_turned[kEnds[l]] - both[kMids[l]]), 1e-9);
            // The end alone: the middle joint stays, the end swaps sides about it.
            const std::vector<Vec3d>& end_turned = t[3 * l + 2];
            EXPECT_LT(norm(end_turned[kMids[l]] - mid), 1e-12);
            EXPECT_NEAR(end_ray.dot(end_turned[kEnds[l]] - mid), -end_ray.dot(end - mid), 1e-9);
            // Nothing else moves in a single limb's change.
            for (int kind = 0; kind < 3; ++kind)
                for (int other = 0; other < 4; ++other)
                {
                    if (other == l)
                        continue;
                    for (int j : {kMids[other], kEnds[other]})
                        EXPECT_LT(norm(t[3 * l + kind][j] - f[j]), 1e-12);
                }
        }
        // A pair is its two limbs' single changes of the same kind together.
        for (int pair = 0; pair < 2; ++pair)
            for (int kind = 0; kind < 3; ++kind)
            {
                const std::vector<Vec3d>& together = t[12 + 3 * pair + kind];
                for (int l : {2 * pair, 2 * pair + 1})
                    for (int j : {kMids[l], kEnds[l]})
                        EXPECT_LT(norm(together[j] - t[3 * l + kind][j]), 1e-12);
            }
    }
}

TEST(Sportpose_LimbSides, heldClosedAndUnmarkedJointsStay)
{
    std::mt19937 rng(7);
    std::vector<Vec3d> f, rays;
    randomView(rng, f, rays);
    std::vector<uchar> marked(FEATURE_COUNT, 1), may_turn(FEATURE_COUNT, 1), held(FEATURE_COUNT, 0);
    held[FEATURE_L_ANKLE] = 1;      // on the floor: the left leg turns at the knee only, the ankle staying
    may_turn[FEATURE_R_KNEE] = 0;   // hinted: the right leg turns at the ankle only
    marked[FEATURE_L_ELBOW] = 0;    // the left wrist has no middle joint to turn about, the elbow no ray
    marked[FEATURE_R_WRIST] = 0;    // the right elbow turns alone; its unmarked wrist stays
    const std::vector<std::vector<Vec3d> > t = mirroredLimbTargets(f, Vec3d(0, 0, 0), rays, marked, may_turn, held);
    // Left leg: the knee; right leg: the ankle alone; right arm: the elbow; no pair shares a change.
    ASSERT_EQ(t.size(), 3u);
    EXPECT_GT(norm(t[0][FEATURE_L_KNEE] - f[FEATURE_L_KNEE]), 1e-9);
    EXPECT_LT(norm(t[0][FEATURE_L_ANKLE] - f[FEATURE_L_ANKLE]), 1e-12);
    EXPECT_LT(norm(t[1][FEATURE_R_KNEE] - f[FEATURE_R_KNEE]), 1e-12);
    EXPECT_GT(norm(t[1][FEATURE_R_ANKLE] - f[FEATURE_R_ANKLE]), 1e-9);
    EXPECT_GT(norm(t[2][FEATURE_R_ELBOW] - f[FEATURE_R_ELBOW]), 1e-9);
    for (const std::vector<Vec3d>& targets : t)
        for (int feature : {FEATURE_L_ELBOW, FEATURE_L_WRIST, FEATURE_R_WRIST})
            EXPECT_LT(norm(targets[feature] - f[feature]), 1e-12);
    EXPECT_THROW(mirroredLimbTargets(f, Vec3d(0, 0, 0), std::vector<Vec3d>(3), marked, may_turn, held), cv::Exception);
}

TEST(Sportpose_LimbSides, aSideChangesOnlyWhereAJointCrossesItsParentsPointOfItsRay)
{
    std::mt19937 rng(11);
    const Vec3d eye(0, 0, 0);
    const std::vector<uchar> all(FEATURE_COUNT, 1), none(FEATURE_COUNT, 0);
    const double tolerance = 0.02;
    for (int trial = 0; trial < 30; ++trial)
    {
        std::vector<Vec3d> f, rays;
        randomView(rng, f, rays);
        // Each joint on its ray, at least 5 cm from its parent's point of it, so that every mirror image turns.
        for (int l = 0; l < 4; ++l)
            for (int j : {kMids[l], kEnds[l]})
            {
                const int parent = j == kMids[l] ? kRoots[l] : kMids[l];
                const double about = rays[j].dot(f[parent]);
                double along = rays[j].dot(f[j]) - about;
                if (std::abs(along) < 0.05)
                    along = along < 0 ? -0.05 : 0.05;
                f[j] = (about + along) * rays[j];
            }
        EXPECT_FALSE(changesASide(f, f, rays, all, tolerance));
        // Joint j put `along` metres beyond its parent's point of its ray.
        auto placed = [&](std::vector<Vec3d> p, int j, int parent, double along) {
            p[j] = (rays[j].dot(p[parent]) + along) * rays[j];
            return p;
        };
        for (int l = 0; l < 4; ++l)
        {
            std::vector<uchar> only_mid = none, only_end = none, not_this_limb = all;
            only_mid[kMids[l]] = only_end[kEnds[l]] = 1;
            not_this_limb[kMids[l]] = not_this_limb[kEnds[l]] = 0;
            // Across the parent's point, but within the tolerance on one side: no side changed, in either order.
            const std::vector<Vec3d> near = placed(f, kMids[l], kRoots[l], 0.015);
            const std::vector<Vec3d> near_other = placed(f, kMids[l], kRoots[l], -0.015);
            const std::vector<Vec3d> beyond = placed(f, kMids[l], kRoots[l], -0.3);
            EXPECT_FALSE(changesASide(near, near_other, rays, only_mid, tolerance)) << "limb " << l;
            EXPECT_FALSE(changesASide(near, beyond, rays, only_mid, tolerance)) << "limb " << l;
            EXPECT_FALSE(changesASide(beyond, near, rays, only_mid, tolerance)) << "limb " << l;
            // Beyond the tolerance on both sides: changed.
            const std::vector<Vec3d> clear = placed(f, kMids[l], kRoots[l], 0.03);
            const std::vector<Vec3d> clear_other = placed(f, kMids[l], kRoots[l], -0.03);
            EXPECT_TRUE(changesASide(clear, clear_other, rays, only_mid, tolerance)) << "limb " << l;
            EXPECT_TRUE(changesASide(clear_other, clear, rays, only_mid, tolerance)) << "limb " << l;
            // The middle joint mirrored about its root: a side changed, seen only where the limb may turn.
            std::vector<Vec3d> mid_turned = f;
            mid_turned[kMids[l]] = mirroredOnRay(eye, rays[kMids[l]], f[kMids[l]], f[kRoots[l]]);
            EXPECT_TRUE(changesASide(f, mid_turned, rays, all, tolerance)) << "limb " << l;
            EXPECT_TRUE(changesASide(f, mid_turned, rays, only_mid, tolerance)) << "limb " << l;
            EXPECT_FALSE(changesASide(f, mid_turned, rays, not_this_limb, tolerance)) << "limb " << l;
            // The end alone mirrored about its middle joint: the same, for the end.
            std::vector<Vec3d> end_turned = f;
            end_turned[kEnds[l]] = mirroredOnRay(eye, rays[kEnds[l]], f[kEnds[l]], f[kMids[l]]);
            EXPECT_TRUE(changesASide(f, end_turned, rays, all, tolerance)) << "limb " << l;
            EXPECT_TRUE(changesASide(end_turned, f, rays, only_end, tolerance)) << "limb " << l;
            EXPECT_FALSE(changesASide(f, end_turned, rays, only_mid, tolerance)) << "limb " << l;
            EXPECT_FALSE(changesASide(f, end_turned, rays, none, tolerance)) << "limb " << l;
        }
    }
    std::vector<Vec3d> f, rays;
    randomView(rng, f, rays);
    EXPECT_THROW(changesASide(std::vector<Vec3d>(3), f, rays, all, tolerance), cv::Exception);
    EXPECT_THROW(changesASide(f, f, rays, std::vector<uchar>(2, 1), tolerance), cv::Exception);
}
