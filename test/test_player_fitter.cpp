// This file is part of sportpose. Tests of the multibody fit of a player (paper section 3.3) on synthetic truth.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include <opencv2/sportpose/interpolation.hpp>
#include <opencv2/sportpose/player_fitter.hpp>

#include "synthetic_players.hpp"
#include "test_budget.hpp"

using namespace cv;
using namespace cv::sportpose;
using namespace sportpose_test;

namespace {

// `n` key-frames of one player seen by one broadcast camera (given, not calibrated here).
SyntheticPlayer makePlayer(std::mt19937& rng, int n, double noise_px, double fraction, bool stature_given)
{
    SyntheticPlayer s;
    const double stature = uniform(rng, 1.6, 1.95);
    s.body = BodyDimensions(stature);
    const JointLimits limits;
    s.player.id = "p";
    s.player.stature = stature_given ? stature : 0.0;
    PinholeCamera camera;
    for (int k = 0; k < n; ++k)
    {
        s.poses.push_back(rigidTrunkPose(s.body, limits, rng, fraction, 8 * CV_PI / 180));
        if (k == 0)
            camera = cameraOnPlayer(s.poses[0].root_position, stature, uniform(rng, 180, 350), rng);
        s.player.keyframes.push_back(markPlayer(s.body, s.poses[k], camera, 10 * k, noise_px, 1e-6, 1e-6, rng));
    }
    KeyframeCamera kc;
    kc.camera = camera;
    s.cameras.cameras.push_back(kc);
    return s;
}

// Scales the trunk's segments (pelvis width, spine, sternum, clavicles), as the capture rigs' trunks are smaller
// than the table's for their legs.
void shrinkTrunk(BodyDimensions& body, double factor)
{
    for (double BodyDimensions::*m : {&BodyDimensions::pelvis_width, &BodyDimensions::lumbar, &BodyDimensions::thoracic,
                                      &BodyDimensions::sternum, &BodyDimensions::clavicle})
        body.*m *= factor;
}

double maxJointError(const std::vector<Vec3d>& a, const std::vector<Vec3d>& b)
{
    double e = 0;
    for (size_t i = 0; i < a.size(); ++i)
        e = std::max(e, norm(a[i] - b[i]));
    return e;
}

}  // namespace

// The paper's sequence alone (no whole-body refinement) reproduces noise-free marks exactly.
FitterSettings sequenceOnly()
{
    FitterSettings p;
    p.refine_whole_body = false;
    p.infer_contacts = false;  // the marks' contacts only: a guess would bend exact marks
    return p;
}

TEST(Sportpose_PlayerFitter, noiseFreeWithHintsRecoversEveryJoint)
{
    std::mt19937 rng(21);
    const Ptr<PlayerFitter> fitter = createFitter(sequenceOnly());
    int checked = 0;
    const int n_trials = trials(8, 2);
    for (int trial = 0; trial < n_trials; ++trial)
    {
        const SyntheticPlayer s = makePlayer(rng, 3, 0.0, 0.6, true);
        const PlayerFit fit = fitter->fit(s.player, s.cameras);
        ASSERT_EQ(fit.keyframes.size(), s.poses.size());
        for (size_t k = 0; k < fit.keyframes.size(); ++k)
        {
            const PlayerKeyframeFit& f = fit.keyframes[k];
            ASSERT_TRUE(f.ok) << f.failure;
            EXPECT_LT(maxJointError(f.features, posingFeatures(s.body, s.poses[k])), 1e-3)
                << "trial " << trial << " key-frame " << k;
            EXPECT_LT(f.reprojection_px, 1e-6) << "trial " << trial << " key-frame " << k;
            ++checked;
        }
        EXPECT_NEAR(fit.body.thigh, s.body.thigh, 1e-4);
    }
    EXPECT_EQ(checked, 3 * n_trials);
}


