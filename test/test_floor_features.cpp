// This file is part of sportpose. FloorCalibrator::calibrateFeatures and calibrateFeatureViews on synthetic truth:
// broadcast views of a soccer pitch that show only parts of its lines.
#include <gtest/gtest.h>

#include <random>

#include <opencv2/sportpose.hpp>
#include <opencv2/sportpose/field_template.hpp>

#include "synthetic_fields.hpp"
#include "synthetic_views.hpp"

using namespace cv;
using namespace cv::sportpose;
using namespace sportpose_test;

namespace {

const Size kImage(1280, 720);
const Point2d kCentre((kImage.width - 1) * 0.5, (kImage.height - 1) * 0.5);

// The main camera of a soccer broadcast: on the near side, above the halfway line, looking at @p target.
PinholeCamera broadcastCamera(double focal, const Vec3d& target, const Vec3d& position = Vec3d(52.5, -45, 17))
{
    return lookAtCamera(focal, kCentre, position, target, 0.01);
}

Ptr<FloorCalibrator> calibrator(bool per_view_focal = false)
{
    FloorCalibrator::Params p;
    p.image_size = kImage;
    p.per_view_focal = per_view_focal;
    return FloorCalibrator::create(p);
}

double gridError(const PinholeCamera& truth, const FloorCalibration& c)
{
    EXPECT_EQ(c.floor_y_sign, 1);
    return floorGridError(truth, c.camera, kImage, Size2d(105, 68));
}

// A camera on a fixed head at `centre` panning over the soccer pitch and zooming: view v looks at targets[v] with
// focal focal0 + v * focal_step, pixels; its features at 1 px of noise.
void panningViews(std::mt19937& rng, const Vec3d& centre, const std::vector<Point2d>& targets, double focal0,
                  double focal_step, std::vector<FloorFeatures>& views, std::vector<PinholeCamera>& truth)
{
    const FieldTemplate soccer = shippedField("soccer");
    for (size_t v = 0; v < targets.size(); ++v)
    {
        truth.push_back(broadcastCamera(focal0 + focal_step * v, Vec3d(targets[v].x, targets[v].y, 0), centre));
        views.push_back(fieldFeatures(soccer, truth.back(), kImage, 6, 1.0, rng));
    }
}

}  // namespace

TEST(Sportpose_FloorFeatures, partialPenaltyAreaLinesGiveTheCamera)
{
    const FieldTemplate soccer = shippedField("soccer");
    const PinholeCamera truth = broadcastCamera(3000, Vec3d(92, 30, 0));
    std::mt19937 rng(1);
    const FloorFeatures f = fieldFeatures(soccer, truth, kImage, 6, 0.0, rng);
    // The goal line and the box's lines, none of them whole and no corner of the pitch in view.
    ASSERT_GE(f.lines.size(), 4u);
    const FloorCalibration c = calibrator()->calibrateFeatures(f);
    EXPECT_NEAR(c.camera.fx, 3000, 1e-3);
    EXPECT_LT(norm(c.camera.position() - truth.position()), 1e-4);
    EXPECT_LT(gridError(truth, c), 1e-4);
    EXPECT_LT(c.rms_px, 1e-6);
}

TEST(Sportpose_FloorFeatures, noisyLinesStayWithinAFewPixelsOverThePitch)
{
    const FieldTemplate soccer = shippedField("soccer");
    std::mt19937 rng(7);
    std::vector<double> errors;
    for (int trial = 0; trial < 20; ++trial)
    {
        const double focal = uniform(rng, 1800, 4500);
        const Vec3d target(uniform(rng, 5, 100), uniform(rng, 10, 60), 0);
        const PinholeCamera truth = broadcastCamera(focal, target);
        const FloorFeatures f = fieldFeatures(soccer, truth, kImage, 6, 1.0, rng);
        try
        {
            checkFloorFeatures(f);
        }
        catch (const cv::Exception&)
        {
            continue;  // a view of a single line and a piece of arc: too little to mark
        }
        try
        {
            errors.push_back(gridError(truth, calibrator()->calibrateFeatures(f)));
        }
        catch (const cv::Exception& e)
        {
            ADD_FAILURE() << "trial " << trial << ": " << e.err;
        }
    }
    std::sort(errors.begin(), errors.end());
    ASSERT_GE(errors.size(), 18u);
    EXPECT_LT(errors[errors.size() / 2], 3.0);
    EXPECT_LT(errors.back(), 10.0);
}

