// This file is part of sportpose. Tests of the rigid trunk fit (paper section 3.3) against synthetic truth.
#include <gtest/gtest.h>

#include <random>

#include <opencv2/calib3d.hpp>
#include <opencv2/sportpose/trunk_fitter.hpp>

#include "synthetic_views.hpp"

using namespace cv;
using namespace cv::sportpose;
using namespace sportpose_test;

namespace {

struct TrunkTruth
{
    PinholeCamera camera;
    BodyDimensions body;
    Matx33d world_R_pelvis;
    Vec3d world_t_pelvis;
    std::vector<Point2d> keypoints;  // all 14, noise-free
};

Matx33d rotationAbout(const Vec3d& axis, double angle)
{
    Matx33d R;
    Rodrigues(normalize(axis) * angle, R);
    return R;
}

// A standing player (trunk tilted up to `max_tilt`, any heading) seen by a broadcast camera 15-35 degrees above
// the horizon, the player 150-400 px tall.
TrunkTruth randomTrunk(std::mt19937& rng, double max_tilt)
{
    TrunkTruth t;
    t.body = BodyDimensions(uniform(rng, 1.5, 2.0));
    const double heading = uniform(rng, -CV_PI, CV_PI);
    const Vec3d tilt_axis(std::cos(uniform(rng, 0, 2 * CV_PI)), std::sin(uniform(rng, 0, 2 * CV_PI)), 0);
    t.world_R_pelvis = rotationAbout(Vec3d(0, 0, 1), heading) * rotationAbout(tilt_axis + Vec3d(1e-9, 0, 0),
                                                                              uniform(rng, 0, max_tilt));
    t.world_t_pelvis = Vec3d(uniform(rng, -10, 10), uniform(rng, -10, 10), t.body.thigh + t.body.shank + t.body.ankle_height);
    const double elevation = uniform(rng, 15, 35) * CV_PI / 180, azimuth = uniform(rng, -CV_PI, CV_PI);
    const double distance = uniform(rng, 15, 80);
    const Vec3d position = t.world_t_pelvis + distance * Vec3d(std::cos(elevation) * std::cos(azimuth),
                                                               std::cos(elevation) * std::sin(azimuth),
                                                               std::sin(elevation));
    const double height_px = uniform(rng, 150, 400);
    const double focal = height_px * distance / t.body.stature();
    t.camera = lookAtCamera(focal, Point2d(959.5, 539.5), position, t.world_t_pelvis);
    const std::vector<Vec3d> rest = restPelvisFrameFeatures(t.body);
    for (const Vec3d& X : rest)
        t.keypoints.push_back(t.camera.project(t.world_R_pelvis * X + t.world_t_pelvis));
    return t;
}

std::vector<uchar> trunkMask(std::initializer_list<int> features)
{
    std::vector<uchar> m(FEATURE_COUNT, 0);
    for (int f : features)
        m[f] = 1;
    return m;
}

// randomTrunk() with Gaussian noise of `noise_px` on every key-point.
TrunkTruth noisyTrunk(std::mt19937& rng, double max_tilt, double noise_px)
{
    TrunkTruth t = randomTrunk(rng, max_tilt);
    std::normal_distribution<double> noise(0, noise_px);
    for (Point2d& p : t.keypoints)
        p += Point2d(noise(rng), noise(rng));
    return t;
}

const std::vector<uchar> kEveryTrunkPoint = trunkMask({FEATURE_PELVIS, FEATURE_HEAD, FEATURE_L_HIP, FEATURE_R_HIP,
                                                       FEATURE_L_SHOULDER, FEATURE_R_SHOULDER});

double angleBetween(const Matx33d& a, const Matx33d& b)
{
    Vec3d d;
    Rodrigues(Matx33d(a * b.t()), d);
    return norm(d);
}

}  // namespace

TEST(Sportpose_TrunkEPnPFitter, noiseFreeRecoversTheTrunk)
{
    std::mt19937 rng(11);
    const Ptr<TrunkEPnPFitter> fitter = TrunkEPnPFitter::create();
    const std::vector<uchar> all = trunkMask({FEATURE_PELVIS, FEATURE_HEAD, FEATURE_L_HIP, FEATURE_R_HIP,
                                              FEATURE_L_SHOULDER, FEATURE_R_SHOULDER});
    for (int trial = 0; trial < 200; ++trial)
    {
        const TrunkTruth t = randomTrunk(rng, 10 * CV_PI / 180);
        const TrunkFit fit = fitter->fit(t.camera, t.keypoints, all, t.body);
        EXPECT_EQ(fit.points, 6);
        EXPECT_LT(fit.rms_px, 1e-6) << "trial " << trial;
        EXPECT_LT(angleBetween(fit.world_R_pelvis, t.world_R_pelvis), 1e-6) << "trial " << trial;
        EXPECT_LT(norm(fit.world_t_pelvis - t.world_t_pelvis), 1e-6) << "trial " << trial;
    }
}

