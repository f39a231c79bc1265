// This file is part of sportpose. Tests of the key-frame cameras of a scene and of the ball position.
#include <gtest/gtest.h>

#include <random>

#include <opencv2/sportpose/ball.hpp>
#include <opencv2/sportpose/keyframe_cameras.hpp>

#include "synthetic_views.hpp"

using namespace cv;
using namespace cv::sportpose;
using namespace sportpose_test;

namespace {

// A scene with one floor key-frame per camera, marked noise-free, and one ball.
Scene sceneOf(const std::vector<SyntheticView>& views, const std::vector<int>& frames)
{
    Scene s;
    s.image_size = views[0].image_size;
    s.rectangle = views[0].rect_size;
    for (size_t i = 0; i < views.size(); ++i)
    {
        SceneFloorKeyframe k;
        k.frame = frames[i];
        k.corners = views[i].image_corners;
        s.floor_keyframes.push_back(k);
    }
    SceneBall ball;
    ball.id = "ball";
    SceneBallKeyframe bk;
    bk.image = Point2d(900, 500);
    ball.keyframes.push_back(bk);
    s.balls.push_back(ball);
    s.frame_range = Vec2i(frames.front(), frames.back());
    return s;
}

// Views of one 40 x 20 m floor from one broadcast position panning over it, with a fixed (or varying) focal.
std::vector<SyntheticView> panningViews(int n, bool zoom)
{
    std::vector<SyntheticView> views;
    const Size image(1920, 1080);
    const Vec3d position(20, -45, 18);
    for (int i = 0; i < n; ++i)
    {
        const double focal = zoom ? 1500 + 250 * i : 1600;
        const Vec3d target(14 + 3.0 * i, 10, 0);
        views.push_back(makeView(lookAtCamera(focal, Point2d(959.5, 539.5), position, target), image, Size2d(40, 20), 1));
    }
    return views;
}

}  // namespace

TEST(Sportpose_KeyframeCameras, sharedFocalRecoversEveryKeyframe)
{
    const std::vector<SyntheticView> views = panningViews(4, false);
    const KeyframeCameras kc = solveKeyframeCameras(sceneOf(views, {0, 10, 20, 30}));
    ASSERT_EQ(kc.cameras.size(), 4u);
    EXPECT_TRUE(kc.failed_frames.empty());
    EXPECT_EQ(kc.floor_y_sign, 1);
    for (size_t i = 0; i < views.size(); ++i)
    {
        EXPECT_EQ(kc.cameras[i].frame, (int)(10 * i));
        EXPECT_TRUE(kc.cameras[i].from_floor);
        EXPECT_NEAR(kc.cameras[i].camera.fx, views[i].camera.fx, 1e-6 * views[i].camera.fx);
        EXPECT_LT(norm(kc.cameras[i].camera.position() - views[i].camera.position()), 1e-6);
    }
    const std::vector<Vec3d> corners = kc.worldCorners(Size2d(40, 20));
    EXPECT_EQ(corners[3], Vec3d(0, 20, 0));
}

TEST(Sportpose_KeyframeCameras, perKeyframeFocalFollowsTheZoomAndNamesFailures)
{
    const std::vector<SyntheticView> views = panningViews(3, true);
    Scene s = sceneOf(views, {5, 6, 9});
    s.intrinsics = Scene::INTRINSICS_PER_KEYFRAME;
    // A fourth key-frame whose corners are collinear cannot be calibrated; the others stand.
    SceneFloorKeyframe bad;
    bad.frame = 12;
    bad.corners = {Point2d(100, 100), Point2d(200, 200), Point2d(300, 300), Point2d(100, 400)};
    s.floor_keyframes.push_back(bad);
    const KeyframeCameras kc = solveKeyframeCameras(s);
    ASSERT_EQ(kc.cameras.size(), 3u);
    for (size_t i = 0; i < views.size(); ++i)
        EXPECT_NEAR(kc.cameras[i].camera.fx, views[i].camera.fx, 1e-6 * views[i].camera.fx);
    ASSERT_EQ(kc.failed_frames, std::vector<int>{12});
    EXPECT_NE(kc.failures[0].find("floor key-frame 12"), std::string::npos) << kc.failures[0];
}

