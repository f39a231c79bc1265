// This file is part of sportpose. Camera models of a scene (camera.model): the cameras of key-frames tied by one
// optical centre, and a camera at every frame on the model (synthetic truth).
#include <gtest/gtest.h>

#include <random>

#include <nlohmann/json.hpp>
#include <opencv2/sportpose.hpp>

#include "synthetic_fields.hpp"
#include "synthetic_views.hpp"

using namespace cv;
using namespace cv::sportpose;
using namespace sportpose_test;

namespace {

const Size kImage(1280, 720);
const Point2d kCentre((kImage.width - 1) * 0.5, (kImage.height - 1) * 0.5);
const Vec3d kHead(52.5, -45, 17);

nlohmann::json jp(const Point2d& p)
{
    return {p.x, p.y};
}

// A scene whose floor key-frames name soccer template lines, seen by @p cameras at frames 0, 10, 20...; one ball
// on the floor at every fifth frame, seen by the camera of its own frame.
nlohmann::json templateScene(const std::vector<PinholeCamera>& cameras, const std::string& model, double sigma,
                             double pixel_aspect = 1.0)
{
    const FieldTemplate soccer = shippedField("soccer");
    std::mt19937 rng(2);
    nlohmann::json floor_kf = nlohmann::json::array();
    for (size_t k = 0; k < cameras.size(); ++k)
    {
        const FloorFeatures f = fieldFeatures(soccer, cameras[k], kImage, 6, sigma, rng);
        nlohmann::json lines = nlohmann::json::array(), circles = nlohmann::json::array();
        const auto image = [&](const std::vector<Point2d>& points) {
            nlohmann::json a = nlohmann::json::array();
            for (const Point2d& p : points)
                a.push_back(jp(Point2d(p.x, p.y * pixel_aspect)));
            return a;
        };
        for (const FloorLineFeature& l : f.lines)
            lines.push_back({{"template_line", l.name}, {"image", image(l.image)}});
        for (const FloorCircleFeature& c : f.circles)
            circles.push_back({{"template_circle", c.name}, {"image", image(c.image)}});
        floor_kf.push_back({{"frame", 10 * (int)k}, {"lines", lines}, {"circles", circles}});
    }
    nlohmann::json balls = nlohmann::json::array();
    return {{"image_size", {kImage.width, (int)std::lround(kImage.height * pixel_aspect)}},
            {"camera", {{"model", model}, {"intrinsics", "per_keyframe"}}},
            {"pixel_aspect", pixel_aspect},
            {"floor", {{"template", testDataDir() + "/../../samples/data/fields/soccer.json"}, {"keyframes", floor_kf}}},
            {"balls", {{{"id", "ball"}, {"keyframes", {{{"frame", 5}, {"image", {640, 500}}}}}}}}};
}

std::vector<PinholeCamera> panningZoomingCameras()
{
    std::vector<PinholeCamera> out;
    const double targets[][2] = {{92, 30}, {80, 36}, {66, 30}, {52, 40}, {38, 30}, {22, 34}};
    for (int k = 0; k < 6; ++k)
        out.push_back(lookAtCamera(2300 * std::pow(1.08, k), kCentre, kHead, Vec3d(targets[k][0], targets[k][1], 0),
                                   0.01));
    return out;
}

}  // namespace