TEST(Sportpose_TrunkEPnPFitter, occludedTrunkPointsStillSolve)
{
    std::mt19937 rng(12);
    const Ptr<TrunkEPnPFitter> fitter = TrunkEPnPFitter::create();
    const std::vector<std::vector<uchar>> masks = {
        trunkMask({FEATURE_L_HIP, FEATURE_R_HIP, FEATURE_L_SHOULDER, FEATURE_R_SHOULDER}),
        trunkMask({FEATURE_PELVIS, FEATURE_HEAD, FEATURE_L_SHOULDER, FEATURE_R_HIP}),
        trunkMask({FEATURE_PELVIS, FEATURE_L_HIP, FEATURE_R_HIP, FEATURE_HEAD, FEATURE_R_SHOULDER})};
    for (int trial = 0; trial < 60; ++trial)
    {
        const TrunkTruth t = randomTrunk(rng, 10 * CV_PI / 180);
        const std::vector<uchar>& mask = masks[trial % masks.size()];
        const TrunkFit fit = fitter->fit(t.camera, t.keypoints, mask, t.body);
        EXPECT_LT(fit.rms_px, 1e-6) << "trial " << trial;
        EXPECT_LT(angleBetween(fit.world_R_pelvis, t.world_R_pelvis), 1e-5) << "trial " << trial;
        EXPECT_LT(norm(fit.world_t_pelvis - t.world_t_pelvis), 1e-5) << "trial " << trial;
    }
}

TEST(Sportpose_TrunkEPnPFitter, noiseKeepsErrorsBounded)
{
    // 1 px on a 150-400 px player: the rotation of a trunk a few dozen pixels wide is poorly conditioned, but
    // the position along the image and the heading must stay close.
    std::mt19937 rng(13);
    std::normal_distribution<double> noise(0, 1.0);
    const Ptr<TrunkEPnPFitter> fitter = TrunkEPnPFitter::create();
    const std::vector<uchar> all = trunkMask({FEATURE_PELVIS, FEATURE_HEAD, FEATURE_L_HIP, FEATURE_R_HIP,
                                              FEATURE_L_SHOULDER, FEATURE_R_SHOULDER});
    std::vector<double> angle_deg, rms;
    for (int trial = 0; trial < 200; ++trial)
    {
        TrunkTruth t = randomTrunk(rng, 10 * CV_PI / 180);
        for (Point2d& p : t.keypoints)
            p += Point2d(noise(rng), noise(rng));
        const TrunkFit fit = fitter->fit(t.camera, t.keypoints, all, t.body);
        angle_deg.push_back(angleBetween(fit.world_R_pelvis, t.world_R_pelvis) * 180 / CV_PI);
        rms.push_back(fit.rms_px);
        EXPECT_TRUE(std::isfinite(fit.rms_px));
    }
    std::sort(angle_deg.begin(), angle_deg.end());
    std::sort(rms.begin(), rms.end());
    std::printf("trunk at 1 px noise: median rotation error %.2f deg, 90th percentile %.2f deg, median rms %.2f px\n",
                angle_deg[angle_deg.size() / 2], angle_deg[angle_deg.size() * 9 / 10], rms[rms.size() / 2]);
    EXPECT_LT(angle_deg[angle_deg.size() / 2], 4.0);                  // measured: 2.0 deg
    EXPECT_LT(angle_deg[angle_deg.size() * 9 / 10], 8.0);             // measured: 4.1 deg
    EXPECT_LT(rms[rms.size() / 2], 1.5);
}

TEST(Sportpose_TrunkEPnPFitter, refusesTooFewOrCollinearPoints)
{
    std::mt19937 rng(14);
    const TrunkTruth t = randomTrunk(rng, 0);
    const Ptr<TrunkEPnPFitter> fitter = TrunkEPnPFitter::create();
    try
    {
        fitter->fit(t.camera, t.keypoints, trunkMask({FEATURE_PELVIS, FEATURE_L_HIP, FEATURE_R_HIP}), t.body);
        FAIL() << "collinear trunk points accepted";
    }
    catch (const cv::Exception& e)
    {
        EXPECT_TRUE(isUnsolvableGeometry(e)) << e.err;
        EXPECT_NE(e.err.find("one line"), std::string::npos) << e.err;
    }
    try
    {
        fitter->fit(t.camera, t.keypoints, trunkMask({FEATURE_HEAD, FEATURE_L_WRIST, FEATURE_R_SHOULDER}), t.body);
        FAIL() << "two trunk points accepted";
    }
    catch (const cv::Exception& e)
    {
        EXPECT_TRUE(isUnsolvableGeometry(e)) << e.err;
        EXPECT_NE(e.err.find("not enough trunk points"), std::string::npos) << e.err;
    }
    std::vector<Point2d> bad = t.keypoints;
    bad[FEATURE_HEAD].x = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(fitter->fit(t.camera, bad, std::vector<uchar>(FEATURE_COUNT, 1), t.body), cv::Exception);
    EXPECT_THROW(fitter->fit(t.camera, std::vector<Point2d>(3), std::vector<uchar>(FEATURE_COUNT, 1), t.body),
                 cv::Exception);
}

