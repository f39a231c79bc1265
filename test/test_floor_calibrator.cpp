// This file is part of sportpose. Tests of FloorCalibrator and the floor helpers (paper section 3.2), against
// synthetic broadcast cameras (test/synthetic_views.hpp) whose truth is known exactly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include <opencv2/sportpose.hpp>

#include "synthetic_views.hpp"

using namespace cv;
using namespace cv::sportpose;
using namespace sportpose_test;

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

FloorCalibrator::Params paramsFor(const SyntheticView& v)
{
    FloorCalibrator::Params p;
    p.image_size = v.image_size;
    return p;
}

double relativeFocalError(const FloorCalibration& c, const SyntheticView& v)
{
    return std::abs(c.camera.fx - v.camera.fx) / v.camera.fx;
}

// Largest distance between the true and the solved image of the rectangle's corners and centre, and of the
// camera centres, and the angle between the rotations: the whole camera, not only the focal.
void expectSameCamera(const PinholeCamera& solved, const PinholeCamera& truth, double position_tol_m,
                      double angle_tol_rad, const std::string& where)
{
    EXPECT_NEAR(solved.fx, truth.fx, 1e-9 * truth.fx) << where;
    EXPECT_EQ(solved.fx, solved.fy) << where;
    EXPECT_NEAR(solved.cx, truth.cx, 1e-12) << where;
    EXPECT_NEAR(solved.cy, truth.cy, 1e-12) << where;
    EXPECT_LT(norm(solved.position() - truth.position()), position_tol_m) << where;
    Vec3d delta;
    Rodrigues(Mat(solved.R() * truth.R().t()), delta);
    EXPECT_LT(norm(delta), angle_tol_rad) << where;
}

// The Cramer-Rao bound of the focal, in pixels, for independent Gaussian noise of `sigma` pixels on every
// coordinate: sigma * sqrt([(J'J)^-1]_ff) with J the Jacobian of every projected point with respect to
// (f, rvec_k, tvec_k of every view), computed here by central differences of PinholeCamera::project, so that
// the bound does not depend on the calibrator's own derivatives. With `shared`, one focal for all views.
double focalCramerRao(const std::vector<PinholeCamera>& cameras, const std::vector<std::vector<Vec3d>>& world,
                      double sigma)
{
    const int n_views = (int)cameras.size();
    const int n_params = 1 + 6 * n_views;
    int n_rows = 0;
    for (const auto& w : world)
        n_rows += 2 * (int)w.size();
    Mat J = Mat::zeros(n_rows, n_params, CV_64F);
    int row0 = 0;
    for (int v = 0; v < n_views; ++v)
    {
        for (int k = 0; k < 7; ++k)
        {
            const int col = k == 0 ? 0 : 1 + 6 * v + (k - 1);
            PinholeCamera plus = cameras[v], minus = cameras[v];
            double h;
            if (k == 0)
            {
                h = 1e-5 * cameras[v].fx;
                plus.fx = plus.fy = cameras[v].fx + h;
                minus.fx = minus.fy = cameras[v].fx - h;
            }
            else if (k <= 3)
            {
                h = 1e-6;
                plus.rvec[k - 1] += h;
                minus.rvec[k - 1] -= h;
            }
            else
            {
                h = 1e-6 * std::max(1.0, norm(cameras[v].tvec));
                plus.tvec[k - 4] += h;
                minus.tvec[k - 4] -= h;
            }
            for (size_t i = 0; i < world[v].size(); ++i)
            {
                const Point2d d = (plus.project(world[v][i]) - minus.project(world[v][i])) * (0.5 / h);
                J.at<double>(row0 + 2 * (int)i, col) = d.x;
                J.at<double>(row0 + 2 * (int)i + 1, col) = d.y;
            }
        }
        row0 += 2 * (int)world[v].size();
    }
    Mat cov;
    invert(J.t() * J, cov, DECOMP_SVD);
    return sigma * std::sqrt(cov.at<double>(0, 0));
}

double focalCramerRao(const SyntheticView& v, const std::vector<Point2d>& floor_points, double sigma)
{
    std::vector<Vec3d> world;
    for (const Point2d& p : floor_points)
        world.push_back(v.floorToWorld(p));
    return focalCramerRao({v.camera}, {world}, sigma);
}

double median(std::vector<double> x)
{
    std::sort(x.begin(), x.end());
    const size_t n = x.size();
    return n % 2 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
}

// Every noise-free view of the set is recovered: the focal to `focal_tol` relative, the rest of the camera,
// the corner order and a zero residual. Returns the largest relative focal error.
double expectNoiseFreeRecovery(const BroadcastRanges& ranges, int n_views, unsigned seed, double focal_tol)
{
    std::mt19937 rng(seed);
    double worst = 0;
    int clockwise = 0;
    for (int i = 0; i < n_views; ++i)
    {
        const SyntheticView v = randomBroadcastView(rng, ranges);
        const std::string where = cv::format("view %d (f = %.0f, camera at %.1f, %.1f, %.1f)", i, v.camera.fx,
                                             v.camera.position()[0], v.camera.position()[1],
                                             v.camera.position()[2]);
        FloorCalibration c;
        // Exact marks: their noise is tiny, so no view is rejected for a focal that 1 px marks would not fix.
        FloorCalibrator::Params p = paramsFor(v);
        p.point_noise_px = 1e-3;
        try
        {
            c = FloorCalibrator::create(p)->calibrate(v.image_corners, v.rect_size);
        }
        catch (const cv::Exception& e)
        {
            ADD_FAILURE() << where << ": " << e.what();
            continue;
        }
        worst = std::max(worst, relativeFocalError(c, v));
        EXPECT_LT(relativeFocalError(c, v), focal_tol) << where;
        EXPECT_EQ(c.floor_y_sign, v.floor_y_sign) << where;
        const double size = norm(v.camera.position() - v.world_corners[0]);
        expectSameCamera(c.camera, v.camera, 1e-7 * size, 1e-8, where);
        EXPECT_LT(c.rms_px, 1e-6) << where;
        EXPECT_GT(c.focal_std_px, 0) << where;
        // Converged: the refinement stopped on its own, not on the iteration cap.
        EXPECT_LT(c.iterations, p.max_iterations) << where;
        EXPECT_TRUE(c.converged) << where;
        clockwise += v.floor_y_sign < 0;
    }
    // The set exercises both corner orders.
    EXPECT_GT(clockwise, n_views / 5);
    EXPECT_LT(clockwise, n_views - n_views / 5);
    return worst;
}

}  // namespace

// ---------------------------------------------------------------------------------------------------------------
// Noise-free recovery

TEST(Sportpose_FloorCalibrator, recoversNoiseFreeBroadcastViews)
{
    const double worst = expectNoiseFreeRecovery(BroadcastRanges(), 300, 20141, 1e-9);
    std::printf("[ figures  ] broadcast views: max relative focal error %.2e\n", worst);
}

TEST(Sportpose_FloorCalibrator, recoversNoiseFreeTelephotoViews)
{
    BroadcastRanges r;
    r.focal_min = 6000;
    r.focal_max = 9000;
    const double worst = expectNoiseFreeRecovery(r, 100, 20142, 1e-9);
    std::printf("[ figures  ] telephoto views: max relative focal error %.2e\n", worst);
}