TEST(Sportpose_PlayerFitter, noiseKeepsStatisticsBounded)
{
    // 1 px on players 180-350 px tall, hints where a joint is 3 cm nearer or farther than its parent, contacts
    // where an ankle is within 1 cm of its sole height; the stature is not given.
    std::mt19937 rng(22);
    const Ptr<PlayerFitter> fitter = createFitter();
    std::vector<double> joint_mm, reprojection, bone_pct;
    for (int trial = 0; trial < trials(3); ++trial)
    {
        SyntheticPlayer s = makePlayer(rng, 3, 0.0, 0.5, false);
        for (size_t k = 0; k < s.poses.size(); ++k)
            s.player.keyframes[k] =
                markPlayer(s.body, s.poses[k], s.cameras.cameras[0].camera, (int)(10 * k), 1.0, 0.03, 0.01, rng);
        const PlayerFit fit = fitter->fit(s.player, s.cameras);
        for (size_t k = 0; k < fit.keyframes.size(); ++k)
        {
            ASSERT_TRUE(fit.keyframes[k].ok) << fit.keyframes[k].failure;
            const std::vector<Vec3d> truth = posingFeatures(s.body, s.poses[k]);
            // Root-relative: the absolute depth of a telephoto view is weakly observed.
            for (int f = 0; f < FEATURE_COUNT; ++f)
                joint_mm.push_back(1000 * norm((fit.keyframes[k].features[f] - fit.keyframes[k].features[FEATURE_PELVIS]) -
                                               (truth[f] - truth[FEATURE_PELVIS])));
            reprojection.push_back(fit.keyframes[k].reprojection_px);
        }
        bone_pct.push_back(100 * std::abs(fit.body.thigh / s.body.thigh - 1));
        bone_pct.push_back(100 * std::abs(fit.body.upper_arm / s.body.upper_arm - 1));
    }
    auto median = [](std::vector<double> v) {
        std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
        return v[v.size() / 2];
    };
    std::printf("player fit at 1 px: median root-relative joint error %.1f mm, median reprojection %.2f px, "
                "median bone error %.1f %%\n", median(joint_mm), median(reprojection), median(bone_pct));
    // Measured: 64.9 mm, 0.47 px, 10.5 %. These bodies are the table's, so the priors are exactly right for them:
    // the trunk's lengths held at 12 % instead of 8 % (Params::trunk_sigma, for real trunks that are not the
    // table's) cost the limbs a little here (9.3 % at 8 %) while the joints came out better (76.8 mm at 8 %).
    EXPECT_LT(median(joint_mm), 80.0);
    EXPECT_LT(median(reprojection), 2.0);
    EXPECT_LT(median(bone_pct), 12.0);
}

TEST(Sportpose_PlayerFitter, onePhotoWithoutStature)
{
    std::mt19937 rng(23);
    const Ptr<PlayerFitter> fitter = createFitter();
    for (int trial = 0; trial < trials(4, 2); ++trial)
    {
        const SyntheticPlayer s = makePlayer(rng, 1, 0.5, 0.5, false);
        const PlayerFit fit = fitter->fit(s.player, s.cameras);
        ASSERT_EQ(fit.keyframes.size(), 1u);
        ASSERT_TRUE(fit.keyframes[0].ok);
        EXPECT_LT(fit.keyframes[0].reprojection_px, 3.0);
        // The prior keeps an unobservable body human: within a fifth of the typical stature.
        EXPECT_GT(fit.body.stature(), 1.4);
        EXPECT_LT(fit.body.stature(), 2.1);
    }
}

// The stages whose key-frames are independent run on OpenCV's threads and sum in key-frame order: the fit is the
// same to the bit whatever the number of threads.
TEST(Sportpose_PlayerFitter, fitIsTheSameOnOneThreadAndOnSeveral)
{
    std::mt19937 rng(31);
    const SyntheticPlayer s = makePlayer(rng, 4, 1.0, 0.5, false);
    const int threads = cv::getNumThreads();
    cv::setNumThreads(1);
    const PlayerFit one = PlayerFitter::create()->fit(s.player, s.cameras);
    cv::setNumThreads(4);
    const PlayerFit several = PlayerFitter::create()->fit(s.player, s.cameras);
    cv::setNumThreads(threads);
    ASSERT_EQ(one.keyframes.size(), several.keyframes.size());
    EXPECT_EQ(one.body.stature(), several.body.stature());
    for (size_t k = 0; k < one.keyframes.size(); ++k)
    {
        ASSERT_EQ(one.keyframes[k].ok, several.keyframes[k].ok);
        for (int f = 0; f < FEATURE_COUNT && one.keyframes[k].ok; ++f)
            EXPECT_EQ(one.keyframes[k].features[f], several.keyframes[k].features[f])
                << "key-frame " << k << ", " << posingFeatureName(f);
    }
}

TEST(Sportpose_PlayerFitter, occludedPointsAndFailedKeyframes)
{
    std::mt19937 rng(24);
    SyntheticPlayer s = makePlayer(rng, 3, 0.0, 0.5, true);
    // Key-frame 0: a hand and a knee occluded. Key-frame 1: only two trunk points, it cannot be solved.
    s.player.keyframes[0].marked[FEATURE_L_WRIST] = 0;
    s.player.keyframes[0].depth_hints[FEATURE_L_WRIST] = 0;
    s.player.keyframes[0].marked[FEATURE_R_KNEE] = 0;
    s.player.keyframes[0].depth_hints[FEATURE_R_KNEE] = 0;
    for (int f : {FEATURE_PELVIS, FEATURE_L_HIP, FEATURE_R_HIP, FEATURE_HEAD})
        s.player.keyframes[1].marked[f] = 0;
    const PlayerFit fit = createFitter(sequenceOnly())->fit(s.player, s.cameras);
    ASSERT_EQ(fit.keyframes.size(), 3u);
    EXPECT_EQ(fit.failed_keyframes, std::vector<int>{10});
    EXPECT_FALSE(fit.keyframes[1].ok);
    EXPECT_NE(fit.keyframes[1].failure.find("trunk"), std::string::npos) << fit.keyframes[1].failure;
    ASSERT_TRUE(fit.keyframes[0].ok);
    EXPECT_TRUE(std::isnan(fit.keyframes[0].residuals_px[FEATURE_L_WRIST]));
    const std::vector<Vec3d> truth = posingFeatures(s.body, s.poses[0]);
    for (int f : {FEATURE_PELVIS, FEATURE_L_ELBOW, FEATURE_L_ANKLE, FEATURE_HEAD})
        EXPECT_LT(norm(fit.keyframes[0].features[f] - truth[f]), 1e-3) << posingFeatureName(f);
    // With its knee occluded the ankle's depth is a guess, but it stays on its line of sight.
    EXPECT_LT(fit.keyframes[0].residuals_px[FEATURE_R_ANKLE], 1e-6);
    for (const Vec3d& p : fit.keyframes[0].features)
        EXPECT_TRUE(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]));
    ASSERT_TRUE(fit.keyframes[2].ok);

    // With no solvable key-frame at all the player cannot be fitted.
    for (auto& k : s.player.keyframes)
        k.marked[FEATURE_HEAD] = k.marked[FEATURE_L_SHOULDER] = k.marked[FEATURE_R_SHOULDER] = 0;
    try
    {
        createFitter()->fit(s.player, s.cameras);
        FAIL() << "a player without any trunk was fitted";
    }
    catch (const cv::Exception& e)
    {
        EXPECT_TRUE(isUnsolvableGeometry(e)) << e.err;
        EXPECT_NE(e.err.find("\"p\""), std::string::npos) << e.err;
    }
}

