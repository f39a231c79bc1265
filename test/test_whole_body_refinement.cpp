// This file is part of sportpose. Tests of PlayerFitter's whole-body refinement (Params::refine_whole_body) on
// synthetic truth: what it keeps (exact fits, limits, floor) and what it is for (a trunk unlike the table's).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <functional>

#include <opencv2/sportpose/player_fitter.hpp>

#include "refinement/whole_body_refinement.hpp"
#include "synthetic_players.hpp"
#include "test_budget.hpp"

using namespace cv;
using namespace cv::sportpose;
using namespace sportpose_test;

namespace {

// `n` key-frames of one player (stature unknown), its trunk segments scaled by `trunk_scale` against the table
// and then its widths (pelvis, shoulders) by `width_scale`, marked with `noise_px`, hints beyond `hint_m` and
// contacts within `contact_m` of the sole height. The key-frames are 10 s apart: the poses are placed anywhere on a
// 20 m square, and the root motion prior (Params::root_acceleration_sigma) must not read that as a teleport.
SyntheticPlayer makeScene(std::mt19937& rng, int n, double trunk_scale, double noise_px, double contact_m,
                          double hint_m = 0.03, double width_scale = 1.0)
{
    SyntheticPlayer s;
    s.body = BodyDimensions(uniform(rng, 1.6, 1.9));
    for (double BodyDimensions::*m : {&BodyDimensions::pelvis_width, &BodyDimensions::lumbar, &BodyDimensions::thoracic,
                                      &BodyDimensions::sternum, &BodyDimensions::clavicle})
        s.body.*m *= trunk_scale;
    for (double BodyDimensions::*m :
         {&BodyDimensions::pelvis_width, &BodyDimensions::sc_width, &BodyDimensions::clavicle})
        s.body.*m *= width_scale;
    const JointLimits limits;
    s.player.id = "p";
    PinholeCamera camera;
    for (int k = 0; k < n; ++k)
    {
        s.poses.push_back(rigidTrunkPose(s.body, limits, rng, 0.4, 8 * CV_PI / 180));
        if (k == 0)
            camera = cameraOnPlayer(s.poses[0].root_position, s.body.stature(), uniform(rng, 200, 300), rng);
        s.player.keyframes.push_back(markPlayer(s.body, s.poses[k], camera, 250 * k, noise_px, hint_m, contact_m, rng));
    }
    KeyframeCamera kc;
    kc.camera = camera;
    s.cameras.cameras.push_back(kc);
    return s;
}

double median(std::vector<double> v)
{
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
}

// Root-relative joint errors (mm) of every key-frame of a fit.
void rootRelativeErrors(const PlayerFit& fit, const SyntheticPlayer& s, std::vector<double>& mm)
{
    for (size_t k = 0; k < fit.keyframes.size(); ++k)
    {
        ASSERT_TRUE(fit.keyframes[k].ok) << fit.keyframes[k].failure;
        const std::vector<Vec3d> truth = posingFeatures(s.body, s.poses[k]);
        const std::vector<Vec3d>& f = fit.keyframes[k].features;
        for (int j = 0; j < FEATURE_COUNT; ++j)
            mm.push_back(1000 * norm((f[j] - f[FEATURE_PELVIS]) - (truth[j] - truth[FEATURE_PELVIS])));
    }
}

}  // namespace