TEST(Sportpose_FloorCalibrator, recoversNoiseFreeNearFrontoParallelViews)
{
    BroadcastRanges r;
    r.tilt_min = 5 * CV_PI / 180;
    r.tilt_max = 15 * CV_PI / 180;
    r.height_min = 20;
    r.height_max = 60;
    r.focal_min = 1000;
    r.focal_max = 3000;
    const double worst = expectNoiseFreeRecovery(r, 100, 20143, 1e-9);
    std::printf("[ figures  ] near-fronto-parallel views: max relative focal error %.2e\n", worst);
}

// ---------------------------------------------------------------------------------------------------------------
// Fixed views used below

namespace {

// The main camera of a 40 x 20 court at midfield: 18 m up, 45 m back from the near side line.
SyntheticView midfieldView(int floor_y_sign = 1, double focal = 2100)
{
    const Size image(1920, 1080);
    const Point2d pp(959.5, 539.5);
    const Vec3d centre(20, floor_y_sign * 10, 0);
    const Vec3d position = centre + Vec3d(3, -floor_y_sign * 55.0, 18);
    return makeView(lookAtCamera(focal, pp, position, centre, 0.01), image, Size2d(40, 20), floor_y_sign);
}

// A camera `height` metres above the court centre whose optical axis is `tilt` radians off the vertical.
SyntheticView overheadView(double tilt, double focal = 1000, double height = 30)
{
    const Vec3d centre(20, 10, 0);
    const Vec3d position = centre + Vec3d(0, -height * std::tan(tilt), height);
    return makeView(lookAtCamera(focal, Point2d(959.5, 539.5), position, centre, 0.2), Size(1920, 1080),
                    Size2d(40, 20), 1);
}

// The corners of a court and the points a user could add: the mid-points of the sides and the centre mark.
std::vector<Point2d> courtFloorPoints(Size2d rect)
{
    std::vector<Point2d> p = rectangleFloorPoints(rect);
    const double A = rect.width, B = rect.height;
    for (const Point2d& q : {Point2d(A / 2, 0), Point2d(A, B / 2), Point2d(A / 2, B), Point2d(0, B / 2),
                             Point2d(A / 2, B / 2), Point2d(A / 4, B / 4), Point2d(3 * A / 4, 3 * B / 4)})
        p.push_back(q);
    return p;
}

struct FocalStats
{
    double rmse = 0, std = 0, mean_reported_std = 0;
    int failures = 0;
};

// Monte-Carlo of the focal of `calibrate(noisy points)` at `sigma` pixels of noise on every coordinate.
template <typename Solve>
FocalStats focalMonteCarlo(double true_focal, int trials, std::mt19937& rng, Solve solve)
{
    std::vector<double> errors, reported;
    FocalStats s;
    for (int t = 0; t < trials; ++t)
    {
        try
        {
            const FloorCalibration c = solve(rng);
            errors.push_back(c.camera.fx - true_focal);
            reported.push_back(c.focal_std_px);
        }
        catch (const cv::Exception&)
        {
            ++s.failures;
        }
    }
    double sum = 0, sq = 0, rep = 0;
    for (size_t i = 0; i < errors.size(); ++i)
    {
        sum += errors[i];
        sq += errors[i] * errors[i];
        rep += reported[i];
    }
    const double n = (double)errors.size();
    s.rmse = std::sqrt(sq / n);
    s.std = std::sqrt(std::max(0.0, sq / n - (sum / n) * (sum / n)) * n / (n - 1));
    s.mean_reported_std = rep / n;
    return s;
}

}  // namespace

// ---------------------------------------------------------------------------------------------------------------
// Conventions: the world frame attached to the rectangle, corner orders

TEST(Sportpose_FloorCalibrator, attachesTheWorldFrameToTheRectangle)
{
    for (int sign : {1, -1})
    {
        const SyntheticView v = midfieldView(sign);
        ASSERT_TRUE(insideImage(v.image_corners, v.image_size, 0.0));
        const FloorCalibration c = FloorCalibrator::create(paramsFor(v))->calibrate(v.image_corners, v.rect_size);
        EXPECT_EQ(c.floor_y_sign, sign);
        const double A = v.rect_size.width, B = v.rect_size.height;
        // c1 at the origin, c2 on +X, c4 on +-Y, and every corner's image where it was marked.
        const Vec3d expected[4] = {Vec3d(0, 0, 0), Vec3d(A, 0, 0), Vec3d(A, sign * B, 0), Vec3d(0, sign * B, 0)};
        for (int i = 0; i < 4; ++i)
        {
            EXPECT_EQ(c.floorToWorld(v.floor_corners[i]), expected[i]) << "corner " << i + 1;
            EXPECT_LT(norm(c.camera.project(expected[i]) - v.image_corners[i]), 1e-6) << "corner " << i + 1;
            EXPECT_GT(c.camera.toCamera(expected[i])[2], 0) << "corner " << i + 1;
        }
        // Z up towards the camera, right-handed (R is a rotation).
        EXPECT_GT(c.camera.position()[2], 0);
        EXPECT_NEAR(c.camera.position()[2], 18.0, 1e-6);
        EXPECT_NEAR(determinant(c.camera.R()), 1.0, 1e-12);
        expectSameCamera(c.camera, v.camera, 1e-6, 1e-9, cv::format("sign %d", sign));
    }
}

TEST(Sportpose_FloorCalibrator, acceptsBothCornerOrders)
{
    // One image, its corners given both ways round: c1 c2 c3 c4 of A x B and c1 c4 c3 c2 of B x A.
    const SyntheticView v = midfieldView(1);
    const Ptr<FloorCalibrator> calibrator = FloorCalibrator::create(paramsFor(v));
    const FloorCalibration ccw = calibrator->calibrate(v.image_corners, v.rect_size);
    const std::vector<Point2d> reversed = {v.image_corners[0], v.image_corners[3], v.image_corners[2],
                                           v.image_corners[1]};
    const FloorCalibration cw = calibrator->calibrate(reversed, Size2d(v.rect_size.height, v.rect_size.width));
    EXPECT_EQ(ccw.floor_y_sign, 1);
    EXPECT_EQ(cw.floor_y_sign, -1);
    EXPECT_NEAR(cw.camera.fx, ccw.camera.fx, 1e-9 * ccw.camera.fx);
    // The second world frame is the first turned by -90 degrees about Z: (x, y, z) -> (y, -x, z).
    const Vec3d p1 = ccw.camera.position(), p2 = cw.camera.position();
    EXPECT_LT(norm(p2 - Vec3d(p1[1], -p1[0], p1[2])), 1e-6);
    for (int i = 0; i < 4; ++i)
        EXPECT_LT(norm(cw.camera.project(cw.floorToWorld(rectangleFloorPoints(Size2d(20, 40))[i])) - reversed[i]),
                  1e-6);
    // Every other starting corner works as well.
    for (int start = 1; start < 4; ++start)
    {
        std::vector<Point2d> rotated;
        for (int i = 0; i < 4; ++i)
            rotated.push_back(v.image_corners[(start + i) % 4]);
        const Size2d rect = start % 2 ? Size2d(20, 40) : Size2d(40, 20);
        const FloorCalibration c = calibrator->calibrate(rotated, rect);
        EXPECT_EQ(c.floor_y_sign, 1) << "start " << start;
        EXPECT_NEAR(c.camera.position()[2], p1[2], 1e-6) << "start " << start;
        EXPECT_NEAR(c.camera.fx, ccw.camera.fx, 1e-9 * ccw.camera.fx) << "start " << start;
    }
}