TEST(Sportpose_PlayerFitter, bodyFitExplainsMarksTheTableCannot)
{
    // A body whose limbs are 5-6 % off the anthropometric table, seen noise-free in four key-frames. Monocular
    // marks leave bone lengths only partly observable (through rays that a short bone cannot reach, the floor and
    // the joint limits), so the test is what the fit is for: the fitted body must explain the marks that the
    // table body of the same stature cannot, and keep the given stature. An accuracy comparison of two fits, minutes
    // under the sanitizers, whose code noiseFreeWithHintsRecoversEveryJoint runs there (a given stature).
    if (!longTests())
        GTEST_SKIP() << "an accuracy comparison; set SPORTPOSE_LONG_TESTS=1 to run it";
    std::mt19937 rng(25);
    SyntheticPlayer s = makePlayer(rng, 4, 0.0, 0.6, true);
    s.body.thigh *= 1.06;
    s.body.shank *= 0.95;
    s.body.upper_arm *= 0.94;
    s.body.forearm *= 1.05;
    const JointLimits limits;
    const PinholeCamera camera = s.cameras.cameras[0].camera;
    for (size_t k = 0; k < s.poses.size(); ++k)
    {
        s.poses[k] = rigidTrunkPose(s.body, limits, rng, 0.6, 8 * CV_PI / 180);
        s.player.keyframes[k] = markPlayer(s.body, s.poses[k], camera, (int)(10 * k), 0.0, 1e-6, 1e-6, rng);
    }
    s.player.stature = s.body.stature();
    // The sequence only: the whole-body refinement bends the spine to absorb some of the table's error.
    const PlayerFit fit = createFitter(sequenceOnly())->fit(s.player, s.cameras);
    FitterSettings table_only = sequenceOnly();
    table_only.fit_body = false;
    const PlayerFit table = createFitter(table_only)->fit(s.player, s.cameras);
    double fitted_max = 0, table_max = 0;
    for (size_t k = 0; k < fit.keyframes.size(); ++k)
    {
        fitted_max = std::max(fitted_max, fit.keyframes[k].reprojection_px);
        table_max = std::max(table_max, table.keyframes[k].reprojection_px);
    }
    // Measured: 0.06-1.3 px fitted (where in the valley of equally good lengths LM stops depends on the IK's
    // details), 4.5 px with the table.
    EXPECT_GT(table_max, 1.0);
    EXPECT_LT(fitted_max, 0.5 * table_max);
    EXPECT_NEAR(fit.body.stature(), s.player.stature, 0.02 * s.player.stature);
}