TEST(Sportpose_PlayerFitter, wholeBodyRefinementKeepsANoiseFreeFitNearlyExact)
{
    // The sequence is exact on noise-free marks of a table body (test_player_fitter.cpp); the refinement's prior
    // pulls towards that start, so the pose stays there up to the LM's tolerance. The upright prior, which biases
    // exact marks of a tilted trunk, is off (its own test below).
    std::mt19937 rng(41);
    const Ptr<PlayerFitter> fitter = createFitter(exactMarksParams());
    for (int trial = 0; trial < 3; ++trial)
    {
        SyntheticPlayer s = makeScene(rng, 3, 1.0, 0.0, 1e-6, 1e-6);
        s.player.stature = s.body.stature();
        const PlayerFit fit = fitter->fit(s.player, s.cameras);
        for (size_t k = 0; k < fit.keyframes.size(); ++k)
        {
            ASSERT_TRUE(fit.keyframes[k].ok) << fit.keyframes[k].failure;
            const std::vector<Vec3d> truth = posingFeatures(s.body, s.poses[k]);
            // Root-relative: along the line of sight a telephoto view leaves the whole body a flat valley.
            const std::vector<Vec3d>& f = fit.keyframes[k].features;
            double worst = 0;
            for (int j = 0; j < FEATURE_COUNT; ++j)
                worst = std::max(worst, norm((f[j] - f[FEATURE_PELVIS]) - (truth[j] - truth[FEATURE_PELVIS])));
            EXPECT_LT(worst, 0.005) << "trial " << trial << " key-frame " << k;
            EXPECT_LT(norm(f[FEATURE_PELVIS] - truth[FEATURE_PELVIS]), 0.1) << "trial " << trial << " key-frame " << k;
            EXPECT_LT(fit.keyframes[k].reprojection_px, 0.05) << "trial " << trial << " key-frame " << k;
        }
    }
}

TEST(Sportpose_PlayerFitter, uprightPriorOnlyStraightensWhatTheMarksHardlySee)
{
    // With Params::upright_sigma_deg, noise-free marks: the trunk may come out nearer upright than the truth (the
    // prior's bias, where the marks hardly see the lean), not further from it (within half a degree: the whole
    // body moves with the trunk), and the marks stay explained.
    std::mt19937 rng(46);
    FitterSettings p = exactMarksParams();  // the upright prior alone
    p.upright_sigma_deg = 25;
    const Ptr<PlayerFitter> fitter = createFitter(p);
    auto tilt = [](const BodyDimensions& body, const BodyPose& pose) {
        const BodyKinematics kin = forwardKinematics(body, pose);
        const Vec3d up = normalize(kin.positions[JOINT_NECK] - kin.positions[JOINT_PELVIS]);
        return std::acos(std::min(1.0, up[2]));
    };
    for (int trial = 0; trial < trials(2); ++trial)
    {
        SyntheticPlayer s = makeScene(rng, 3, 1.0, 0.0, 1e-6, 1e-6);
        s.player.stature = s.body.stature();
        const PlayerFit fit = fitter->fit(s.player, s.cameras);
        for (size_t k = 0; k < fit.keyframes.size(); ++k)
        {
            ASSERT_TRUE(fit.keyframes[k].ok) << fit.keyframes[k].failure;
            EXPECT_LT(tilt(fit.body, fit.keyframes[k].pose), tilt(s.body, s.poses[k]) + 0.01)
                << "trial " << trial << " key-frame " << k;
            EXPECT_LT(fit.keyframes[k].reprojection_px, 0.1) << "trial " << trial << " key-frame " << k;
        }
    }
}

TEST(Sportpose_PlayerFitter, wholeBodyRefinementKeepsLimitsAndFloor)
{
    // Property: whatever the marks, the refined poses are feasible and nothing is below the floor.
    std::mt19937 rng(42);
    const Ptr<PlayerFitter> fitter = createFitter();
    const JointLimits limits;
    int checked = 0;
    const int n_trials = trials(2);
    for (int trial = 0; trial < n_trials; ++trial)
    {
        const SyntheticPlayer s = makeScene(rng, 3, uniform(rng, 0.8, 1.1), 3.0, 0.05);
        const PlayerFit fit = fitter->fit(s.player, s.cameras);
        for (const PlayerKeyframeFit& f : fit.keyframes)
        {
            if (!f.ok)
                continue;
            EXPECT_TRUE(limits.isFeasible(f.pose, 1e-6)) << "trial " << trial << " frame " << f.frame;
            for (const Vec3d& p : forwardKinematics(fit.body, f.pose).floor_points)
                EXPECT_GE(p[2], -1e-9) << "trial " << trial << " frame " << f.frame;
            for (double r : f.residuals_px)
                EXPECT_FALSE(r > 50) << "trial " << trial << " frame " << f.frame;
            ++checked;
        }
    }
    EXPECT_GE(checked, 2 * n_trials);
}