TEST(Sportpose_FloorCalibrator, rejectsBowTieCornerOrder)
{
    const SyntheticView v = midfieldView(1);
    const Ptr<FloorCalibrator> calibrator = FloorCalibrator::create(paramsFor(v));
    const std::vector<Point2d>& c = v.image_corners;
    for (const std::vector<Point2d>& bow_tie : {std::vector<Point2d>{c[0], c[2], c[1], c[3]},
                                                std::vector<Point2d>{c[0], c[1], c[3], c[2]}})
    {
        try
        {
            calibrator->calibrate(bow_tie, v.rect_size);
            ADD_FAILURE() << "a bow-tie corner order was accepted";
        }
        catch (const cv::Exception& e)
        {
            EXPECT_FALSE(isUnsolvableGeometry(e)) << e.what();  // a marking mistake: bad input
            EXPECT_NE(std::string(e.err).find("order"), std::string::npos) << e.err;
        }
    }
}

// ---------------------------------------------------------------------------------------------------------------
// Accuracy under noise

TEST(Sportpose_FloorCalibrator, focalRmseAttainsTheCramerRaoBound)
{
    // With 1 px noise the refined focal is a maximum-likelihood estimate: its RMSE must be the bound that the
    // Jacobian gives, not worse (a bad parameter scaling, an early stop or an unweighted closed form shows
    // up here as a ratio well above one).
    std::mt19937 rng(314159);
    std::vector<double> ratios;
    const int n_views = 24, trials = 250;
    for (int i = 0; i < n_views; ++i)
    {
        const SyntheticView v = randomBroadcastView(rng);
        const double bound = focalCramerRao(v, v.floor_corners, 1.0);
        const Ptr<FloorCalibrator> calibrator = FloorCalibrator::create(paramsFor(v));
        const FocalStats s = focalMonteCarlo(v.camera.fx, trials, rng, [&](std::mt19937& r) {
            return calibrator->calibrate(addNoise(v.image_corners, 1.0, r), v.rect_size);
        });
        const double ratio = s.rmse / bound;
        ratios.push_back(ratio);
        // Where the linearisation holds (sigma_f < 5 % of f) each view on its own is efficient; the Monte-Carlo
        // estimate of the RMSE itself scatters by 1 / sqrt(2 * trials) = 4.5 %.
        if (bound < 0.05 * v.camera.fx)
        {
            EXPECT_EQ(s.failures, 0) << "view " << i;
            EXPECT_GT(ratio, 0.75) << "view " << i << ", f = " << v.camera.fx << ", bound " << bound;
            EXPECT_LT(ratio, 1.25) << "view " << i << ", f = " << v.camera.fx << ", bound " << bound;
        }
    }
    const double med = median(ratios);
    std::printf("[ figures  ] focal RMSE / Cramer-Rao bound at 1 px: median %.3f, min %.3f, max %.3f over %d "
                "views\n", med, *std::min_element(ratios.begin(), ratios.end()),
                *std::max_element(ratios.begin(), ratios.end()), n_views);
    EXPECT_GT(med, 0.85);
    EXPECT_LT(med, 1.15);
}

TEST(Sportpose_FloorCalibrator, focalStdIsTheCramerRaoBoundAndTheMonteCarloSpread)
{
    std::mt19937 rng(2718);
    for (int i = 0; i < 6; ++i)
    {
        const SyntheticView v = randomBroadcastView(rng);
        FloorCalibrator::Params p = paramsFor(v);
        p.point_noise_px = 2.0;
        const FloorCalibration exact = FloorCalibrator::create(p)->calibrate(v.image_corners, v.rect_size);
        // At the truth, focal_std_px is the bound, scaled by the stated point noise.
        EXPECT_NEAR(exact.focal_std_px, focalCramerRao(v, v.floor_corners, 2.0),
                    1e-5 * exact.focal_std_px) << "view " << i;
        // Under 1 px noise the reported figure matches the spread of the estimates.
        p.point_noise_px = 1.0;
        const Ptr<FloorCalibrator> calibrator = FloorCalibrator::create(p);
        const FocalStats s = focalMonteCarlo(v.camera.fx, 300, rng, [&](std::mt19937& r) {
            return calibrator->calibrate(addNoise(v.image_corners, 1.0, r), v.rect_size);
        });
        if (s.mean_reported_std > 0.05 * v.camera.fx)
            continue;  // outside the linear regime the spread is not Gaussian: nothing to compare
        EXPECT_NEAR(s.mean_reported_std / s.std, 1.0, 0.15) << "view " << i << ": reported " << s.mean_reported_std
                                                            << " px, Monte-Carlo " << s.std << " px";
    }
}

TEST(Sportpose_FloorCalibrator, sharedFocalOverKeyframesBeatsOneView)
{
    // Five key-frames of one clip (one focal, one court, corners marked the same way round), 1 px noise.
    std::mt19937 rng(1618);
    BroadcastRanges r;
    r.focal_min = r.focal_max = 3500;
    r.max_rect_a = 28;
    r.max_rect_b = 15;
    r.fixed_rect = true;
    r.floor_y_sign = 1;
    std::vector<SyntheticView> views;
    for (int k = 0; k < 5; ++k)
        views.push_back(randomBroadcastView(rng, r));
    const Ptr<FloorCalibrator> calibrator = FloorCalibrator::create(paramsFor(views[0]));

    const FocalStats single = focalMonteCarlo(3500, 150, rng, [&](std::mt19937& g) {
        return calibrator->calibrate(addNoise(views[0].image_corners, 1.0, g), views[0].rect_size);
    });
    const FocalStats shared = focalMonteCarlo(3500, 150, rng, [&](std::mt19937& g) {
        std::vector<std::vector<Point2d>> image, floor;
        for (const SyntheticView& v : views)
        {
            image.push_back(addNoise(v.image_corners, 1.0, g));
            floor.push_back(v.floor_corners);
        }
        const std::vector<FloorCalibration> out = calibrator->calibrateViews(image, floor);
        EXPECT_EQ(out.size(), views.size());
        for (const FloorCalibration& c : out)
            EXPECT_EQ(c.camera.fx, out[0].camera.fx);  // one focal
        return out[0];
    });
    std::vector<PinholeCamera> cameras;
    std::vector<std::vector<Vec3d>> world;
    for (const SyntheticView& v : views)
    {
        cameras.push_back(v.camera);
        world.push_back(v.world_corners);
    }
    const double shared_bound = focalCramerRao(cameras, world, 1.0);
    const double single_bound = focalCramerRao(views[0], views[0].floor_corners, 1.0);
    // Better than the best of the key-frames alone, not only than the first.
    for (const SyntheticView& v : views)
        EXPECT_LT(shared_bound, 0.9 * focalCramerRao(v, v.floor_corners, 1.0));
    std::printf("[ figures  ] focal RMSE at 1 px: one view %.1f px (bound %.1f), five shared %.1f px (bound %.1f)\n",
                single.rmse, single_bound, shared.rmse, shared_bound);
    EXPECT_EQ(shared.failures, 0);
    EXPECT_LT(shared.rmse, 0.85 * single.rmse);
    EXPECT_NEAR(single.rmse / single_bound, 1.0, 0.2);
    EXPECT_NEAR(shared.rmse / shared_bound, 1.0, 0.2);
    // The shared focal's reported uncertainty is the joint one, not a single view's.
    EXPECT_NEAR(shared.mean_reported_std / shared_bound, 1.0, 0.2);
}