TEST(Sportpose_PlayerFitter, sequenceStandsTheTrunkOverItsContacts)
{
    // The trunk a fifth smaller than the table says, under a telephoto lens: its size alone puts it metres off in
    // depth, and legs hung from it there cannot reach the ankles on the floor without swinging along the line of
    // sight, their knees on the wrong side of their hints. The sequence stands the trunk over its contacts first.
    std::mt19937 rng(27);
    FitterSettings params = sequenceOnly();
    params.fit_body = false;  // the table's body: its trunk too big for the marks, as a capture's is
    const Ptr<PlayerFitter> fitter = createFitter(params);
    std::vector<double> depth_error_pct;
    int knee_hints = 0, knee_hints_kept = 0;
    const int n_trials = trials(3);
    for (int trial = 0, drawn = 0; trial < n_trials && drawn < 20; ++drawn)
    {
        SyntheticPlayer s = makePlayer(rng, 3, 0.0, 0.25, false);
        shrinkTrunk(s.body, 0.8);
        const JointLimits limits;
        const PinholeCamera camera = s.cameras.cameras[0].camera;
        std::vector<bool> stands;
        for (size_t k = 0; k < s.poses.size(); ++k)
        {
            s.poses[k] = rigidTrunkPose(s.body, limits, rng, 0.25, 8 * CV_PI / 180);
            s.player.keyframes[k] = markPlayer(s.body, s.poses[k], camera, (int)(10 * k), 1.0, 0.03, 0.05, rng);
            const std::vector<uchar>& c = s.player.keyframes[k].contacts;
            stands.push_back(std::count(c.begin(), c.end(), 1) > 0);
        }
        if (std::count(stands.begin(), stands.end(), true) == 0)
            continue;
        ++trial;
        const PlayerFit fit = fitter->fit(s.player, s.cameras);
        for (size_t k = 0; k < fit.keyframes.size(); ++k)
        {
            ASSERT_TRUE(fit.keyframes[k].ok) << fit.keyframes[k].failure;
            if (!stands[k])
                continue;  // nothing pins its depth but the neighbours' body
            const std::vector<Vec3d>& p = fit.keyframes[k].features;
            const Vec3d truth = posingFeatures(s.body, s.poses[k])[FEATURE_PELVIS], eye = camera.position();
            depth_error_pct.push_back(100 * norm(p[FEATURE_PELVIS] - truth) / norm(truth - eye));
            const ScenePlayerKeyframe& marks = s.player.keyframes[k];
            for (int knee : {FEATURE_L_KNEE, FEATURE_R_KNEE})
            {
                if (marks.depth_hints[knee] == 0)
                    continue;
                const int hip = depthHintParent(knee);
                const Vec3d d = normalize(p[knee] - eye);
                const double ahead = d.dot(p[hip] - eye) - d.dot(p[knee] - eye);
                ++knee_hints;
                knee_hints_kept += (ahead > 0) == (marks.depth_hints[knee] > 0);
            }
        }
    }
    ASSERT_GE(depth_error_pct.size(), (size_t)n_trials);
    std::sort(depth_error_pct.begin(), depth_error_pct.end());
    std::printf("sequence over its contacts: median pelvis error %.2f %% of the distance, knee hints kept %d of %d\n",
                depth_error_pct[depth_error_pct.size() / 2], knee_hints_kept, knee_hints);
    // Measured (3 trials): 0.46 %, 10 of 10 knee hints kept; with the trunk where its size says, 11.7 %, 2 of 10.
    EXPECT_LT(depth_error_pct[depth_error_pct.size() / 2], 1.0);
    EXPECT_GE(knee_hints_kept, knee_hints - 1);
}

// Tilts a pose's whole body by `angle` about the horizontal axis across the camera's line of sight (positive: the
// head towards the camera) and sets it back on the floor.
static void leanAlongTheSight(const BodyDimensions& body, const PinholeCamera& camera, double angle, BodyPose& pose)
{
    Vec3d sight = pose.root_position - camera.position();
    sight[2] = 0;
    const Vec4d q = axisAngleQuaternion(Vec3d(0, 0, 1).cross(normalize(sight)), -angle), r = pose.rootOrientation();
    pose.setRootOrientation(quaternionProduct(q, r));
    standOnFloor(body, pose);
}

TEST(Sportpose_PlayerFitter, trunkBranchIsTheOneTheWholeBodyExplains)
{
    // A trunk leaning away from an elevated camera by more than the camera's elevation has a planar mirror image
    // (the depths inside it negated) that is more upright than itself: the trunk's marks cannot tell the two
    // apart, and the most upright is the wrong one. The limbs, their hints and the contacts tell: each key-frame
    // takes the branch on which its whole body is explained best.
    std::mt19937 rng(31);
    const int n_trials = trials(8, 4);
    int flips[2] = {0, 0}, keyframes = 0;
    const bool compare = longTests();  // also fit with the choice off
    for (int trial = 0; trial < n_trials; ++trial)
    {
        SyntheticPlayer s = makePlayer(rng, 2, 1.0, 0.3, true);
        const PinholeCamera camera = s.cameras.cameras[0].camera;
        for (size_t k = 0; k < s.poses.size(); ++k)
        {
            leanAlongTheSight(s.body, camera, -40 * CV_PI / 180, s.poses[k]);
            s.player.keyframes[k] = markPlayer(s.body, s.poses[k], camera, (int)(10 * k), 1.0, 0.03, 0.05, rng);
        }
        for (int on = compare ? 0 : 1; on < 2; ++on)
        {
            FitterSettings params;
            params.choose_trunk_by_body = on != 0;
            params.fit_body = false;  // the true body: the branch is what is tested
            params.infer_contacts = false;  // the contacts as marked (some trials mark none)
            const PlayerFit fit = createFitter(params)->fit(s.player, s.cameras);
            for (size_t k = 0; k < fit.keyframes.size(); ++k)
            {
                ASSERT_TRUE(fit.keyframes[k].ok) << fit.keyframes[k].failure;
                const Vec4d a = fit.keyframes[k].pose.rootOrientation(), b = s.poses[k].rootOrientation();
                const double angle = 2 * std::acos(std::min(1.0, std::abs(a.dot(b))));
                flips[on] += angle > 30 * CV_PI / 180;
                keyframes += on;
            }
        }
    }
    std::printf("trunk branch by the whole body: %d of %d key-frames more than 30 deg off (%d with the choice off)\n",
                flips[1], keyframes, compare ? flips[0] : -1);
    // Measured (8 trials): 8 of 16 key-frames, 13 of 16 with the choice off; the first four trials 3 of 8. The
    // rest are trunks whose two branches the whole body explains within the margin, or seen nearly edge-on.
    EXPECT_LE(flips[1], keyframes * 5 / 8);
    if (compare)
    {
        EXPECT_LT(flips[1], flips[0]);
    }
}