TEST(Sportpose_PlayerFitter, wholeBodyRefinementHelpsATrunkUnlikeTheTable)
{
    // What the refinement is for: a trunk a fifth smaller than the table's (as the CMU and Bandai skeletons'
    // are), under a telephoto lens, 1.5 px noise, hints and contacts. The sequence fits the trunk rigidly with the
    // table's shape, which puts it off in turn and depth; the refinement lets every mark and the contacts decide.
    // Two fits of each player: minutes under the sanitizers, which KeepsLimitsAndFloor's run of the same code
    // covers; the comparison runs in the Release suite (scripts/test sets SPORTPOSE_LONG_TESTS there).
    if (!longTests())
        GTEST_SKIP() << "an accuracy comparison; set SPORTPOSE_LONG_TESTS=1 to run it";
    std::mt19937 rng(43);
    const Ptr<PlayerFitter> refined = createFitter(), sequence = createFitter([] {
        FitterSettings p;
        p.refine_whole_body = false;
        return p;
    }());
    std::vector<double> refined_mm, sequence_mm;
    for (int trial = 0; trial < 2; ++trial)
    {
        const SyntheticPlayer s = makeScene(rng, 3, 0.8, 1.5, 0.05);
        rootRelativeErrors(refined->fit(s.player, s.cameras), s, refined_mm);
        rootRelativeErrors(sequence->fit(s.player, s.cameras), s, sequence_mm);
    }
    std::printf("root-relative joint error, median: %.1f mm refined, %.1f mm sequence only\n", median(refined_mm),
                median(sequence_mm));
    // Measured: 64.9 mm refined, 132.5 mm for the sequence alone.
    EXPECT_LT(median(refined_mm), 0.75 * median(sequence_mm));
}

// The angle (degrees) between the fitted and the true line from the right to the left shoulder, every key-frame.
void shoulderLineErrors(const PlayerFit& fit, const SyntheticPlayer& s, std::vector<double>& deg)
{
    for (size_t k = 0; k < fit.keyframes.size(); ++k)
    {
        ASSERT_TRUE(fit.keyframes[k].ok) << fit.keyframes[k].failure;
        const std::vector<Vec3d> truth = posingFeatures(s.body, s.poses[k]);
        const std::vector<Vec3d>& f = fit.keyframes[k].features;
        const Vec3d a = normalize(f[FEATURE_L_SHOULDER] - f[FEATURE_R_SHOULDER]);
        const Vec3d b = normalize(truth[FEATURE_L_SHOULDER] - truth[FEATURE_R_SHOULDER]);
        deg.push_back(std::acos(std::max(-1.0, std::min(1.0, a.dot(b)))) * 180 / CV_PI);
    }
}

TEST(Sportpose_PlayerFitter, looseWidthsLetANarrowBodyFaceTheWayItFaces)
{
    // A body whose hips and shoulders are 30 % narrower than the table's (as the motion-capture rigs' are,
    // doc/accuracy.md): with the widths held as firmly as the limbs, the fit turns the trunk to make the table's
    // widths look as narrow as the marks; Params::width_sigma (0.20) lets the widths follow the marks instead.
    if (!longTests())
        GTEST_SKIP() << "an accuracy comparison; set SPORTPOSE_LONG_TESTS=1 to run it";
    std::mt19937 rng(47);
    FitterSettings tight;
    tight.width_sigma = tight.proportion_sigma;
    const Ptr<PlayerFitter> loose = createFitter(), held = createFitter(tight);
    std::vector<double> loose_mm, held_mm, loose_deg, held_deg;
    for (int trial = 0; trial < 2; ++trial)
    {
        const SyntheticPlayer s = makeScene(rng, 3, 1.0, 1.5, 0.05, 0.03, 0.7);
        const PlayerFit a = loose->fit(s.player, s.cameras), b = held->fit(s.player, s.cameras);
        rootRelativeErrors(a, s, loose_mm);
        rootRelativeErrors(b, s, held_mm);
        shoulderLineErrors(a, s, loose_deg);
        shoulderLineErrors(b, s, held_deg);
    }
    std::printf("median root-relative joint error %.1f / %.1f mm, shoulder line %.1f / %.1f deg (width_sigma 0.20 / "
                "0.08)\n", median(loose_mm), median(held_mm), median(loose_deg), median(held_deg));
    // Measured: shoulder line 13.8 / 19.3 deg, joints 47.2 / 44.8 mm. The held widths place these synthetic joints
    // a little better, while on the 19 motion-capture clips the loose widths are ahead (seed 1: 73.2 against 78.0 mm
    // rr-MPJPE with 0.08, doc/accuracy.md). The turn is what the widths are for; the joints must not pay much for it.
    EXPECT_LT(median(loose_deg), median(held_deg));
    EXPECT_LT(median(loose_mm), 1.15 * median(held_mm));
}