TEST(Sportpose_FloorCalibrator, sharedFocalOverManyKeyframes)
{
    // A long clip: many floor key-frames, one focal. Noise-free every camera comes back and the shared focal's
    // uncertainty is the joint bound of all of them; under noise the estimate stays within it.
    std::mt19937 rng(777);
    BroadcastRanges r;
    r.focal_min = r.focal_max = 2800;
    r.max_rect_a = 30;
    r.max_rect_b = 15;
    r.fixed_rect = true;
    r.floor_y_sign = -1;
    std::vector<SyntheticView> views;
    std::vector<std::vector<Point2d>> image, noisy, floor;
    std::vector<PinholeCamera> cameras;
    std::vector<std::vector<Vec3d>> world;
    for (int k = 0; k < 40; ++k)
    {
        views.push_back(randomBroadcastView(rng, r));
        image.push_back(views.back().image_corners);
        noisy.push_back(addNoise(views.back().image_corners, 1.0, rng));
        floor.push_back(views.back().floor_corners);
        cameras.push_back(views.back().camera);
        world.push_back(views.back().world_corners);
    }
    const Ptr<FloorCalibrator> calibrator = FloorCalibrator::create(paramsFor(views[0]));
    const std::vector<FloorCalibration> exact = calibrator->calibrateViews(image, floor);
    ASSERT_EQ(exact.size(), views.size());
    const double bound = focalCramerRao(cameras, world, 1.0);
    for (size_t k = 0; k < views.size(); ++k)
    {
        const std::string where = cv::format("view %d", (int)k);
        EXPECT_EQ(exact[k].floor_y_sign, -1) << where;
        expectSameCamera(exact[k].camera, views[k].camera, 1e-6, 1e-9, where);
        EXPECT_LT(exact[k].rms_px, 1e-6) << where;
        EXPECT_NEAR(exact[k].focal_std_px, bound, 1e-5 * bound) << where;
        EXPECT_LT(exact[k].iterations, calibrator->getParams().max_iterations) << where;
    }
    const std::vector<FloorCalibration> fit = calibrator->calibrateViews(noisy, floor);
    EXPECT_LT(std::abs(fit[0].camera.fx - 2800), 4 * bound);
    EXPECT_NEAR(fit[0].focal_std_px / bound, 1.0, 0.1);
    // Each view's rms is its own residual: the sum of their squares is the whole fit's.
    for (size_t k = 0; k < views.size(); ++k)
    {
        double sq = 0;
        for (int i = 0; i < 4; ++i)
        {
            const Point2d d = fit[k].camera.project(fit[k].floorToWorld(floor[k][i])) - noisy[k][i];
            sq += d.dot(d);
        }
        EXPECT_NEAR(fit[k].rms_px, std::sqrt(sq / 4), 1e-9) << "view " << k;
        EXPECT_EQ(fit[k].camera.fx, fit[0].camera.fx);
    }
}

TEST(Sportpose_FloorCalibrator, perViewFocalFollowsTheZoom)
{
    std::mt19937 rng(4242);
    BroadcastRanges r;
    r.max_rect_a = 24;
    r.max_rect_b = 12;
    r.fixed_rect = true;
    r.floor_y_sign = -1;
    std::vector<SyntheticView> views;
    std::vector<std::vector<Point2d>> image, floor;
    for (double f : {1500.0, 2600.0, 4100.0, 5200.0})
    {
        r.focal_min = r.focal_max = f;
        views.push_back(randomBroadcastView(rng, r));
        image.push_back(views.back().image_corners);
        floor.push_back(views.back().floor_corners);
    }
    FloorCalibrator::Params p = paramsFor(views[0]);
    p.per_view_focal = true;
    const std::vector<FloorCalibration> zoom = FloorCalibrator::create(p)->calibrateViews(image, floor);
    ASSERT_EQ(zoom.size(), views.size());
    for (size_t k = 0; k < views.size(); ++k)
    {
        EXPECT_LT(relativeFocalError(zoom[k], views[k]), 1e-9) << "view " << k;
        EXPECT_EQ(zoom[k].floor_y_sign, -1);
        expectSameCamera(zoom[k].camera, views[k].camera, 1e-6, 1e-9, cv::format("view %d", (int)k));
        EXPECT_LT(zoom[k].rms_px, 1e-6);
        // Each focal's uncertainty is that view's own.
        EXPECT_NEAR(zoom[k].focal_std_px, focalCramerRao(views[k], views[k].floor_corners, 1.0),
                    1e-4 * zoom[k].focal_std_px);
    }
    // Forcing one focal on a zooming clip cannot fit every view.
    p.per_view_focal = false;
    p.max_relative_focal_std = 10;
    const std::vector<FloorCalibration> one = FloorCalibrator::create(p)->calibrateViews(image, floor);
    double worst_rms = 0;
    for (const FloorCalibration& c : one)
        worst_rms = std::max(worst_rms, c.rms_px);
    EXPECT_GT(worst_rms, 1.0);
}

TEST(Sportpose_FloorCalibrator, extraFloorPointsAreUsed)
{
    const SyntheticView v = midfieldView(-1);
    const std::vector<Point2d> floor = courtFloorPoints(v.rect_size);
    const std::vector<Point2d> image = v.project(floor);
    ASSERT_TRUE(insideImage(image, v.image_size, 0.0));
    const Ptr<FloorCalibrator> calibrator = FloorCalibrator::create(paramsFor(v));
    // Noise-free: exact, Point2f input too.
    const FloorCalibration exact = calibrator->calibrateFloorPoints(image, floor);
    EXPECT_LT(relativeFocalError(exact, v), 1e-9);
    EXPECT_EQ(exact.floor_y_sign, -1);
    expectSameCamera(exact.camera, v.camera, 1e-6, 1e-9, "eleven points");
    std::vector<Point2f> image_f(image.begin(), image.end()), floor_f(floor.begin(), floor.end());
    EXPECT_LT(relativeFocalError(calibrator->calibrateFloorPoints(image_f, floor_f), v), 1e-5);
    // The corners alone through calibrateFloorPoints are calibrate().
    const std::vector<Point2d> corners(image.begin(), image.begin() + 4);
    EXPECT_NEAR(calibrator->calibrateFloorPoints(corners, v.floor_corners).camera.fx,
                calibrator->calibrate(corners, v.rect_size).camera.fx, 1e-9 * v.camera.fx);
    // Every point counts: one wrong extra point moves the camera and leaves a residual.
    std::vector<Point2d> one_wrong = image;
    one_wrong.back().x += 5;
    const FloorCalibration moved = calibrator->calibrateFloorPoints(one_wrong, floor);
    EXPECT_GT(moved.rms_px, 0.5);
    EXPECT_GT(std::abs(moved.camera.fx - v.camera.fx), 1e-3);
    // Under noise all points are weighed as the maximum-likelihood estimate does: the focal attains the bound
    // of all points, lower than the corners' own.
    std::mt19937 rng(99);
    const FocalStats four = focalMonteCarlo(v.camera.fx, 300, rng, [&](std::mt19937& g) {
        return calibrator->calibrate(addNoise(v.image_corners, 1.0, g), v.rect_size);
    });
    const FocalStats eleven = focalMonteCarlo(v.camera.fx, 300, rng, [&](std::mt19937& g) {
        return calibrator->calibrateFloorPoints(addNoise(image, 1.0, g), floor);
    });
    const double bound4 = focalCramerRao(v, v.floor_corners, 1.0), bound11 = focalCramerRao(v, floor, 1.0);
    EXPECT_LT(bound11, 0.95 * bound4);
    EXPECT_NEAR(four.rmse / bound4, 1.0, 0.15);
    EXPECT_NEAR(eleven.rmse / bound11, 1.0, 0.15);
    EXPECT_NEAR(eleven.mean_reported_std / bound11, 1.0, 0.05);
    // The rms of a noisy fit is the residual's: about sigma * sqrt(2 - 14 / 11) for 11 points, 7 parameters.
    const FloorCalibration noisy = calibrator->calibrateFloorPoints(addNoise(image, 1.0, rng), floor);
    EXPECT_GT(noisy.rms_px, 0.2);
    EXPECT_LT(noisy.rms_px, 2.5);
}