// The trunk's error per key-frame, degrees, of fits without [0] and with [1] the repair of trunk spikes, for a
// player who stands leaning away from an elevated camera through five key-frames, moving only the limbs, with only
// the trunk marked on key-frame `spike`: neither the trunk's marks nor the limbs tell its planar mirror image (more
// upright) from the truth there, and it takes the mirror. Its neighbours, fully marked with hints and contacts, take
// the truth where the whole body tells them.
static std::array<std::vector<double>, 2> trunkErrorsAroundATrunkOnlyKeyframe(std::mt19937& rng, size_t spike)
{
    SyntheticPlayer s = makePlayer(rng, 5, 1.0, 0.3, true);
    const PinholeCamera camera = s.cameras.cameras[0].camera;
    for (size_t k = 0; k < s.poses.size(); ++k)
    {
        s.poses[k].setRootOrientation(s.poses[0].rootOrientation());
        s.poses[k].root_position = s.poses[0].root_position;
        leanAlongTheSight(s.body, camera, -40 * CV_PI / 180, s.poses[k]);
        s.player.keyframes[k] = markPlayer(s.body, s.poses[k], camera, (int)(5 * k), 1.0, 0.03, 0.05, rng);
    }
    ScenePlayerKeyframe& trunk_only = s.player.keyframes[spike];
    for (int f : {FEATURE_L_KNEE, FEATURE_R_KNEE, FEATURE_L_ANKLE, FEATURE_R_ANKLE, FEATURE_L_ELBOW, FEATURE_R_ELBOW,
                  FEATURE_L_WRIST, FEATURE_R_WRIST})
    {
        trunk_only.marked[f] = 0;
        trunk_only.depth_hints[f] = 0;
        trunk_only.contacts[f] = 0;
    }
    std::array<std::vector<double>, 2> error_deg;
    for (int on = 0; on < 2; ++on)
    {
        FitterSettings params;
        params.trunk_spike_deg = on ? 40 : 0;
        params.fit_body = false;  // the true body: the trunk's branch is what is tested
        params.infer_contacts = false;  // the contacts as marked
        // The repair alone: with the trunk's motion prior the refinement draws a flipped key-frame's
        // neighbours towards it, and the repair then finds a second spike beside the first (trial 0: key-frame
        // 3, 45 degrees off, repaired to 82).
        params.trunk_acceleration_sigma = 0;
        // And without the rotation priors: these limbs are drawn across their whole range, the hips and
        // shoulders turned up to their limits, far from the neutral the priors pull towards (with them, trial 0's
        // neighbours took 97 and 88 degrees off, and the repair found a second spike beside the first).
        params.hip_rotation_sigma_deg = params.shoulder_rotation_sigma_deg = 0;
        const PlayerFit fit = createFitter(params)->fit(s.player, s.cameras);
        for (size_t k = 0; k < fit.keyframes.size(); ++k)
        {
            EXPECT_TRUE(fit.keyframes[k].ok) << fit.keyframes[k].failure;
            error_deg[on].push_back(
                fit.keyframes[k].ok
                    ? rotationAngle(fit.keyframes[k].pose.rootOrientation(), s.poses[k].rootOrientation()) * 180 / CV_PI
                    : 180.0);
        }
    }
    return error_deg;
}

// trunkErrorsAroundATrunkOnlyKeyframe() over `n_trials` trials: how often key-frame `spike` ends more than 30 degrees
// off without [0] and with [1] the repair. Only that key-frame may change, and the first and the last, which the
// repair judges against their one neighbour: those only nearer the truth.
static std::array<int, 2> trunkOnlyKeyframesOff(std::mt19937& rng, int n_trials, size_t spike)
{
    std::array<int, 2> wrong = {0, 0};
    for (int trial = 0; trial < n_trials; ++trial)
    {
        const std::array<std::vector<double>, 2> error_deg = trunkErrorsAroundATrunkOnlyKeyframe(rng, spike);
        for (size_t k = 0; k < error_deg[0].size(); ++k)
        {
            if (k == spike)
            {
                wrong[0] += error_deg[0][k] > 30;
                wrong[1] += error_deg[1][k] > 30;
            }
            else if (k == 0 || k + 1 == error_deg[0].size())
            {
                EXPECT_LT(error_deg[1][k], error_deg[0][k] + 1.0) << "an end solved again, and worse: key-frame " << k;
            }
            else
            {
                EXPECT_NEAR(error_deg[1][k], error_deg[0][k], 1e-9) << "only the spike is solved again";
            }
        }
        std::printf("trial %d: trunk error per key-frame, deg, without / with the repair:", trial);
        for (size_t k = 0; k < error_deg[0].size(); ++k)
            std::printf(" %.0f/%.0f", error_deg[0][k], error_deg[1][k]);
        std::printf("\n");
    }
    std::printf("key-frame %d more than 30 deg off: %d of %d with the repair, %d without\n", (int)spike, wrong[1],
                n_trials, wrong[0]);
    return wrong;
}