// Views of lenses whose principal point is off the image centre (a cropped or decentred frame): the lines find
// it, and the floor comes out nearer the truth than with the principal point held at the centre.
TEST(Sportpose_FloorFeatures, linesFindAPrincipalPointAwayFromTheCentre)
{
    const FieldTemplate soccer = shippedField("soccer");
    std::mt19937 rng(5);
    FloorCalibrator::Params params;
    params.image_size = kImage;
    params.floor_y_sign = 1;  // the template's way round, as a scene that names it
    const Ptr<FloorCalibrator> estimating = FloorCalibrator::create(params);
    params.principal_point_sigma = 0;
    const Ptr<FloorCalibrator> held = FloorCalibrator::create(params);
    std::vector<double> estimated_px, held_px, estimated_pp_px;
    for (int trial = 0; trial < 20; ++trial)
    {
        const Point2d offset(uniform(rng, -80, 80), uniform(rng, -50, 50));
        const double focal = uniform(rng, 1800, 4500);
        const Vec3d target(uniform(rng, 5, 100), uniform(rng, 10, 60), 0);
        const PinholeCamera truth = lookAtCamera(focal, kCentre + offset, Vec3d(52.5, -45, 17), target, 0.01);
        const FloorFeatures f = fieldFeatures(soccer, truth, kImage, 6, 1.0, rng);
        try
        {
            checkFloorFeatures(f);
        }
        catch (const cv::Exception&)
        {
            continue;  // a view of a single line and a piece of arc: too little to mark
        }
        const FloorCalibration c = estimating->calibrateFeatures(f);
        estimated_px.push_back(gridError(truth, c));
        estimated_pp_px.push_back(norm(Point2d(c.camera.cx, c.camera.cy) - (kCentre + offset)) / norm(offset));
        const FloorCalibration h = held->calibrateFeatures(f);
        held_px.push_back(gridError(truth, h));
        EXPECT_EQ(Point2d(h.camera.cx, h.camera.cy), kCentre);
    }
    ASSERT_GE(estimated_px.size(), 18u);
    const auto median = [](std::vector<double> v) {
        std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
        return v[v.size() / 2];
    };
    EXPECT_LT(median(estimated_px), 0.95 * median(held_px));
    EXPECT_LT(median(estimated_pp_px), 1.0);  // nearer the truth than the centre it started from
}

TEST(Sportpose_FloorFeatures, midfieldViewNeedsTheCentreCircle)
{
    const FieldTemplate soccer = shippedField("soccer");
    const PinholeCamera truth = broadcastCamera(2600, Vec3d(52.5, 30, 0));
    std::mt19937 rng(3);
    FloorFeatures f = fieldFeatures(soccer, truth, kImage, 6, 0.0, rng);
    ASSERT_EQ(f.circles.size(), 1u);
    const FloorCalibration c = calibrator()->calibrateFeatures(f);
    EXPECT_NEAR(c.camera.fx, 2600, 1e-2);
    EXPECT_LT(gridError(truth, c), 1e-3);
    // The halfway line and the touch lines alone leave the floor free along the touch lines.
    f.circles.clear();
    const auto failure = [&](const FloorFeatures& features) {
        try
        {
            calibrator()->calibrateFeatures(features);
        }
        catch (const cv::Exception& e)
        {
            return e.code;
        }
        return 0;
    };
    EXPECT_EQ(failure(f), Error::StsBadArg);
}

TEST(Sportpose_FloorFeatures, pointsAloneAgreeWithCalibrateFloorPoints)
{
    std::mt19937 rng(11);
    const SyntheticView v = randomBroadcastView(rng);
    FloorCalibrator::Params p;
    p.image_size = v.image_size;
    p.principal_point_sigma = 0;  // the same camera model: the principal point held at the centre
    const Ptr<FloorCalibrator> cal = FloorCalibrator::create(p);
    const std::vector<Point2d> marks = addNoise(v.image_corners, 1.0, rng);
    FloorFeatures f;
    f.addRectangle(marks, v.rect_size);
    const FloorCalibration a = cal->calibrateFeatures(f), b = cal->calibrate(marks, v.rect_size);
    EXPECT_EQ(a.floor_y_sign, b.floor_y_sign);
    EXPECT_NEAR(a.camera.fx, b.camera.fx, 1e-4 * b.camera.fx);
    EXPECT_LT(norm(a.camera.position() - b.camera.position()), 1e-4 * norm(b.camera.position()));
    EXPECT_NEAR(a.rms_px, b.rms_px, 1e-6);
    EXPECT_NEAR(a.focal_std_px, b.focal_std_px, 1e-3 * b.focal_std_px);
}

TEST(Sportpose_FloorFeatures, malformedFeaturesAreBadInput)
{
    const Ptr<FloorCalibrator> cal = calibrator();
    const auto code = [&](const FloorFeatures& f) {
        try
        {
            cal->calibrateFeatures(f);
        }
        catch (const cv::Exception& e)
        {
            return e.code;
        }
        return 0;
    };
    FloorFeatures one_point_line;
    one_point_line.lines.push_back(FloorLineFeature{Point2d(0, 0), Point2d(10, 0), {Point2d(5, 5)}, "l"});
    EXPECT_EQ(code(one_point_line), Error::StsBadArg);
    FloorFeatures too_few;
    too_few.points.push_back(FloorPointFeature{Point2d(0, 0), Point2d(100, 100)});
    too_few.lines.push_back(FloorLineFeature{Point2d(0, 0), Point2d(10, 0), {Point2d(5, 5), Point2d(50, 9)}, ""});
    EXPECT_EQ(code(too_few), Error::StsBadArg);
    FloorFeatures nan;
    nan.addRectangle({Point2d(0, 0), Point2d(100, 0), Point2d(100, NAN), Point2d(0, 100)}, Size2d(2, 1));
    EXPECT_EQ(code(nan), Error::StsBadArg);
    FloorFeatures parallel;
    for (int k = 0; k < 4; ++k)
        parallel.lines.push_back(FloorLineFeature{Point2d(0, k), Point2d(10, k),
                                                  {Point2d(100, 100 + 50 * k), Point2d(900, 110 + 50 * k)}, ""});
    EXPECT_EQ(code(parallel), ERROR_UNSOLVABLE_GEOMETRY);
}