// ---------------------------------------------------------------------------------------------------------------
// Fixed focal, principal point

TEST(Sportpose_FloorCalibrator, fixedFocalSolvesFrontoParallelView)
{
    const SyntheticView v = overheadView(0.0);
    ASSERT_TRUE(insideImage(v.image_corners, v.image_size, 0.0));
    FloorCalibrator::Params p = paramsFor(v);
    // Without the focal: unobservable, said so.
    try
    {
        FloorCalibrator::create(p)->calibrate(v.image_corners, v.rect_size);
        ADD_FAILURE() << "a fronto-parallel view gave a focal";
    }
    catch (const cv::Exception& e)
    {
        EXPECT_TRUE(isUnsolvableGeometry(e)) << e.what();
        EXPECT_NE(std::string(e.err).find("focal"), std::string::npos) << e.err;
    }
    // With it: the rest of the camera.
    p.focal = v.camera.fx;
    const FloorCalibration c = FloorCalibrator::create(p)->calibrate(v.image_corners, v.rect_size);
    EXPECT_EQ(c.camera.fx, v.camera.fx);
    EXPECT_EQ(c.camera.fy, v.camera.fy);
    EXPECT_TRUE(std::isnan(c.focal_std_px));
    EXPECT_EQ(c.floor_y_sign, 1);
    expectSameCamera(c.camera, v.camera, 1e-6, 1e-9, "fronto-parallel");
    EXPECT_LT(c.rms_px, 1e-6);
}

TEST(Sportpose_FloorCalibrator, fixedFocalOnAnObliqueView)
{
    const SyntheticView v = midfieldView(-1);
    FloorCalibrator::Params p = paramsFor(v);
    p.focal = v.camera.fx;
    const FloorCalibration c = FloorCalibrator::create(p)->calibrate(v.image_corners, v.rect_size);
    EXPECT_EQ(c.camera.fx, v.camera.fx);
    EXPECT_TRUE(std::isnan(c.focal_std_px));
    expectSameCamera(c.camera, v.camera, 1e-6, 1e-9, "oblique, fixed focal");
    // A wrong fixed focal is kept (it is the user's) and shows in the residual.
    p.focal = 1.3 * v.camera.fx;
    const FloorCalibration wrong = FloorCalibrator::create(p)->calibrate(v.image_corners, v.rect_size);
    EXPECT_EQ(wrong.camera.fx, p.focal);
    EXPECT_GT(wrong.rms_px, 1.0);
}

TEST(Sportpose_FloorCalibrator, rejectsNearlyFrontoParallelViewUnlessTheFocalIsGiven)
{
    // One degree off fronto-parallel: exact marks give the focal, but 1 px of marking noise would not.
    const SyntheticView v = overheadView(1.0 * CV_PI / 180);
    FloorCalibrator::Params p = paramsFor(v);
    try
    {
        const FloorCalibration c = FloorCalibrator::create(p)->calibrate(v.image_corners, v.rect_size);
        ADD_FAILURE() << "accepted a focal of " << c.camera.fx << " +- " << c.focal_std_px << " px";
    }
    catch (const cv::Exception& e)
    {
        EXPECT_TRUE(isUnsolvableGeometry(e)) << e.what();
    }
    p.point_noise_px = 0.001;  // marks this precise do observe it
    EXPECT_LT(relativeFocalError(FloorCalibrator::create(p)->calibrate(v.image_corners, v.rect_size), v), 1e-9);
    p.point_noise_px = 1;
    p.focal = v.camera.fx;
    expectSameCamera(FloorCalibrator::create(p)->calibrate(v.image_corners, v.rect_size).camera, v.camera, 1e-6,
                     1e-9, "one degree, fixed focal");
}

TEST(Sportpose_FloorCalibrator, usesTheGivenPrincipalPoint)
{
    // A camera whose principal point is off the image centre (a cropped frame).
    const Point2d pp(1010.0, 512.0);
    const Vec3d centre(20, 10, 0);
    const SyntheticView v =
        makeView(lookAtCamera(2400, pp, centre + Vec3d(-6, -70, 16), centre, -0.02), Size(1920, 1080),
                 Size2d(40, 20), 1);
    ASSERT_TRUE(insideImage(v.image_corners, v.image_size, 0.0));
    FloorCalibrator::Params p = paramsFor(v);
    p.use_principal_point = true;
    p.principal_point = pp;
    const FloorCalibration c = FloorCalibrator::create(p)->calibrate(v.image_corners, v.rect_size);
    EXPECT_EQ(c.camera.cx, pp.x);
    EXPECT_EQ(c.camera.cy, pp.y);
    EXPECT_LT(relativeFocalError(c, v), 1e-9);
    expectSameCamera(c.camera, v.camera, 1e-6, 1e-9, "given principal point");
    // The default, the image centre, is not that camera.
    p.use_principal_point = false;
    const FloorCalibration centred = FloorCalibrator::create(p)->calibrate(v.image_corners, v.rect_size);
    EXPECT_EQ(centred.camera.cx, 959.5);
    EXPECT_EQ(centred.camera.cy, 539.5);
    EXPECT_GT(centred.rms_px, 0.2);
    EXPECT_GT(norm(centred.camera.position() - v.camera.position()), 0.1);
    // The centre of another image size follows it.
    p.image_size = Size(1280, 720);
    const FloorCalibration small = FloorCalibrator::create(p)->calibrate(v.image_corners, v.rect_size);
    EXPECT_EQ(small.camera.cx, 639.5);
    EXPECT_EQ(small.camera.cy, 359.5);
}

// ---------------------------------------------------------------------------------------------------------------
// Height check and horizon