TEST(Sportpose_PlayerFitter, trunkSpikeIsSolvedAgainWithItsNeighbours)
{
    // The middle key-frame, trunk only, takes its trunk's mirror image; it then turns away from where its
    // neighbours agree it is, and is solved again with them.
    std::mt19937 rng(41);
    const std::array<int, 2> wrong = trunkOnlyKeyframesOff(rng, trials(6, 3), 2);
    // Measured: 2 of 6 with the repair, 6 of 6 without (the first three trials: 1 of 3, 3 of 3); the two left are
    // trials whose neighbours took the mirror image too.
    EXPECT_LT(wrong[1], wrong[0]);
}

TEST(Sportpose_PlayerFitter, trunkSpikeAtAnEndIsSolvedAgainWithItsNeighbour)
{
    // The same with the last key-frame trunk only: it has one neighbour, and is solved again with that one (motion
    // capture: the last key-frame of the Bandai kick, automatic mode, flipped 172 degrees, and of CMU martial_07 at
    // 0 px noise 141 degrees; doc/accuracy.md).
    std::mt19937 rng(43);
    const std::array<int, 2> wrong = trunkOnlyKeyframesOff(rng, trials(6, 3), 4);
    // Measured: 1 of 6 with the repair, 6 of 6 without (the first three trials: 0 of 3, 3 of 3); the one left is a
    // trial whose neighbours took the mirror image too.
    EXPECT_LT(wrong[1], wrong[0]);
}

TEST(Sportpose_PlayerFitter, sameDepthMarksHoldBonesSeenAtFullLength)
{
    // Limbs 8 % shorter than the table's for the (given) stature, key-frames at 1 px. A bone the user sees at its
    // full length and marks so fixes its own length, and is where a length off the table moves the far end most in
    // depth (+-sqrt(L^2 - l^2)): with the marks the fit must keep those joints at their parent's depth, where
    // without them the table's longer bones swing the joints out of it. An accuracy comparison (minutes under the
    // sanitizers), so the Release suite only; the sanitizers see the same-depth residual in the eval-mocap excerpt
    // (cmu_jump_excerpt_scores_within_regression_thresholds: its second key-frame has both wrists at their elbows'
    // depth).
    if (!longTests())
        GTEST_SKIP() << "an accuracy comparison; set SPORTPOSE_LONG_TESTS=1 to run it";
    std::mt19937 rng(41);
    const JointLimits limits;
    std::vector<double> off[2];  // metres: |fitted - true depth difference to the parent| of the marked joints
    int marked = 0;
    for (int trial = 0; trial < 3; ++trial)
    {
        SyntheticPlayer s = makePlayer(rng, 3, 0.0, 0.5, true);
        for (double BodyDimensions::*m : {&BodyDimensions::thigh, &BodyDimensions::shank, &BodyDimensions::upper_arm,
                                          &BodyDimensions::forearm})
            s.body.*m *= 0.92;
        s.player.stature = s.body.stature();
        const PinholeCamera camera = s.cameras.cameras[0].camera;
        for (size_t k = 0; k < s.poses.size(); ++k)
        {
            // Poses with at least two bones seen at full length (about one bone in thirteen is, at random).
            for (int n = 0; n < 2; )
            {
                s.poses[k] = rigidTrunkPose(s.body, limits, rng, 0.5, 8 * CV_PI / 180);
                s.player.keyframes[k] = markPlayer(s.body, s.poses[k], camera, (int)(10 * k), 1.0, 0.03, 0.01, rng);
                markSameDepth(s.player.keyframes[k]);
                n = (int)std::count(s.player.keyframes[k].same_depth.begin(), s.player.keyframes[k].same_depth.end(),
                                    1);
            }
        }
        ScenePlayer unmarked = s.player;
        for (ScenePlayerKeyframe& k : unmarked.keyframes)
            k.same_depth.clear();
        for (int with = 0; with < 2; ++with)
        {
            const PlayerFit fit = createFitter()->fit(with ? s.player : unmarked, s.cameras);
            for (size_t k = 0; k < fit.keyframes.size(); ++k)
            {
                ASSERT_TRUE(fit.keyframes[k].ok) << fit.keyframes[k].failure;
                const std::vector<Vec3d> truth = posingFeatures(s.body, s.poses[k]);
                const std::vector<Vec3d>& x = fit.keyframes[k].features;
                for (int f = 0; f < FEATURE_COUNT; ++f)
                {
                    if (!s.player.keyframes[k].isSameDepth(f))
                        continue;
                    const int parent = depthHintParent(f);
                    const Vec3d d = camera.rayDirection(s.player.keyframes[k].keypoints[f]);
                    off[with].push_back(std::abs((x[f] - x[parent]).dot(d) - (truth[f] - truth[parent]).dot(d)));
                    marked += with;
                }
            }
        }
    }
    auto mean = [](const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0) / v.size(); };
    std::printf("same-depth marks: %d joints, depth to the parent %.1f mm off on average (%.1f mm without the marks), "
                "%.1f mm at most\n", marked, 1000 * mean(off[1]), 1000 * mean(off[0]),
                1000 * *std::max_element(off[1].begin(), off[1].end()));
    // Measured: 21 joints, 39.6 mm off on average against 123.8 mm without the marks. The bound lets a joint 3 cm
    // off its parent's depth either way (where the truth may be 3 cm off the other way), then gives way like a hint,
    // 2 cm per unit, against the marks. The ratio's bound is 0.35: a key-frame in the air starts at its neighbours'
    // distance, and these independent poses are metres apart.
    EXPECT_LT(mean(off[1]), 0.045);
    EXPECT_LT(mean(off[1]), 0.35 * mean(off[0]));
}