namespace {

// The refinement's starting cost (no iteration) of one key-frame at its exact pose, its marks moved by @p move,
// as a user's marks ([0]) and as a proposed key-frame's ([1]), under options @p o.
std::array<double, 2> startingCosts(unsigned seed, const std::function<void(ScenePlayerKeyframe&)>& move,
                                    cv::sportpose::detail::WholeBodyOptions o)
{
    std::mt19937 rng(seed);
    const BodyDimensions body(1.8);
    const JointLimits limits;
    const BodyPose pose = rigidTrunkPose(body, limits, rng, 0.4, 0.1);
    const PinholeCamera camera = cameraOnPlayer(pose.root_position, body.stature(), 250, rng);
    ScenePlayerKeyframe marks = markPlayer(body, pose, camera, 0, 0.0, 1e9, -1, rng);
    move(marks);
    o.fit_body = false;
    o.max_iterations = 0;
    o.start_on_contacts = false;
    std::array<double, 2> cost;
    for (int proposed = 0; proposed < 2; ++proposed)
    {
        marks.proposed = proposed != 0;
        std::vector<cv::sportpose::detail::WholeBodyKeyframe> kfs(1);
        kfs[0].marks = &marks;
        kfs[0].camera = camera;
        kfs[0].pose = pose;
        BodyDimensions b = body;
        cost[proposed] = cv::sportpose::detail::refineWholeBody(kfs, b, limits, o).initial_cost;
    }
    return cost;
}

}  // namespace

TEST(Sportpose_WholeBodyRefinement, proposedMarksWeighLessByTheirNoise)
{
    // A key-frame's marks a tool proposed (ScenePlayerKeyframe::proposed) are read with a larger noise: every mark 1 px
    // off the exact pose costs 0.5 (1 / sigma)^2 per mark as the user's, a quarter of it with twice the noise.
    cv::sportpose::detail::WholeBodyOptions o;
    o.point_sigma_px = 2.0;
    o.proposed_sigma_scale = 2.0;
    const std::array<double, 2> cost = startingCosts(61, [](ScenePlayerKeyframe& marks) {
        for (Point2d& p : marks.keypoints)
            p.x += 1.0;
    }, o);
    EXPECT_NEAR(cost[0], 0.5 * FEATURE_COUNT / 4.0, 1e-3);
    EXPECT_NEAR(cost[1], 0.5 * FEATURE_COUNT / 16.0, 1e-3);
}

TEST(Sportpose_WholeBodyRefinement, proposedMarksCostHubersLossBeyondItsThreshold)
{
    // One mark 40 px off an exact pose. A user's mark under squares costs 0.5 (40 / 2)^2; a proposed key-frame's,
    // read with twice the noise and under Huber's loss of threshold 3 (its units), costs 0.5 (2 * 3 * 10 - 3^2): a
    // detector's wrong point pulls with a bounded force.
    cv::sportpose::detail::WholeBodyOptions o;
    o.point_sigma_px = 2.0;
    o.proposed_sigma_scale = 2.0;
    o.proposed_reprojection_huber = 3.0;
    const std::array<double, 2> cost =
        startingCosts(62, [](ScenePlayerKeyframe& marks) { marks.keypoints[FEATURE_L_WRIST].y += 40.0; }, o);
    EXPECT_NEAR(cost[0], 0.5 * 20 * 20, 1e-3);
    EXPECT_NEAR(cost[1], 0.5 * (2 * 3 * 10 - 9), 1e-3);
}