TEST(Sportpose_FloorCalibrator, verticalPoleTopBackProjectsToThePoleHeight)
{
    const SyntheticView v = midfieldView(1);
    const PinholeCamera cam = FloorCalibrator::create(paramsFor(v))->calibrate(v.image_corners, v.rect_size).camera;
    const Vec3d C = cam.position();
    for (const Vec3d& X : {Vec3d(0, 0, 0), Vec3d(40, 20, 0), Vec3d(20, 10, 0), Vec3d(7, 3, 0), Vec3d(33, 18, 5)})
    {
        for (double height : {1.8, 0.5, 2.4})
        {
            Point2d foot, top;
            verticalPoleImage(cam, X, height, foot, top);
            const Vec3d base(X[0], X[1], 0);
            EXPECT_LT(norm(foot - cam.project(base)), 1e-9);
            // The foot's ray meets the floor at the foot.
            const Vec3d d_foot = cam.rayDirection(foot);
            EXPECT_LT(norm(C + (-C[2] / d_foot[2]) * d_foot - base), 1e-6);
            // The top's ray passes through the pole's vertical line at the pole's height.
            const Vec3d d = cam.rayDirection(top), u(0, 0, 1), w0 = C - base;
            const double a = d.dot(d), b = d.dot(u), dd = d.dot(w0), e = u.dot(w0);
            const double den = a - b * b;
            ASSERT_GT(den, 1e-9);
            const double s_ray = (b * e - dd) / den, s_line = (a * e - b * dd) / den;
            EXPECT_NEAR(s_line, height, 1e-7) << "pole at " << X;
            EXPECT_LT(norm((C + s_ray * d) - (base + s_line * u)), 1e-7) << "pole at " << X;
            // Upright camera: the top is above the foot in the image.
            EXPECT_LT(top.y, foot.y);
        }
    }
    Point2d foot, top;
    verticalPoleImage(cam, Vec3d(5, 5, 0), 0.0, foot, top);
    EXPECT_LT(norm(foot - top), 1e-12);
    EXPECT_THROW(verticalPoleImage(cam, Vec3d(5, 5, 0), -1.0, foot, top), cv::Exception);
    // Behind the camera.
    const Vec3d behind = C + 10 * (C - Vec3d(20, 10, 0));
    EXPECT_THROW(verticalPoleImage(cam, Vec3d(behind[0], behind[1], 0), 1.8, foot, top), cv::Exception);
}

TEST(Sportpose_FloorCalibrator, horizonLineIsTheLimitOfFarFloorPoints)
{
    const SyntheticView v = midfieldView(-1, 2600);
    const PinholeCamera cam = FloorCalibrator::create(paramsFor(v))->calibrate(v.image_corners, v.rect_size).camera;
    const Vec3d l = horizonLine(cam);
    EXPECT_NEAR(l[0] * l[0] + l[1] * l[1], 1.0, 1e-12);
    auto side = [&](const Point2d& x) { return l[0] * x.x + l[1] * x.y + l[2]; };
    // Floor points in front of the camera are on the positive side.
    for (const Point2d& x : v.image_corners)
        EXPECT_GT(side(x), 0);
    // Floor points ever farther along the viewing direction (and to either side) approach the line.
    const Matx33d R = cam.R();
    const Vec3d C = cam.position();
    const Vec3d ahead = normalize(Vec3d(R(2, 0), R(2, 1), 0)), left(-ahead[1], ahead[0], 0);
    for (double lateral : {-0.3, 0.0, 0.2})
    {
        double previous = std::numeric_limits<double>::infinity();
        for (double range : {1e2, 1e3, 1e4, 1e5, 1e6, 1e7})
        {
            const Vec3d X = Vec3d(C[0], C[1], 0) + range * (ahead + lateral * left);
            const double s = side(cam.project(X));
            EXPECT_GT(s, 0) << "range " << range;
            EXPECT_LT(s, previous) << "range " << range;
            previous = s;
        }
        EXPECT_LT(previous, 1e-2);
    }
    // The vanishing points of the rectangle's sides, from the marked corners alone, lie on it.
    auto line = [](const Point2d& p, const Point2d& q) { return Vec3d(p.x, p.y, 1).cross(Vec3d(q.x, q.y, 1)); };
    const std::vector<Point2d>& c = v.image_corners;
    for (const Vec3d& vp : {line(c[0], c[1]).cross(line(c[3], c[2])), line(c[0], c[3]).cross(line(c[1], c[2]))})
        EXPECT_LT(std::abs(l.dot(vp)) / norm(vp), 1e-6 / std::hypot(vp[0], vp[1]) * norm(vp) + 1e-9);
    // A point high in the sky is on the other side.
    EXPECT_LT(side(cam.project(C + 1000 * ahead + Vec3d(0, 0, 500))), 0);
}

TEST(Sportpose_FloorCalibrator, horizonLineOfACameraLookingStraightDownIsRefused)
{
    // A camera from rvec is straight down only up to round-off: its horizon, 1e16 focal lengths away in a
    // direction set by that round-off, must be refused, not returned.
    for (double roll : {0.0, 0.2, 1.0, 2.5})
    {
        const Vec3d centre(20, 10, 0);
        const PinholeCamera cam =
            lookAtCamera(1000, Point2d(959.5, 539.5), centre + Vec3d(0, 0, 30), centre, roll);
        EXPECT_THROW(horizonLine(cam), cv::Exception) << "roll " << roll;
    }
    // A steep but genuine tilt still has a horizon, far above the image.
    const Vec3d l = horizonLine(overheadView(1e-3).camera);
    EXPECT_GT(std::abs(l[2]), 1e5);
}

// ---------------------------------------------------------------------------------------------------------------
// Bad input

namespace {

// The exception `f` throws; fails the test when it throws none.
template <typename F>
cv::Exception thrownBy(F f, const std::string& what)
{
    try
    {
        f();
    }
    catch (const cv::Exception& e)
    {
        return e;
    }
    ADD_FAILURE() << what << ": no cv::Exception";
    return cv::Exception();
}

}  // namespace

TEST(Sportpose_FloorCalibrator, rejectsTooFewOrTooManyPoints)
{
    const SyntheticView v = midfieldView();
    const Ptr<FloorCalibrator> calibrator = FloorCalibrator::create(paramsFor(v));
    const std::vector<Point2d>& c = v.image_corners;
    const std::vector<Point2d> three(c.begin(), c.begin() + 3), floor3(v.floor_corners.begin(),
                                                                         v.floor_corners.begin() + 3);
    for (const cv::Exception& e :
         {thrownBy([&] { calibrator->calibrate(three, v.rect_size); }, "3 corners"),
          thrownBy([&] { calibrator->calibrate(std::vector<Point2d>(), v.rect_size); }, "no corners"),
          thrownBy([&] { calibrator->calibrate(std::vector<Point2d>{c[0], c[1], c[2], c[3], c[0]}, v.rect_size); },
                   "5 corners"),
          thrownBy([&] { calibrator->calibrateFloorPoints(three, floor3); }, "3 floor points"),
          thrownBy([&] { calibrator->calibrateFloorPoints(c, floor3); }, "4 image points, 3 floor points"),
          thrownBy([&] { calibrator->calibrateViews(std::vector<std::vector<Point2d>>(),
                                                    std::vector<std::vector<Point2d>>()); }, "no views"),
          thrownBy([&] { calibrator->calibrateViews(std::vector<std::vector<Point2d>>{c, c},
                                                    std::vector<std::vector<Point2d>>{v.floor_corners}); },
                   "2 image views, 1 floor view"),
          thrownBy([&] { calibrator->calibrateViews(std::vector<std::vector<Point2d>>{c, three},
                                                    std::vector<std::vector<Point2d>>{v.floor_corners, floor3}); },
                   "a view of 3 points"),
          thrownBy([&] { calibrator->calibrate(std::vector<Point3d>(4), v.rect_size); }, "3D points"),
          thrownBy([&] { calibrator->calibrate(std::vector<Point2i>{{0, 0}, {9, 0}, {9, 9}, {0, 9}}, v.rect_size); },
                   "integer points")})
    {
        EXPECT_FALSE(isUnsolvableGeometry(e)) << e.what();
        EXPECT_FALSE(std::string(e.err).empty());
    }
}