TEST(Sportpose_TrunkEPnPFitter, threePointsGiveAnExactCandidate)
{
    std::mt19937 rng(15);
    const Ptr<TrunkEPnPFitter> fitter = TrunkEPnPFitter::create();
    for (int trial = 0; trial < 40; ++trial)
    {
        const TrunkTruth t = randomTrunk(rng, 5 * CV_PI / 180);
        const TrunkFit fit =
            fitter->fit(t.camera, t.keypoints, trunkMask({FEATURE_L_HIP, FEATURE_R_HIP, FEATURE_HEAD}), t.body);
        EXPECT_EQ(fit.points, 3);
        EXPECT_LT(fit.rms_px, 1e-6);  // three points are reproduced exactly; which root is a guess
        EXPECT_GE(fit.candidates, 1);
    }
}

TEST(Sportpose_TrunkEPnPFitter, refineKeepsTheBranchAndFollowsTheBody)
{
    std::mt19937 rng(16);
    std::normal_distribution<double> noise(0, 0.5);
    const Ptr<TrunkEPnPFitter> fitter = TrunkEPnPFitter::create();
    const std::vector<uchar> all(FEATURE_COUNT, 1);
    for (int trial = 0; trial < 30; ++trial)
    {
        TrunkTruth t = randomTrunk(rng, 10 * CV_PI / 180);
        for (Point2d& p : t.keypoints)
            p += Point2d(noise(rng), noise(rng));
        const TrunkFit fit = fitter->fit(t.camera, t.keypoints, all, t.body);
        // From its own result refine changes nothing; from a slightly scaled body it moves a little.
        const TrunkFit same = fitter->refine(t.camera, t.keypoints, all, t.body, fit);
        EXPECT_LT(angleBetween(same.world_R_pelvis, fit.world_R_pelvis), 1e-6);
        EXPECT_LT(norm(same.world_t_pelvis - fit.world_t_pelvis), 1e-6);
        EXPECT_NEAR(same.rms_px, fit.rms_px, 1e-6);
        BodyDimensions bigger = t.body;
        bigger.pelvis_width *= 1.01;
        bigger.thoracic *= 1.01;
        const TrunkFit moved = fitter->refine(t.camera, t.keypoints, all, bigger, fit);
        EXPECT_LT(angleBetween(moved.world_R_pelvis, fit.world_R_pelvis), 0.05);
        EXPECT_GT(norm(moved.world_t_pelvis - t.camera.position()), norm(fit.world_t_pelvis - t.camera.position()) - 1e-9)
            << "a bigger trunk is seen farther away";
    }
}

TEST(Sportpose_TrunkEPnPFitter, candidatesHoldTheTruthAndStartWithTheFit)
{
    // Leaning trunks at 1 px noise: the candidates are the poses the marks cannot tell apart, the first is fit()'s,
    // every one explains the marks within the tolerance, and the true pose is among them even where the most
    // upright (the first) is its mirror image.
    std::mt19937 rng(14);
    const Ptr<TrunkEPnPFitter> fitter = TrunkEPnPFitter::create();
    int truth_first = 0, truth_later = 0, several = 0;
    const int n_trials = 200;
    for (int trial = 0; trial < n_trials; ++trial)
    {
        const TrunkTruth t = noisyTrunk(rng, 40 * CV_PI / 180, 1.0);
        const std::vector<TrunkFit> candidates =
            fitter->fitCandidates(t.camera, t.keypoints, kEveryTrunkPoint, t.body);
        ASSERT_FALSE(candidates.empty());
        const TrunkFit fit = fitter->fit(t.camera, t.keypoints, kEveryTrunkPoint, t.body);
        EXPECT_LT(angleBetween(fit.world_R_pelvis, candidates[0].world_R_pelvis), 1e-12) << "trial " << trial;
        EXPECT_EQ(fit.ambiguity_px, candidates[0].ambiguity_px) << "trial " << trial;
        double best_rms = 1e9;
        for (const TrunkFit& c : candidates)
            best_rms = std::min(best_rms, c.rms_px);
        int nearest = -1;
        double nearest_angle = 1e9;
        for (int i = 0; i < (int)candidates.size(); ++i)
        {
            EXPECT_LE(candidates[i].rms_px, best_rms + std::max(1.0, best_rms) + 1e-12) << "trial " << trial;
            const double a = angleBetween(candidates[i].world_R_pelvis, t.world_R_pelvis);
            if (a < nearest_angle)
                nearest_angle = a, nearest = i;
        }
        several += candidates.size() > 1;
        if (nearest_angle < 10 * CV_PI / 180)
            ++(nearest == 0 ? truth_first : truth_later);
    }
    std::printf("trunk candidates: truth first %d, among the others %d, of %d (%d with several)\n", truth_first,
                truth_later, n_trials, several);
    // Measured: the truth (within 10 deg) first 181, among the others 17, of 200; every trial had several.
    EXPECT_GE(truth_first + truth_later, n_trials * 95 / 100);
    EXPECT_GT(truth_later, 0);  // the most upright is not always the true one: the others are worth keeping
}