TEST(Sportpose_KeyframeCameras, sharedFocalErrorNamesTheFrame)
{
    const std::vector<SyntheticView> views = panningViews(2, false);
    Scene s = sceneOf(views, {3, 8});
    std::swap(s.floor_keyframes[1].corners[1], s.floor_keyframes[1].corners[3]);  // the other turning order
    try
    {
        solveKeyframeCameras(s);
        FAIL() << "inconsistent corner orders accepted";
    }
    catch (const cv::Exception& e)
    {
        EXPECT_NE(e.err.find("floor key-frame 8"), std::string::npos) << "message: " << e.err;
    }
}

TEST(Sportpose_KeyframeCameras, givenCamerasAndNearest)
{
    const std::vector<SyntheticView> views = panningViews(2, false);
    Scene s = sceneOf(views, {0, 20});
    SceneCameraKeyframe given;
    given.frame = 20;  // overrides the floor key-frame of frame 20
    given.camera = views[0].camera;
    given.camera.fx = given.camera.fy = 1234;
    s.camera_keyframes.push_back(given);
    given.frame = 50;
    s.camera_keyframes.push_back(given);
    const KeyframeCameras kc = solveKeyframeCameras(s);
    ASSERT_EQ(kc.cameras.size(), 3u);
    EXPECT_FALSE(kc.cameras[1].from_floor);
    EXPECT_EQ(kc.cameras[1].camera.fx, 1234);
    EXPECT_NEAR(kc.nearest(-5).fx, views[0].camera.fx, 1e-6);
    EXPECT_NEAR(kc.nearest(10).fx, views[0].camera.fx, 1e-6);  // a tie goes to the earlier key-frame
    EXPECT_EQ(kc.nearest(11).fx, 1234);
    EXPECT_EQ(kc.nearest(1000).fx, 1234);
}

TEST(Sportpose_KeyframeCameras, carryTheScenesFrameRate)
{
    // The key-frames' times (frame / fps) are what the root motion prior of PlayerFitter weighs.
    Scene s = sceneOf(panningViews(2, false), {0, 20});
    s.fps = 50;
    EXPECT_EQ(solveKeyframeCameras(s).fps, 50.0);
    s.fps = 29.97;
    EXPECT_EQ(solveKeyframeCameras(s).fps, 29.97);
}

TEST(Sportpose_KeyframeCameras, noCameraAtAllIsUnsolvable)
{
    Scene s = sceneOf(panningViews(1, false), {0});
    s.floor_keyframes[0].corners = {Point2d(0, 0), Point2d(1, 1), Point2d(2, 2), Point2d(3, 3)};
    try
    {
        solveKeyframeCameras(s);
        FAIL();
    }
    catch (const cv::Exception& e)
    {
        EXPECT_TRUE(isUnsolvableGeometry(e)) << e.err;
        EXPECT_NE(e.err.find("floor key-frame 0"), std::string::npos) << e.err;
    }
}

TEST(Sportpose_Ball, onTheFloorAndAboveIt)
{
    std::mt19937 rng(7);
    for (int trial = 0; trial < 200; ++trial)
    {
        const SyntheticView v = randomBroadcastView(rng);
        const Vec3d foot(uniform(rng, 0, v.rect_size.width), v.floor_y_sign * uniform(rng, 0, v.rect_size.height), 0);
        const double height = uniform(rng, 0, 8);
        const Vec3d ball = foot + Vec3d(0, 0, height);
        const Vec3d on_floor = ballPosition(v.camera, v.camera.project(foot));
        EXPECT_LT(norm(on_floor - foot), 1e-6 * (1 + norm(v.camera.position() - foot)));
        const Vec3d flying = ballPosition(v.camera, v.camera.project(ball), true, v.camera.project(foot));
        EXPECT_LT(norm(flying - ball), 1e-6 * (1 + norm(v.camera.position() - ball))) << "trial " << trial;
    }
}

TEST(Sportpose_Ball, neverBelowTheFloorAndRaysAboveTheHorizonFail)
{
    const SyntheticView v = panningViews(1, false)[0];
    const Vec3d foot(10, 5, 0);
    // A ball marked below its ground point (a marking slip) stays on the floor.
    const Point2d ground = v.camera.project(foot);
    const Vec3d ball = ballPosition(v.camera, ground + Point2d(0, 40), true, ground);
    EXPECT_GE(ball[2], 0.0);
    // A ground point above the horizon has no floor under it.
    const Vec3d l = horizonLine(v.camera);
    const Point2d on_horizon(960, -(l[0] * 960 + l[2]) / l[1]);
    EXPECT_THROW(ballPosition(v.camera, on_horizon - Point2d(0, 50)), cv::Exception);
    EXPECT_THROW(ballPosition(v.camera, Point2d(NAN, 1)), cv::Exception);
}