TEST(Sportpose_FloorCalibrator, rejectsNonFinitePoints)
{
    const SyntheticView v = midfieldView();
    const Ptr<FloorCalibrator> calibrator = FloorCalibrator::create(paramsFor(v));
    for (double bad : {kNaN, kInf, -kInf})
        for (int i = 0; i < 8; ++i)
        {
            std::vector<Point2d> image = v.image_corners, floor = v.floor_corners;
            (i % 2 ? image[i / 2].y : image[i / 2].x) = bad;
            const cv::Exception e = thrownBy([&] { calibrator->calibrate(image, v.rect_size); }, "non-finite corner");
            EXPECT_FALSE(isUnsolvableGeometry(e)) << e.what();
            EXPECT_NE(std::string(e.err).find("finite"), std::string::npos) << e.err;
            (i % 2 ? floor[i / 2].y : floor[i / 2].x) = bad;
            EXPECT_FALSE(isUnsolvableGeometry(thrownBy(
                [&] { calibrator->calibrateFloorPoints(v.image_corners, floor); }, "non-finite floor point")));
        }
}

TEST(Sportpose_FloorCalibrator, rejectsRepeatedOrCollinearCornersAsUnsolvable)
{
    const SyntheticView v = midfieldView();
    const Ptr<FloorCalibrator> calibrator = FloorCalibrator::create(paramsFor(v));
    const std::vector<Point2d>& c = v.image_corners;
    const Point2d mid = 0.5 * (c[0] + c[2]);
    const std::vector<std::vector<Point2d>> bad = {
        {c[0], c[1], c[1], c[3]},                                         // repeated
        {c[0], c[0], c[2], c[3]},                                         // repeated
        {c[0], c[0], c[0], c[0]},                                         // all one point
        {c[0], mid, c[2], c[3]},                                          // c1 c2 c3 collinear
        {c[0], c[1], c[2], 0.5 * (c[2] + c[0])},                          // c1 c3 c4 collinear
        {c[0], 0.3 * c[0] + 0.7 * c[1], c[1], 0.5 * (c[0] + c[1])},       // all four on a line
        {c[0], c[1], c[2], c[0] + 1e-11 * (c[2] - c[0])},                 // c4 within 1e-11 of c1
    };
    for (size_t k = 0; k < bad.size(); ++k)
    {
        const cv::Exception e = thrownBy([&] { calibrator->calibrate(bad[k], v.rect_size); }, "case " + std::to_string(k));
        EXPECT_TRUE(isUnsolvableGeometry(e)) << "case " << k << ": " << e.what();
    }
    // Collinear floor coordinates among the first four.
    const std::vector<Point2d> floor = {Point2d(0, 0), Point2d(10, 0), Point2d(20, 0), Point2d(0, 10)};
    EXPECT_TRUE(isUnsolvableGeometry(thrownBy([&] { calibrator->calibrateFloorPoints(c, floor); }, "floor")));
    // Extra points may be collinear with the first four (mid-points of the sides): accepted.
    const std::vector<Point2d> court = courtFloorPoints(v.rect_size);
    EXPECT_NO_THROW(calibrator->calibrateFloorPoints(v.project(court), court));
    // But the first four must fix the homography on their own.
    std::vector<Point2d> reordered = court;
    std::swap(reordered[2], reordered[4]);  // c1, c2, mid(c1 c2): collinear
    EXPECT_TRUE(isUnsolvableGeometry(
        thrownBy([&] { calibrator->calibrateFloorPoints(v.project(reordered), reordered); }, "first four")));
}

TEST(Sportpose_FloorCalibrator, rejectsNonPositiveSizes)
{
    const SyntheticView v = midfieldView();
    const Ptr<FloorCalibrator> calibrator = FloorCalibrator::create(paramsFor(v));
    for (const Size2d& rect : {Size2d(0, 20), Size2d(40, 0), Size2d(-40, 20), Size2d(40, -20), Size2d(kNaN, 20),
                               Size2d(40, kInf), Size2d(0, 0)})
    {
        const cv::Exception e =
            thrownBy([&] { calibrator->calibrate(v.image_corners, rect); }, cv::format("%g x %g", rect.width, rect.height));
        EXPECT_FALSE(isUnsolvableGeometry(e)) << e.what();
        EXPECT_NE(std::string(e.err).find("rect_size"), std::string::npos) << e.err;
        EXPECT_THROW(rectangleFloorPoints(rect), cv::Exception);
    }
    auto bad_params = [](void (*edit)(FloorCalibrator::Params&)) {
        FloorCalibrator::Params p;
        edit(p);
        const cv::Exception e = thrownBy([&] { FloorCalibrator::create(p); }, "params");
        EXPECT_FALSE(isUnsolvableGeometry(e)) << e.what();
        // setParams on an existing calibrator refuses them too and keeps the old ones.
        const Ptr<FloorCalibrator> c = FloorCalibrator::create();
        EXPECT_THROW(c->setParams(p), cv::Exception);
        EXPECT_EQ(c->getParams().image_size, Size(1920, 1080));
    };
    bad_params([](FloorCalibrator::Params& p) { p.image_size = Size(0, 1080); });
    bad_params([](FloorCalibrator::Params& p) { p.image_size = Size(1920, -1); });
    bad_params([](FloorCalibrator::Params& p) { p.focal = -1000; });
    bad_params([](FloorCalibrator::Params& p) { p.focal = kNaN; });
    bad_params([](FloorCalibrator::Params& p) { p.focal = kInf; });
    bad_params([](FloorCalibrator::Params& p) { p.max_iterations = 0; });
    bad_params([](FloorCalibrator::Params& p) { p.point_noise_px = 0; });
    bad_params([](FloorCalibrator::Params& p) { p.max_relative_focal_std = -1; });
    bad_params([](FloorCalibrator::Params& p) { p.principal_point_sigma = -0.01; });
    bad_params([](FloorCalibrator::Params& p) { p.principal_point_sigma = kNaN; });
    bad_params([](FloorCalibrator::Params& p) {
        p.use_principal_point = true;
        p.principal_point = Point2d(kNaN, 500);
    });
}

TEST(Sportpose_FloorCalibrator, rejectsViewsTurningDifferentWays)
{
    const SyntheticView a = midfieldView(1), b = midfieldView(-1);
    const Ptr<FloorCalibrator> calibrator = FloorCalibrator::create(paramsFor(a));
    const cv::Exception e = thrownBy(
        [&] {
            calibrator->calibrateViews(std::vector<std::vector<Point2d>>{a.image_corners, b.image_corners},
                                       std::vector<std::vector<Point2d>>{a.floor_corners, b.floor_corners});
        },
        "mixed corner orders");
    EXPECT_FALSE(isUnsolvableGeometry(e)) << e.what();
    EXPECT_NE(std::string(e.err).find("view 1"), std::string::npos) << e.err;
    // The same two views marked the same way round are fine, and agree.
    const std::vector<FloorCalibration> both =
        calibrator->calibrateViews(std::vector<std::vector<Point2d>>{a.image_corners, a.image_corners},
                                   std::vector<std::vector<Point2d>>{a.floor_corners, a.floor_corners});
    ASSERT_EQ(both.size(), 2u);
    EXPECT_LT(relativeFocalError(both[0], a), 1e-9);
    EXPECT_LT(norm(both[0].camera.rvec - both[1].camera.rvec), 1e-9);
}