TEST(Sportpose_FloorFeatures, ptzViewsRecoverTheSharedCentre)
{
    const Vec3d centre(52.5, -45, 17);
    std::mt19937 rng(5);
    std::vector<FloorFeatures> views;
    std::vector<PinholeCamera> truth;
    panningViews(rng, centre, {{90, 30}, {75, 40}, {60, 25}, {40, 40}, {20, 30}, {10, 34}}, 2200, 300, views, truth);
    const Ptr<FloorCalibrator> cal = calibrator(true);
    const std::vector<FloorCalibration> ptz = cal->calibrateFeatureViews(views, CAMERA_MODEL_PTZ);
    const std::vector<FloorCalibration> free = cal->calibrateFeatureViews(views, CAMERA_MODEL_FREE);
    ASSERT_EQ(ptz.size(), 6u);
    double worst_ptz = 0, worst_free = 0;
    for (int v = 0; v < 6; ++v)
    {
        EXPECT_LT(norm(ptz[v].camera.position() - ptz[0].camera.position()), 1e-9);
        worst_ptz = std::max(worst_ptz, norm(ptz[v].camera.position() - centre));
        worst_free = std::max(worst_free, norm(free[v].camera.position() - centre));
        EXPECT_NEAR(ptz[v].camera.fx, truth[v].fx, 0.01 * truth[v].fx) << "view " << v;
    }
    EXPECT_LT(worst_ptz, 0.5);
    EXPECT_LT(worst_ptz, worst_free);
}

// The views' own parameters are refined alone under the shared ones (variable projection): the minimum is the
// joint one, so the order of the views does not change it, with the focal shared and with one per view.
TEST(Sportpose_FloorFeatures, viewsRefinedTogetherEndTheSameInAnyOrder)
{
    std::mt19937 rng(8);
    std::vector<FloorFeatures> views;
    std::vector<PinholeCamera> truth;
    panningViews(rng, Vec3d(52.5, -45, 17), {{90, 30}, {70, 40}, {55, 25}, {35, 40}, {15, 30}}, 2400, 200, views,
                 truth);
    const std::vector<FloorFeatures> reversed(views.rbegin(), views.rend());
    for (bool per_view_focal : {false, true})
        for (int model : {CAMERA_MODEL_PTZ, CAMERA_MODEL_FREE})
        {
            const Ptr<FloorCalibrator> cal = calibrator(per_view_focal);
            const std::vector<FloorCalibration> a = cal->calibrateFeatureViews(views, model);
            const std::vector<FloorCalibration> b = cal->calibrateFeatureViews(reversed, model);
            for (int v = 0; v < 5; ++v)
            {
                const FloorCalibration& r = b[4 - v];
                SCOPED_TRACE(cv::format("model %d, per-view focal %d, view %d", model, (int)per_view_focal, v));
                EXPECT_NEAR(a[v].camera.fx, r.camera.fx, 1e-6 * a[v].camera.fx);
                EXPECT_LT(norm(a[v].camera.position() - r.camera.position()), 1e-6);
                EXPECT_LT(norm(a[v].camera.rvec - r.camera.rvec), 1e-7);
                EXPECT_NEAR(a[v].rms_px, r.rms_px, 1e-6);
            }
        }
}

TEST(Sportpose_FloorFeatures, floorYSignTellsAMidfieldViewFromItsMirrorImage)
{
    const FieldTemplate soccer = shippedField("soccer");
    const PinholeCamera truth = broadcastCamera(3000, Vec3d(52.5, 30, 0));
    std::mt19937 rng(9);
    const FloorFeatures f = fieldFeatures(soccer, truth, kImage, 6, 0.5, rng);
    FloorCalibrator::Params p;
    p.image_size = kImage;
    p.floor_y_sign = 1;  // the templates' floor coordinates turn counter-clockwise seen from above
    const FloorCalibration c = FloorCalibrator::create(p)->calibrateFeatures(f);
    EXPECT_EQ(c.floor_y_sign, 1);
    EXPECT_LT(gridError(truth, c), 2.0);
    p.floor_y_sign = -1;
    const FloorCalibration mirrored = FloorCalibrator::create(p)->calibrateFeatures(f);
    EXPECT_EQ(mirrored.floor_y_sign, -1);
    EXPECT_LT(mirrored.rms_px, 2 * c.rms_px + 1);  // fits as well: the marks alone cannot tell
}