// A crouch on flat feet: the pelvis tilted forwards by `tilt`, the thighs `thigh` forwards of the vertical, the shanks
// leaning `lean` forwards over feet flat on the floor (the ankles dorsiflexed by `lean`), standing on the floor.
static BodyPose crouch(const BodyDimensions& body, const JointLimits& limits, double tilt, double thigh, double lean,
                       double heading)
{
    BodyPose pose = BodyPose::rest(body);
    pose.setRootOrientation(quaternionProduct(axisAngleQuaternion(Vec3d(0, 0, 1), heading),
                                              axisAngleQuaternion(Vec3d(1, 0, 0), -tilt)));
    for (int side = 0; side < 2; ++side)
    {
        const int hip = side ? JOINT_R_HIP : JOINT_L_HIP, knee = side ? JOINT_R_KNEE : JOINT_L_KNEE;
        const int ankle = side ? JOINT_R_ANKLE : JOINT_L_ANKLE;
        pose.setRotation(hip, axisAngleQuaternion(Vec3d(1, 0, 0), thigh + tilt));
        pose.setRotation(knee, axisAngleQuaternion(Vec3d(-1, 0, 0), thigh + lean));
        pose.setRotation(ankle, axisAngleQuaternion(Vec3d(1, 0, 0), lean));
        pose.setRotation(side ? JOINT_R_SHOULDER : JOINT_L_SHOULDER, axisAngleQuaternion(Vec3d(1, 0, 0), thigh));
    }
    pose = limits.project(pose);
    standOnFloor(body, pose);
    return pose;
}

TEST(Sportpose_PlayerFitter, crouchKeepsItsShanksLeaningOverFlatFeet)
{
    // A player crouching to jump, shanks leaning 32-40 degrees over flat feet (marked on the floor), shanks 12 %
    // longer than the table's (as CMU subject 13's are). With the ankle's dorsiflexion held at its unloaded 20
    // degrees (AAOS) a flat foot under such a shank dips its toe through the floor: the fit stands the shank up
    // and makes it shorter to meet the same marks, and the ankle lands in the wrong depth. The weight-bearing
    // range the limits give (40) lets the shank lean as it does.
    std::mt19937 rng(57);
    const double deg = CV_PI / 180;
    const JointLimits loaded;
    JointLimits unloaded;
    for (int ankle : {JOINT_L_ANKLE, JOINT_R_ANKLE})
        unloaded.joints[ankle].swing1[1] = 20 * deg;
    BodyDimensions body(uniform(rng, 1.65, 1.85));
    body.shank *= 1.12;
    SyntheticPlayer s;
    s.body = body;
    s.player.id = "p";
    s.player.stature = body.stature();
    const double heading = uniform(rng, -CV_PI, CV_PI);
    PinholeCamera camera;
    for (int k = 0; k < 3; ++k)
    {
        s.poses.push_back(crouch(body, loaded, uniform(rng, 20, 35) * deg, uniform(rng, 50, 65) * deg,
                                 uniform(rng, 32, 40) * deg, heading));
        if (k == 0)
            camera = cameraOnPlayer(s.poses[0].root_position, body.stature(), 250, rng);
        s.player.keyframes.push_back(markPlayer(body, s.poses[k], camera, 5 * k, 1.0, 0.03, 0.01, rng));
        ASSERT_EQ(s.player.keyframes[k].contacts[FEATURE_L_ANKLE], 1) << "the feet are flat on the floor";
    }
    KeyframeCamera kc;
    kc.camera = camera;
    s.cameras.cameras.push_back(kc);
    double shank_error[2], ankle_error[2];
    for (int weight = 0; weight < 2; ++weight)
    {
        const PlayerFit fit = createFitter(FitterSettings(), weight ? loaded : unloaded)
                                  ->fit(s.player, s.cameras);
        shank_error[weight] = 100 * std::abs(fit.body.shank / body.shank - 1);
        ankle_error[weight] = 0;
        int ankles = 0;
        for (size_t k = 0; k < fit.keyframes.size(); ++k)
        {
            ASSERT_TRUE(fit.keyframes[k].ok) << fit.keyframes[k].failure;
            const std::vector<Vec3d> truth = posingFeatures(body, s.poses[k]);
            const std::vector<Vec3d>& x = fit.keyframes[k].features;
            for (int f : {FEATURE_L_ANKLE, FEATURE_R_ANKLE})
            {
                ankle_error[weight] += norm((x[f] - x[FEATURE_PELVIS]) - (truth[f] - truth[FEATURE_PELVIS]));
                ++ankles;
            }
        }
        ankle_error[weight] /= ankles;
    }
    std::printf("crouch: shank length %.1f %% off, ankles %.0f mm off (pelvis-relative); dorsiflexion held at 20 "
                "degrees: %.1f %%, %.0f mm\n", shank_error[1], 1000 * ankle_error[1], shank_error[0],
                1000 * ankle_error[0]);
    EXPECT_LT(shank_error[1], 0.5 * shank_error[0]);
    EXPECT_LT(ankle_error[1], 0.5 * ankle_error[0]);
}