TEST(Sportpose_CameraModels, atTurnsAboutTheFixedCentreAndZoomsInLogScale)
{
    KeyframeCameras kc;
    kc.model = CAMERA_MODEL_PTZ;
    KeyframeCamera a, b;
    a.frame = 10;
    a.camera = lookAtCamera(2000, kCentre, kHead, Vec3d(60, 30, 0));
    a.from_floor = true;
    b.frame = 20;
    b.camera = lookAtCamera(3000, kCentre, kHead, Vec3d(40, 30, 0));
    kc.cameras = {a, b};
    const PinholeCamera mid = kc.at(15);
    EXPECT_LT(norm(mid.position() - kHead), 1e-9);
    EXPECT_NEAR(mid.fx, std::sqrt(2000.0 * 3000.0), 1e-6);
    const Vec4d qa = quaternionFromRvec(a.camera.rvec), qm = quaternionFromRvec(mid.rvec),
                qb = quaternionFromRvec(b.camera.rvec);
    EXPECT_NEAR(rotationAngle(qa, qm), rotationAngle(qm, qb), 1e-9);
    EXPECT_EQ(kc.sourceAt(10), CAMERA_SOURCE_MARKED);
    EXPECT_EQ(kc.sourceAt(15), CAMERA_SOURCE_INTERPOLATED);
    EXPECT_EQ(kc.sourceAt(3), CAMERA_SOURCE_HELD);
    EXPECT_EQ(kc.at(30).fx, b.camera.fx);
    // nearest() still gives the key-frames' own; sampledAt() adds the frames asked for.
    EXPECT_EQ(kc.nearest(14).fx, a.camera.fx);
    const KeyframeCameras sampled = kc.sampledAt({14, 20});
    ASSERT_EQ(sampled.cameras.size(), 3u);
    EXPECT_NEAR(sampled.nearest(14).fx, kc.at(14).fx, 1e-9);
    EXPECT_FALSE(sampled.cameras[1].from_floor);
}

TEST(Sportpose_CameraModels, ptzSceneRecoversTheCentreAndGivesEveryFrameItsCamera)
{
    const std::vector<PinholeCamera> truth = panningZoomingCameras();
    const Scene scene = parseScene(templateScene(truth, "ptz", 1.0).dump(), false, "ptz.json");
    EXPECT_EQ(scene.camera_model, CAMERA_MODEL_PTZ);
    const KeyframeCameras kc = solveKeyframeCameras(scene);
    ASSERT_EQ(kc.cameras.size(), truth.size());
    EXPECT_TRUE(kc.failed_frames.empty());
    EXPECT_EQ(kc.floor_y_sign, 1);
    for (size_t k = 0; k < truth.size(); ++k)
    {
        EXPECT_LT(norm(kc.cameras[k].camera.position() - kc.cameras[0].camera.position()), 1e-9);
        EXPECT_NEAR(kc.cameras[k].camera.fx, truth[k].fx, 0.01 * truth[k].fx) << "key-frame " << k;
    }
    EXPECT_LT(norm(kc.cameras[0].camera.position() - kHead), 0.5);
    // Half-way between two key-frames the camera is the truth's halfway on the model.
    const PinholeCamera between = kc.at(15);
    EXPECT_NEAR(between.fx, std::sqrt(truth[1].fx * truth[2].fx), 0.01 * between.fx);
    const Reconstruction r = reconstructScene(scene);
    ASSERT_EQ(r.cameras.size(), 51u);
    EXPECT_EQ(r.cameras[10].source, CAMERA_SOURCE_MARKED);
    EXPECT_EQ(r.cameras[15].source, CAMERA_SOURCE_INTERPOLATED);
    EXPECT_NEAR(r.cameras[15].camera.fx, between.fx, 1e-9);
}

TEST(Sportpose_CameraModels, withoutAModelSeveralFloorKeyframesAreTiedAsPtz)
{
    const std::vector<PinholeCamera> truth = panningZoomingCameras();
    nlohmann::json j = templateScene(truth, "ptz", 1.0);
    j["camera"].erase("model");
    const Scene scene = parseScene(j.dump(), false, "default.json");
    const KeyframeCameras kc = solveKeyframeCameras(scene);
    EXPECT_EQ(kc.model, CAMERA_MODEL_PTZ);
    ASSERT_EQ(kc.cameras.size(), truth.size());
    for (const KeyframeCamera& k : kc.cameras)
        EXPECT_LT(norm(k.camera.position() - kc.cameras[0].camera.position()), 1e-9);
    // "independent": each key-frame its own centre, as before camera models.
    j["camera"]["model"] = "independent";
    const KeyframeCameras independent = solveKeyframeCameras(parseScene(j.dump(), false, "independent.json"));
    EXPECT_EQ(independent.model, -1);
    ASSERT_EQ(independent.cameras.size(), truth.size());
    EXPECT_GT(norm(independent.cameras[1].camera.position() - independent.cameras[0].camera.position()), 1e-6);
}

