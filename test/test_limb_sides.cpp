// This file is part of sportpose. Tests of the limbs' mirror images used as starts by the fitter's choice of limb
// sides (sportpose::detail::mirroredLimbTargets, PlayerFitter::Params::choose_limb_sides).
#include <gtest/gtest.h>

#include <random>

#include "limb_sides.hpp"
#include "opencv2/sportpose/body_model.hpp"

using namespace cv;
using namespace cv::sportpose;

namespace {

const int kRoots[4] = {FEATURE_L_HIP, FEATURE_R_HIP, FEATURE_L_SHOULDER, FEATURE_R_SHOULDER};
const int kMids[4] = {FEATURE_L_KNEE, FEATURE_R_KNEE, FEATURE_L_ELBOW, FEATURE_R_ELBOW};
const int kEnds[4] = {FEATURE_L_ANKLE, FEATURE_R_ANKLE, FEATURE_L_WRIST, FEATURE_R_WRIST};

// A random body's posing features 30-50 m from a camera at the origin, and the rays through them.
void randomView(std::mt19937& rng, std::vector<Vec3d>& features, std::vector<Vec3d>& rays)
{
    std::uniform_real_distribution<double> u(-1, 1), far(30, 50);
    const Vec3d centre(5 * u(rng), far(rng), 5 * u(rng));
    features.resize(FEATURE_COUNT);
    rays.resize(FEATURE_COUNT);
    for (int f = 0; f < FEATURE_COUNT; ++f)
    {
        features[f] = centre + 0.6 * Vec3d(u(rng), u(rng), u(rng));
        rays[f] = normalize(features[f]);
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
    for (int trial = 0; trial < 50; ++trial)
    {
        std::vector<Vec3d> f, rays;
        randomView(rng, f, rays);
        const Vec3d eye(0, 0, 0);
        const Vec3d m = sportpose::detail::mirroredOnRay(eye, rays[FEATURE_L_KNEE], f[FEATURE_L_KNEE], f[FEATURE_L_HIP]);
        EXPECT_LT(offRay(m, rays[FEATURE_L_KNEE]), 1e-9);
        EXPECT_NEAR(norm(m - f[FEATURE_L_HIP]), norm(f[FEATURE_L_KNEE] - f[FEATURE_L_HIP]), 1e-9);
        const Vec3d back = sportpose::detail::mirroredOnRay(eye, rays[FEATURE_L_KNEE], m, f[FEATURE_L_HIP]);
        EXPECT_LT(norm(back - f[FEATURE_L_KNEE]), 1e-9);
        // The side swaps: the depth along the ray relative to the parent's point changes sign.
        const double before = rays[FEATURE_L_KNEE].dot(f[FEATURE_L_KNEE] - f[FEATURE_L_HIP]);
        const double after = rays[FEATURE_L_KNEE].dot(m - f[FEATURE_L_HIP]);
        EXPECT_NEAR(after, -before, 1e-9);
    }
}

TEST(Sportpose_LimbSides, targetsStayOnTheMarksRaysAndMoveOnlyWhatMayTurn)
{
    std::mt19937 rng(5);
    const std::vector<uchar> all(FEATURE_COUNT, 1), none(FEATURE_COUNT, 0);
    for (int trial = 0; trial < 30; ++trial)
    {
        std::vector<Vec3d> f, rays;
        randomView(rng, f, rays);
        const std::vector<std::vector<Vec3d> > t = sportpose::detail::mirroredLimbTargets(f, Vec3d(0, 0, 0), rays, all, all, none);
        // Every limb three ways, and both legs and both arms three ways together.
        ASSERT_EQ(t.size(), 4u * 3 + 2 * 3);
        for (const std::vector<Vec3d>& targets : t)
        {
            ASSERT_EQ(targets.size(), (size_t)FEATURE_COUNT);
            int moved = 0;
            for (int feature = 0; feature < FEATURE_COUNT; ++feature)
            {
                EXPECT_LT(offRay(targets[feature], rays[feature]), 1e-9) << "feature " << feature;
                if (norm(targets[feature] - f[feature]) > 1e-9)
                    ++moved;
            }
            EXPECT_GE(moved, 1);
            EXPECT_LE(moved, 4);
            for (int l = 0; l < 4; ++l)
                EXPECT_LT(norm(targets[kRoots[l]] - f[kRoots[l]]), 1e-12);  // the trunk never moves
        }
        // A middle joint turned keeps its distance from its root; an end turned alone, from its middle joint.
        for (int l = 0; l < 4; ++l)
        {
            const std::vector<Vec3d>& mid_turned = t[3 * l];
            EXPECT_NEAR(norm(mid_turned[kMids[l]] - f[kRoots[l]]), norm(f[kMids[l]] - f[kRoots[l]]), 1e-9);
            const std::vector<Vec3d>& end_turned = t[3 * l + 2];
            EXPECT_LT(norm(end_turned[kMids[l]] - f[kMids[l]]), 1e-12);
            EXPECT_NEAR(norm(end_turned[kEnds[l]] - f[kMids[l]]), norm(f[kEnds[l]] - f[kMids[l]]), 1e-9);
        }
    }
}

TEST(Sportpose_LimbSides, heldAndClosedJointsStayAndUnmarkedMiddlesKeepTheirEnds)
{
    std::mt19937 rng(7);
    std::vector<Vec3d> f, rays;
    randomView(rng, f, rays);
    std::vector<uchar> marked(FEATURE_COUNT, 1), may_turn(FEATURE_COUNT, 1), held(FEATURE_COUNT, 0);
    held[FEATURE_L_ANKLE] = 1;         // on the floor: the left leg turns at the knee only
    may_turn[FEATURE_R_KNEE] = 0;      // hinted: the right leg turns at the ankle only
    marked[FEATURE_L_ELBOW] = 0;       // the left arm's wrist has no middle joint to turn about
    may_turn[FEATURE_L_ELBOW] = 0;
    may_turn[FEATURE_R_ELBOW] = may_turn[FEATURE_R_WRIST] = 0;  // the right arm is the user's
    const std::vector<std::vector<Vec3d> > t = sportpose::detail::mirroredLimbTargets(f, Vec3d(0, 0, 0), rays, marked, may_turn, held);
    // Left leg: the knee turned; right leg: the ankle alone; no pair shares a change.
    ASSERT_EQ(t.size(), 2u);
    EXPECT_LT(norm(t[0][FEATURE_L_ANKLE] - f[FEATURE_L_ANKLE]), 1e-12);
    EXPECT_GT(norm(t[0][FEATURE_L_KNEE] - f[FEATURE_L_KNEE]), 1e-9);
    EXPECT_LT(norm(t[1][FEATURE_R_KNEE] - f[FEATURE_R_KNEE]), 1e-12);
    EXPECT_GT(norm(t[1][FEATURE_R_ANKLE] - f[FEATURE_R_ANKLE]), 1e-9);
    for (const std::vector<Vec3d>& targets : t)
        for (int feature : {FEATURE_L_ELBOW, FEATURE_L_WRIST, FEATURE_R_ELBOW, FEATURE_R_WRIST})
            EXPECT_LT(norm(targets[feature] - f[feature]), 1e-12);
    EXPECT_THROW(sportpose::detail::mirroredLimbTargets(f, Vec3d(0, 0, 0), std::vector<Vec3d>(3), marked, may_turn, held),
                 cv::Exception);
}