TEST(Sportpose_PlayerFitter, rejectsSpreadsThatAreNotPositive)
{
    // Every spread divides a residual: zero or a negative value is bad input, named in the error.
    for (double FitterSettings::*sigma : std::initializer_list<double FitterSettings::*>{&FitterSettings::stature_sigma, &FitterSettings::given_stature_sigma,
          &FitterSettings::proportion_sigma, &FitterSettings::given_stature_trunk_sigma,
          &FitterSettings::trunk_sigma,
          &FitterSettings::width_sigma, &FitterSettings::point_sigma_px,
          &FitterSettings::trunk_spike_sigma})
        for (double value : {0.0, -0.1})
        {
            FitterSettings p;
            p.*sigma = value;
            EXPECT_THROW(createFitter(p), cv::Exception);
        }
    FitterSettings p;
    p.given_stature_trunk_sigma = 0.0;
    try
    {
        createFitter(p);
        ADD_FAILURE() << "no exception";
    }
    catch (const cv::Exception& e)
    {
        EXPECT_NE(std::string(e.what()).find("given_stature_trunk_sigma"), std::string::npos) << e.what();
    }
    // The angles, 0 turning each off: the upright and rotation priors' spreads a right angle or more are no spread, the
    // trunk spike's half a turn no turn away; none may be negative.
    const struct
    {
        double FitterSettings::*deg;
        std::vector<double> bad;
    } angles[] = {{&FitterSettings::upright_sigma_deg, {-1.0, 90.0, 120.0}},
                  {&FitterSettings::hip_rotation_sigma_deg, {-1.0, 90.0}},
                  {&FitterSettings::shoulder_rotation_sigma_deg, {-0.5, 90.0, 400.0}},
                  {&FitterSettings::trunk_spike_deg, {-1.0, 180.0}}};
    for (const auto& angle : angles)
    {
        for (double deg : angle.bad)
        {
            p = FitterSettings();
            p.*angle.deg = deg;
            EXPECT_THROW(createFitter(p), cv::Exception) << deg;
        }
        p = FitterSettings();
        p.*angle.deg = 0;
        EXPECT_NO_THROW(createFitter(p));
    }
    // The inferred contacts' band: 0 takes the lower ankle alone, a negative band is bad input.
    p = FitterSettings();
    p.inferred_contact_band = -0.01;
    EXPECT_THROW(createFitter(p), cv::Exception);
    p.inferred_contact_band = 0;
    EXPECT_NO_THROW(createFitter(p));
    // The passes of the guesses: 0 fits the marks as they are; fewer is bad input.
    p = FitterSettings();
    p.guess_passes = -1;
    EXPECT_THROW(createFitter(p), cv::Exception);
    p.guess_passes = 0;
    EXPECT_NO_THROW(createFitter(p));
    // The pose prior: an untrained one is bad input, as is a negative weight; 0 weighs it not at all.
    p = FitterSettings();
    p.pose_prior = PosePrior::create();
    EXPECT_THROW(createFitter(p), cv::Exception);
    p = FitterSettings();
    p.pose_prior_weight = -0.1;
    EXPECT_THROW(createFitter(p), cv::Exception);
    p.pose_prior_weight = std::numeric_limits<double>::infinity();  // would overflow the choice's costs
    EXPECT_THROW(createFitter(p), cv::Exception);
    p.pose_prior_weight = 0;
    EXPECT_NO_THROW(createFitter(p));
    p.pose_prior_refinement_weight = -1;
    EXPECT_THROW(createFitter(p), cv::Exception);
    p.pose_prior_refinement_weight = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(createFitter(p), cv::Exception);
    p.pose_prior_refinement_weight = 0;
    EXPECT_NO_THROW(createFitter(p));
    // The motion priors' spreads: 0 turns each off, a negative one is bad input.
    for (double FitterSettings::*sigma : std::initializer_list<double FitterSettings::*>{
             &FitterSettings::root_acceleration_sigma, &FitterSettings::trunk_acceleration_sigma})
    {
        p = FitterSettings();
        p.*sigma = -0.5;
        EXPECT_THROW(createFitter(p), cv::Exception);
        p.*sigma = 0;
        EXPECT_NO_THROW(createFitter(p));
    }
}