// ---------------------------------------------------------------------------------------------------------------
// The fixed-size single-view path against the cv::LMSolver path, and the converged flag

namespace {

// The same view calibrated by the single-view path (calibrate / calibrateFloorPoints: fixed-size Eigen and its
// own LM) and by the multi-view path (two copies of the view with a focal each: cv::LMSolver on each).
struct TwoPaths
{
    FloorCalibration single, lm_solver;
};

TwoPaths calibrateBothWays(FloorCalibrator::Params p, const std::vector<Point2d>& image,
                           const std::vector<Point2d>& floor)
{
    TwoPaths out;
    out.single = FloorCalibrator::create(p)->calibrateFloorPoints(image, floor);
    p.per_view_focal = true;
    const std::vector<FloorCalibration> views = FloorCalibrator::create(p)->calibrateViews(
        std::vector<std::vector<Point2d>>{image, image}, std::vector<std::vector<Point2d>>{floor, floor});
    out.lm_solver = views.at(0);
    return out;
}

}  // namespace

TEST(Sportpose_FloorCalibrator, singleViewPathAgreesWithTheLMSolverPath)
{
    // Noisy marks (so the LM has work to do), free and fixed focal, four and eleven points: the same minimiser,
    // the same quality figures and, by the same stopping rules, the same iteration counts.
    std::mt19937 rng(8080);
    int n_compared = 0, iteration_mismatches = 0;
    double worst_focal = 0, worst_position = 0, worst_rms = 0, worst_std = 0;
    for (int i = 0; i < 60; ++i)
    {
        const SyntheticView v = randomBroadcastView(rng);
        const bool eleven = i % 3 == 2;
        const std::vector<Point2d> floor = eleven ? courtFloorPoints(v.rect_size) : v.floor_corners;
        const std::vector<Point2d> image = addNoise(v.project(floor), 1.0, rng);
        FloorCalibrator::Params p = paramsFor(v);
        if (i % 4 == 3)
            p.focal = v.camera.fx * 1.01;
        TwoPaths both;
        try
        {
            both = calibrateBothWays(p, image, floor);
        }
        catch (const cv::Exception& e)
        {
            // An unobservable noisy view must be refused by both paths alike.
            p.per_view_focal = true;
            EXPECT_THROW(FloorCalibrator::create(p)->calibrateViews(std::vector<std::vector<Point2d>>{image, image},
                                                                    std::vector<std::vector<Point2d>>{floor, floor}),
                         cv::Exception) << "view " << i << ": only the single-view path refused: " << e.what();
            continue;
        }
        const FloorCalibration &a = both.single, &b = both.lm_solver;
        const std::string where = cv::format("view %d", i);
        ++n_compared;
        EXPECT_EQ(a.floor_y_sign, b.floor_y_sign) << where;
        EXPECT_EQ(a.camera.fx, a.camera.fy) << where;
        EXPECT_EQ(a.camera.cx, b.camera.cx) << where;
        EXPECT_EQ(a.camera.cy, b.camera.cy) << where;
        worst_focal = std::max(worst_focal, std::abs(a.camera.fx / b.camera.fx - 1));
        worst_position = std::max(worst_position, norm(a.camera.position() - b.camera.position()) /
                                                      norm(b.camera.position() - v.world_corners[0]));
        worst_rms = std::max(worst_rms, std::abs(a.rms_px - b.rms_px));
        EXPECT_EQ(std::isnan(a.focal_std_px), p.focal > 0) << where;
        EXPECT_EQ(std::isnan(b.focal_std_px), p.focal > 0) << where;
        if (p.focal == 0)
            worst_std = std::max(worst_std, std::abs(a.focal_std_px / b.focal_std_px - 1));
        else
            EXPECT_EQ(a.camera.fx, p.focal) << where;
        EXPECT_EQ(a.converged, b.converged) << where;
        EXPECT_TRUE(a.converged) << where;
        iteration_mismatches += a.iterations != b.iterations;
        // The last iterations move the camera by about the step tolerance, where round-off (an eigen-decomposition
        // there, a Cholesky here) may take one path an iteration or two longer.
        EXPECT_LE(std::abs(a.iterations - b.iterations), 2) << where;
    }
    std::printf("[ figures  ] single-view path vs cv::LMSolver path over %d noisy views: focal %.1e, position %.1e "
                "(relative), rms %.1e px, focal std %.1e (relative), %d iteration counts differ\n",
                n_compared, worst_focal, worst_position, worst_rms, worst_std, iteration_mismatches);
    EXPECT_GT(n_compared, 40);
    // Both stop within the step tolerance (1e-9 on the focal factor) of the minimum: far below any noise.
    EXPECT_LT(worst_focal, 1e-7);
    EXPECT_LT(worst_position, 1e-7);
    EXPECT_LT(worst_rms, 1e-9);
    EXPECT_LT(worst_std, 1e-6);
    EXPECT_LE(iteration_mismatches, n_compared / 6);
}

TEST(Sportpose_FloorCalibrator, convergedSaysWhetherTheLMStoppedOnItsOwn)
{
    const SyntheticView v = midfieldView(1);
    std::mt19937 rng(31);
    const std::vector<Point2d> noisy = addNoise(v.image_corners, 1.0, rng);
    FloorCalibrator::Params p = paramsFor(v);
    // A default-constructed result has not converged: it was not refined at all.
    EXPECT_FALSE(FloorCalibration().converged);
    const FloorCalibration free_run = FloorCalibrator::create(p)->calibrate(noisy, v.rect_size);
    EXPECT_TRUE(free_run.converged);
    EXPECT_GT(free_run.iterations, 1);
    EXPECT_LT(free_run.iterations, p.max_iterations);
    // Cut off after one iteration: both paths say so, and still return that iterate.
    p.max_iterations = 1;
    const TwoPaths capped = calibrateBothWays(p, noisy, v.floor_corners);
    for (const FloorCalibration& c : {capped.single, capped.lm_solver})
    {
        EXPECT_FALSE(c.converged);
        EXPECT_EQ(c.iterations, 1);
        EXPECT_GT(c.rms_px, free_run.rms_px);
    }
    EXPECT_LT(std::abs(capped.single.camera.fx / capped.lm_solver.camera.fx - 1), 1e-9);
    // The shared focal of several key-frames: the focal's LM.
    p.max_iterations = 100;
    const std::vector<std::vector<Point2d>> image{noisy, v.image_corners}, floor{v.floor_corners, v.floor_corners};
    for (const FloorCalibration& c : FloorCalibrator::create(p)->calibrateViews(image, floor))
        EXPECT_TRUE(c.converged);
    p.max_iterations = 1;
    for (const FloorCalibration& c : FloorCalibrator::create(p)->calibrateViews(image, floor))
    {
        EXPECT_FALSE(c.converged);
        EXPECT_EQ(c.iterations, 1);
    }
}