TEST(Sportpose_CameraModels, aKeyframeFromElsewhereContradictsTheCentreAndIsNamed)
{
    std::vector<PinholeCamera> cameras = panningZoomingCameras();
    cameras[3] = lookAtCamera(2600, kCentre, kHead + Vec3d(30, 0, 0), Vec3d(52, 40, 0), 0.01);
    const KeyframeCameras kc = solveKeyframeCameras(parseScene(templateScene(cameras, "ptz", 0.5).dump(), false, "s"));
    ASSERT_EQ(kc.failed_frames, std::vector<int>{30});
    EXPECT_NE(kc.failures[0].find("contradicts"), std::string::npos) << kc.failures[0];
    EXPECT_LT(norm(kc.cameras[0].camera.position() - kHead), 0.5);
    // "free" takes it as it is.
    const KeyframeCameras free = solveKeyframeCameras(parseScene(templateScene(cameras, "free", 0.5).dump(), false, "s"));
    EXPECT_TRUE(free.failed_frames.empty());
    EXPECT_LT(norm(free.cameras[3].camera.position() - cameras[3].position()), 1.0);
}

TEST(Sportpose_CameraModels, oneLensGivesTheKeyframesOnePrincipalPointAndAGivenOneIsHeld)
{
    const std::vector<PinholeCamera> truth = panningZoomingCameras();
    nlohmann::json j = templateScene(truth, "ptz", 1.0);
    const KeyframeCameras estimated = solveKeyframeCameras(parseScene(j.dump(), false, "ptz.json"));
    ASSERT_EQ(estimated.cameras.size(), truth.size());
    const Point2d pp(estimated.cameras[0].camera.cx, estimated.cameras[0].camera.cy);
    EXPECT_NE(pp, kCentre);  // estimated from the noisy lines
    EXPECT_LT(norm(pp - kCentre), 0.05 * kImage.width);
    for (const KeyframeCamera& k : estimated.cameras)
        EXPECT_EQ(Point2d(k.camera.cx, k.camera.cy), pp) << "key-frame " << k.frame;

    j["camera"]["principal_point"] = {600.0, 380.0};
    const KeyframeCameras held = solveKeyframeCameras(parseScene(j.dump(), false, "ptz.json"));
    ASSERT_EQ(held.cameras.size(), truth.size());
    for (const KeyframeCamera& k : held.cameras)
        EXPECT_EQ(Point2d(k.camera.cx, k.camera.cy), Point2d(600, 380)) << "key-frame " << k.frame;
}

TEST(Sportpose_CameraModels, pixelAspectGivesNonSquareCameras)
{
    const std::vector<PinholeCamera> truth = panningZoomingCameras();
    const double aspect = 16.0 / 15.0;
    const KeyframeCameras kc =
        solveKeyframeCameras(parseScene(templateScene(truth, "ptz", 0.0, aspect).dump(), false, "pal.json"));
    ASSERT_EQ(kc.cameras.size(), truth.size());
    for (size_t k = 0; k < truth.size(); ++k)
    {
        const PinholeCamera& c = kc.cameras[k].camera;
        EXPECT_NEAR(c.fy, aspect * c.fx, 1e-9 * c.fy);
        EXPECT_NEAR(c.fx, truth[k].fx, 1e-4 * truth[k].fx);
        const Point2d seen = truth[k].project(Vec3d(52.5, 34, 0));
        const Point2d u = c.project(Vec3d(52.5, 34, 0));
        EXPECT_NEAR(u.x, seen.x, 1e-3);
        EXPECT_NEAR(u.y, seen.y * aspect, 1e-3);
    }
}

TEST(Sportpose_CameraModels, sceneErrorsNameTheField)
{
    nlohmann::json s = templateScene(panningZoomingCameras(), "ptz", 0.0);
    s["camera"]["model"] = "pan";
    EXPECT_THROW(parseScene(s.dump(), false, "s"), cv::Exception);
    s["camera"]["model"] = "ptz";
    s["floor"]["keyframes"][0]["lines"][0]["template_line"] = "no_such_line";
    try
    {
        parseScene(s.dump(), false, "s.json");
        ADD_FAILURE() << "an unknown template line was taken";
    }
    catch (const cv::Exception& e)
    {
        EXPECT_NE(e.err.find("floor.keyframes[0].lines[0].template_line"), std::string::npos) << e.err;
    }
}