TEST(Sportpose_WholeBodyRefinement, levelledFootFacesTheShanksHeadingOnTheFloorPlane)
{
    RNG rng(11);
    int levelled = 0;
    for (int trial = 0; trial < 200; ++trial)
    {
        const Vec3d rvec(rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0));
        Matx33d world_R_knee;
        Rodrigues(rvec, world_R_knee);
        Vec4d q;
        if (!cv::sportpose::detail::levelFootRotation(world_R_knee, q))
            continue;
        ++levelled;
        EXPECT_NEAR(norm(q), 1.0, 1e-12);
        EXPECT_GE(q[0], 0.0) << "the angle in [0, pi]";
        // The foot's frame in the world: its Z vertical, its Y along the shank's forward axis seen from above.
        Matx33d knee_R_foot;
        Rodrigues(rvecFromQuaternion(q), knee_R_foot);
        const Matx33d world_R_foot = world_R_knee * knee_R_foot;
        const Vec3d up(world_R_foot(0, 2), world_R_foot(1, 2), world_R_foot(2, 2));
        EXPECT_LT(norm(up - Vec3d(0, 0, 1)), 1e-9) << "trial " << trial;
        const Vec3d forward = world_R_knee * Vec3d(0, 1, 0);
        const Vec3d foot_forward(world_R_foot(0, 1), world_R_foot(1, 1), world_R_foot(2, 1));
        const Vec3d heading = normalize(Vec3d(forward[0], forward[1], 0));
        EXPECT_LT(norm(foot_forward - heading), 1e-9) << "trial " << trial;
    }
    EXPECT_GT(levelled, 190);
    Vec4d q;
    EXPECT_FALSE(cv::sportpose::detail::levelFootRotation(Matx33d(1, 0, 0, 0, 0, -1, 0, 1, 0), q))
        << "a shank whose forward axis is vertical has no heading";
}

TEST(Sportpose_WholeBodyRefinement, toleranceStopsWhereFiveIterationsHardlyLowerTheCost)
{
    // Four key-frames marked with 2 px of noise, each started from the rest pose at its true root. Without a tolerance
    // the LM runs until a single step hardly lowers the cost; with one, it stops where five iterations lower the cost
    // by less than that share of it: sooner, and at nearly the same cost.
    std::mt19937 rng(71);
    const BodyDimensions body(1.8);
    const JointLimits limits;
    PinholeCamera camera;
    std::vector<ScenePlayerKeyframe> marks;
    std::vector<BodyPose> starts;
    for (int k = 0; k < 4; ++k)
    {
        const BodyPose pose = rigidTrunkPose(body, limits, rng, 0.4, 0.1);
        if (k == 0)
            camera = cameraOnPlayer(pose.root_position, body.stature(), 250, rng);
        marks.push_back(markPlayer(body, pose, camera, 5 * k, 2.0, 1e9, -1, rng));
        BodyPose start = BodyPose::rest(body);
        start.root_position = pose.root_position;
        starts.push_back(start);
    }
    auto refine = [&](double tolerance) {
        cv::sportpose::detail::WholeBodyOptions o;
        o.fit_body = false;
        o.start_on_contacts = false;
        o.tolerance = tolerance;
        std::vector<cv::sportpose::detail::WholeBodyKeyframe> kfs(marks.size());
        for (size_t k = 0; k < kfs.size(); ++k)
        {
            kfs[k].marks = &marks[k];
            kfs[k].camera = camera;
            kfs[k].pose = starts[k];
        }
        BodyDimensions b = body;
        return cv::sportpose::detail::refineWholeBody(kfs, b, limits, o);
    };
    const cv::sportpose::detail::WholeBodySummary to_the_end = refine(0), stopped = refine(1e-3);
    EXPECT_GT(to_the_end.iterations, 10);
    EXPECT_LT(stopped.iterations, to_the_end.iterations);
    EXPECT_LT(stopped.final_cost, 0.1 * stopped.initial_cost);
    EXPECT_LT(stopped.final_cost, 1.02 * to_the_end.final_cost);
}
