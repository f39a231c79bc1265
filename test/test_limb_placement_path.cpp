// This file is part of sportpose. Tests of the joint choice of limb roots over key-frames (limb_placement_path).
#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "fit/limb_placement_path.hpp"

using namespace cv;
using namespace cv::sportpose::detail;

namespace {

LimbPlacement placement(const Vec3d& mid, const Vec3d& end, double cost, int root = 0)
{
    LimbPlacement p;
    p.has_mid = p.has_end = true;
    p.mid = mid, p.end = end;
    p.limit_cost = cost;
    p.mid_root = p.end_root = root;
    return p;
}

// The cost the dynamic programme minimises, for one choice per key-frame.
double pathCost(const std::vector<std::vector<LimbPlacement> >& kfs, const std::vector<int>& pick, double smoothness)
{
    double c = 0;
    for (size_t k = 0; k < kfs.size(); ++k)
    {
        const LimbPlacement& p = kfs[k][pick[k]];
        c += p.limit_cost + p.prior_cost;
        if (k > 0)
        {
            const LimbPlacement& q = kfs[k - 1][pick[k - 1]];
            c += smoothness * (norm(p.mid - q.mid) + norm(p.end - q.end));
        }
    }
    return c;
}

}  // namespace

TEST(Sportpose_LimbPlacementPath, isTheLeastCostPathOfAllChoices)
{
    // Against enumeration of every combination, on random placements.
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-0.5, 0.5), cost(0.0, 0.2);
    std::uniform_int_distribution<int> count(1, 4);
    for (int trial = 0; trial < 50; ++trial)
    {
        std::vector<std::vector<LimbPlacement> > kfs(6);
        for (auto& kf : kfs)
            for (int i = count(rng); i > 0; --i)
            {
                kf.push_back(placement(Vec3d(u(rng), u(rng), u(rng)), Vec3d(u(rng), u(rng), u(rng)), cost(rng)));
                kf.back().prior_cost = trial % 3 ? cost(rng) : 0.0;  // the pose prior's cost counts as the limits'
            }
        const double smoothness = trial % 2 ? 1.0 : 0.3;
        const std::vector<int> pick = smoothestLimbPlacements(kfs, smoothness);
        ASSERT_EQ(pick.size(), kfs.size());
        double best = 1e300;
        std::vector<int> index(kfs.size(), 0);
        for (;;)
        {
            best = std::min(best, pathCost(kfs, index, smoothness));
            size_t k = 0;
            while (k < kfs.size() && ++index[k] == (int)kfs[k].size())
                index[k++] = 0;
            if (k == kfs.size())
                break;
        }
        for (size_t k = 0; k < kfs.size(); ++k)
            ASSERT_TRUE(pick[k] >= 0 && pick[k] < (int)kfs[k].size());
        EXPECT_NEAR(pathCost(kfs, pick, smoothness), best, 1e-12) << "trial " << trial;
    }
}

TEST(Sportpose_LimbPlacementPath, aMovingLimbKeepsItsSideWhereSingleKeyframesWouldFlip)
{
    // A knee swinging forwards; its mirror image in depth is as feasible, and on every third key-frame the noise
    // makes the mirror look slightly better to the limits alone.
    std::vector<std::vector<LimbPlacement> > kfs;
    for (int k = 0; k < 9; ++k)
    {
        const double a = 0.1 * k;
        const Vec3d mid(0.05 * k, 0.3 * std::sin(a), -0.4 * std::cos(a)), end(0.05 * k, 0.0, -0.8);
        const Vec3d mirror_mid(mid[0], -mid[1], mid[2]);
        const bool noisy = k % 3 == 1;
        kfs.push_back({placement(mid, end, noisy ? 0.01 : 0.0, 0), placement(mirror_mid, end, noisy ? 0.0 : 0.01, 1)});
    }
    const std::vector<int> alone = smoothestLimbPlacements(kfs, 0.0);
    const std::vector<int> joint = smoothestLimbPlacements(kfs, 1.0);
    for (int k = 0; k < 9; ++k)
    {
        EXPECT_EQ(alone[k], k % 3 == 1 ? 1 : 0) << k;
        EXPECT_EQ(kfs[k][joint[k]].mid_root, 0) << k;
    }
}

TEST(Sportpose_LimbPlacementPath, aKeyframeWithoutPlacementsSplitsThePath)
{
    const Vec3d o(0, 0, 0), far(1, 0, 0);
    // Before the gap the far placement is cheaper; after it the near one. Without the gap the travel would tie them.
    std::vector<std::vector<LimbPlacement> > kfs = {
        {placement(o, o, 0.5), placement(far, far, 0.0)}, {}, {placement(o, o, 0.0), placement(far, far, 0.5)}};
    const std::vector<int> pick = smoothestLimbPlacements(kfs, 10.0);
    EXPECT_EQ(pick, (std::vector<int>{1, -1, 0}));
    EXPECT_TRUE(smoothestLimbPlacements({}, 1.0).empty());
    EXPECT_THROW(smoothestLimbPlacements(kfs, -1.0), cv::Exception);
}

TEST(Sportpose_LimbPlacementPath, thePosePriorsCostDecidesWhereTheLimitsAndTravelTie)
{
    // Two mirror images equally far from the previous and next key-frames' placement and both within the limits:
    // only the prior's cost tells them apart.
    std::vector<std::vector<LimbPlacement> > kfs(3);
    kfs[0] = {placement(Vec3d(0, 0, -0.3), Vec3d(0, 0, -0.6), 0.0)};
    kfs[1] = {placement(Vec3d(0.1, 0, -0.3), Vec3d(0.2, 0, -0.6), 0.0, 0),
              placement(Vec3d(-0.1, 0, -0.3), Vec3d(-0.2, 0, -0.6), 0.0, 1)};
    kfs[2] = {placement(Vec3d(0, 0, -0.3), Vec3d(0, 0, -0.6), 0.0)};
    for (int unlikely = 0; unlikely < 2; ++unlikely)
    {
        kfs[1][0].prior_cost = unlikely == 0 ? 0.05 : 0.0;
        kfs[1][1].prior_cost = unlikely == 1 ? 0.05 : 0.0;
        EXPECT_EQ(smoothestLimbPlacements(kfs, 1.0)[1], 1 - unlikely);
    }
}

TEST(Sportpose_LimbPlacementPath, costsThatOverflowStillGiveAChoice)
{
    // Every path infinitely costly (a prior's weight times its cap overflowing): each key-frame still gets one of
    // its placements, never an index outside them.
    std::vector<std::vector<LimbPlacement> > kfs(4);
    for (auto& kf : kfs)
        for (int i = 0; i < 2; ++i)
        {
            kf.push_back(placement(Vec3d(0.1 * i, 0, -0.3), Vec3d(0.2 * i, 0, -0.6), 0.0, i));
            kf.back().prior_cost = std::numeric_limits<double>::infinity();
        }
    const std::vector<int> pick = smoothestLimbPlacements(kfs, 1.0);
    ASSERT_EQ(pick.size(), kfs.size());
    for (int p : pick)
        EXPECT_TRUE(p == 0 || p == 1) << p;
    EXPECT_THROW(smoothestLimbPlacements(kfs, std::numeric_limits<double>::infinity()), cv::Exception);
}
