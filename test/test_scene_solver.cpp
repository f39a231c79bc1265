// This file is part of sportpose. Tests of reconstructScene(): a whole synthetic scene (floor rectangle, players,
// balls) solved back to its truth, and partial failures kept apart from what could be solved.
#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/sportpose/errors.hpp>
#include <opencv2/sportpose/scene_solver.hpp>

#include "synthetic_players.hpp"

using namespace cv;
using namespace cv::sportpose;
using namespace sportpose_test;

namespace {

// What the scene was made from.
struct Truth
{
    SyntheticView view;
    std::vector<BodyDimensions> bodies;             //!< per player
    std::vector<std::vector<BodyPose>> poses;       //!< per player, per key-frame
    std::vector<std::vector<Vec3d>> ball_positions;  //!< per ball, per key-frame
};

/* A 10 m x 6 m floor rectangle seen by a static broadcast camera 30 m away (players about 240 px tall), marked
noise-free at `floor_frames`; a player per entry of `player_frames` (its key-frames), standing on the rectangle,
stature given; one ball held 0.8 m above the floor at frame 0 (its ground point marked) and lying on the floor
at frame 20. */
Scene makeScene(std::mt19937& rng, const std::vector<std::vector<int>>& player_frames, Truth& truth,
                const std::vector<int>& floor_frames = {0, 20})
{
    const Size image_size(1920, 1080);
    const PinholeCamera camera =
        lookAtCamera(4000, Point2d(959.5, 539.5), Vec3d(5, -25, 12), Vec3d(5, 3, 0), 0.01);
    truth.view = makeView(camera, image_size, Size2d(10, 6), 1);
    CV_Assert(insideImage(truth.view.image_corners, image_size, 0.0));

    Scene scene;
    scene.image_size = image_size;
    scene.rectangle = truth.view.rect_size;
    for (int f : floor_frames)
    {
        SceneFloorKeyframe k;
        k.frame = f;
        k.corners = truth.view.image_corners;
        scene.floor_keyframes.push_back(k);
    }
    const JointLimits limits;
    const Vec2d places[] = {Vec2d(3, 2), Vec2d(7, 4), Vec2d(5, 1)};
    for (size_t p = 0; p < player_frames.size(); ++p)
    {
        const double stature = uniform(rng, 1.65, 1.95);
        truth.bodies.push_back(BodyDimensions(stature));
        truth.poses.emplace_back();
        ScenePlayer player;
        player.id = "p" + std::to_string(p + 1);
        player.stature = stature;
        for (int frame : player_frames[p])
        {
            BodyPose pose = rigidTrunkPose(truth.bodies[p], limits, rng, 0.6, 8 * CV_PI / 180);
            pose.root_position[0] = places[p % 3][0] + uniform(rng, -0.5, 0.5);
            pose.root_position[1] = places[p % 3][1] + uniform(rng, -0.5, 0.5);
            truth.poses[p].push_back(pose);
            player.keyframes.push_back(markPlayer(truth.bodies[p], pose, camera, frame, 0.0, 0.02, 1e-6, rng));
        }
        scene.players.push_back(player);
    }
    SceneBall ball;
    ball.id = "ball";
    truth.ball_positions.push_back({Vec3d(4, 3, 0.8), Vec3d(6.5, 2.5, 0.0)});
    SceneBallKeyframe held;
    held.frame = 0;
    held.image = camera.project(truth.ball_positions[0][0]);
    held.has_ground = true;
    held.ground = camera.project(Vec3d(4, 3, 0));
    SceneBallKeyframe lying;
    lying.frame = 20;
    lying.image = camera.project(truth.ball_positions[0][1]);
    ball.keyframes = {held, lying};
    scene.balls.push_back(ball);
    scene.frame_range = Vec2i(0, 20);
    return scene;
}

// The same scene with its camera given at frame 0 instead of the floor: no calibration, no world corners.
void useGivenCamera(Scene& scene, const Truth& truth)
{
    scene.floor_keyframes.clear();
    scene.rectangle = Size2d();
    SceneCameraKeyframe k;
    k.frame = 0;
    k.camera = truth.view.camera;
    scene.camera_keyframes = {k};
}

// The scene filmed instead by a given camera only 2 m above the floor, whose horizon crosses the image near its
// top; the balls are marked anew in it (the players keep their marks: they are not used where this is called).
PinholeCamera useLowCamera(Scene& scene, Truth& truth)
{
    useGivenCamera(scene, truth);
    const PinholeCamera low = lookAtCamera(4000, Point2d(959.5, 539.5), Vec3d(5, -25, 2), Vec3d(5, 3, 0));
    scene.camera_keyframes[0].camera = low;
    SceneBallKeyframe& held = scene.balls[0].keyframes[0];
    held.image = low.project(truth.ball_positions[0][0]);
    held.ground = low.project(Vec3d(truth.ball_positions[0][0][0], truth.ball_positions[0][0][1], 0));
    scene.balls[0].keyframes[1].image = low.project(truth.ball_positions[0][1]);
    return low;
}

void removeTrunk(ScenePlayerKeyframe& k)
{
    for (int f : {FEATURE_PELVIS, FEATURE_L_HIP, FEATURE_R_HIP, FEATURE_HEAD})
        k.marked[f] = 0;
}

double maxError(const std::vector<Vec3d>& a, const std::vector<Vec3d>& b)
{
    CV_Assert(a.size() == b.size());
    double e = 0;
    for (size_t i = 0; i < a.size(); ++i)
        e = std::max(e, norm(a[i] - b[i]));
    return e;
}

}  // namespace

TEST(Sportpose_SceneSolver, noiseFreeSceneRecoversCamerasPlayersAndBall)
{
    std::mt19937 rng(41);
    Truth truth;
    const Scene scene = makeScene(rng, {{0, 10}, {5}}, truth);
    const Reconstruction r = reconstructScene(scene, createFitter(exactMarksParams()));

    EXPECT_EQ(r.image_size, scene.image_size);
    EXPECT_EQ(r.fps, scene.fps);
    EXPECT_EQ(r.frame_range, Vec2i(0, 20));
    ASSERT_EQ(r.world_corners.size(), 4u);
    EXPECT_LT(maxError(r.world_corners, truth.view.world_corners), 1e-12);
    // One camera per frame of the range, key-frames at the floor key-frames, the truth within micrometres at the
    // far corner of the rectangle (the camera is static, so also in between).
    ASSERT_EQ(r.cameras.size(), 21u);
    EXPECT_TRUE(r.failed_camera_keyframes.empty());
    for (size_t i = 0; i < r.cameras.size(); ++i)
    {
        EXPECT_EQ(r.cameras[i].frame, (int)i);
        EXPECT_EQ(r.cameras[i].keyframe, i == 0 || i == 20);
        EXPECT_NEAR(r.cameras[i].camera.fx, truth.view.camera.fx, 1e-4);
        EXPECT_LT(norm(r.cameras[i].camera.position() - truth.view.camera.position()), 1e-6);
    }

    ASSERT_EQ(r.players.size(), 2u);
    for (size_t p = 0; p < 2; ++p)
    {
        const ReconstructionPlayer& player = r.players[p];
        EXPECT_EQ(player.id, scene.players[p].id);
        EXPECT_TRUE(player.failed_keyframes.empty());
        ASSERT_EQ(player.frames.size(), 21u);  // every frame of the range
        EXPECT_NEAR(player.body.stature(), truth.bodies[p].stature(), 1e-3);
        for (size_t i = 0; i < player.frames.size(); ++i)
        {
            const ReconstructionPlayerFrame& f = player.frames[i];
            EXPECT_EQ(f.frame, (int)i);
            // The pose and the joints are one and the same body, on key-frames and in between.
            EXPECT_LT(maxError(f.joints, posingFeatures(player.body, f.pose)), 1e-9);
            EXPECT_TRUE(JointLimits().isFeasible(f.pose)) << player.id << " frame " << f.frame;
        }
        for (size_t k = 0; k < scene.players[p].keyframes.size(); ++k)
        {
            const ReconstructionPlayerFrame& f = player.frames[scene.players[p].keyframes[k].frame];
            EXPECT_TRUE(f.keyframe);
            ASSERT_EQ(f.joints.size(), (size_t)FEATURE_COUNT);
            EXPECT_LT(maxError(f.joints, posingFeatures(truth.bodies[p], truth.poses[p][k])), 1e-3)
                << player.id << " key-frame " << f.frame;
            EXPECT_LT(f.reprojection_px, 1e-3);
        }
        int keys = 0;
        for (const ReconstructionPlayerFrame& f : player.frames)
        {
            keys += f.keyframe;
            if (!f.keyframe)
            {
                EXPECT_TRUE(std::isnan(f.reprojection_px));
            }
        }
        EXPECT_EQ(keys, (int)scene.players[p].keyframes.size());
    }
    // Player 2 has one key-frame (5): held over the whole range.
    EXPECT_LT(maxError(r.players[1].frames[0].joints, r.players[1].frames[5].joints), 1e-12);
    EXPECT_LT(maxError(r.players[1].frames[20].joints, r.players[1].frames[5].joints), 1e-12);

    ASSERT_EQ(r.balls.size(), 1u);
    EXPECT_EQ(r.balls[0].id, "ball");
    EXPECT_TRUE(r.balls[0].failed_keyframes.empty());
    ASSERT_EQ(r.balls[0].frames.size(), 21u);
    for (size_t k = 0; k < 2; ++k)
    {
        const ReconstructionBallFrame& f = r.balls[0].frames[scene.balls[0].keyframes[k].frame];
        EXPECT_TRUE(f.keyframe);
        EXPECT_LT(norm(f.position - truth.ball_positions[0][k]), 1e-3);
    }
    // In between the ball moves linearly from its frame-0 to its frame-20 position.
    const ReconstructionBallFrame& mid = r.balls[0].frames[10];
    EXPECT_FALSE(mid.keyframe);
    EXPECT_LT(norm(mid.position - 0.5 * (r.balls[0].frames[0].position + r.balls[0].frames[20].position)), 1e-12);
}

TEST(Sportpose_SceneSolver, playersAreSolvedIndependently)
{
    // A player's reconstruction does not depend on who else is in the scene, even a player that cannot be solved.
    std::mt19937 rng(42);
    Truth truth;
    Scene both = makeScene(rng, {{0}, {0}}, truth, {0});
    useGivenCamera(both, truth);
    removeTrunk(both.players[1].keyframes[0]);
    Scene alone = both;
    alone.players.pop_back();
    // Noise-free marks: the priors on the pose, which bias them, off.
    const Reconstruction a = reconstructScene(alone, createFitter(exactMarksParams())), b = reconstructScene(both, createFitter(exactMarksParams()));
    ASSERT_EQ(a.players.size(), 1u);
    ASSERT_EQ(b.players.size(), 2u);
    ASSERT_EQ(a.players[0].frames.size(), 21u);
    ASSERT_EQ(b.players[0].frames.size(), 21u);
    EXPECT_LT(maxError(a.players[0].frames[0].joints, b.players[0].frames[0].joints), 1e-12);
    // One noise-free key-frame: the whole-body refinement may slide the body a little along the line of sight, a
    // flat valley under a telephoto lens (the sequence alone is exact: test_player_fitter.cpp).
    EXPECT_LT(maxError(b.players[0].frames[0].joints, posingFeatures(truth.bodies[0], truth.poses[0][0])), 0.02);
    EXPECT_TRUE(b.players[1].frames.empty());
    EXPECT_EQ(b.players[1].failed_keyframes, std::vector<int>{0});
}

TEST(Sportpose_SceneSolver, unsolvableKeyframeIsListedAndTheRestSolved)
{
    std::mt19937 rng(43);
    Truth truth;
    Scene scene = makeScene(rng, {{0, 12}}, truth, {0});
    useGivenCamera(scene, truth);
    removeTrunk(scene.players[0].keyframes[1]);
    const Reconstruction r = reconstructScene(scene, createFitter(exactMarksParams()));
    EXPECT_TRUE(r.world_corners.empty());  // no floor rectangle in this scene
    ASSERT_EQ(r.players.size(), 1u);
    const ReconstructionPlayer& p = r.players[0];
    EXPECT_EQ(p.failed_keyframes, std::vector<int>{12});
    ASSERT_EQ(p.failures.size(), 1u);
    EXPECT_NE(p.failures[0].find("trunk"), std::string::npos) << p.failures[0];
    EXPECT_EQ(p.failures[0].find('\n'), std::string::npos);
    // The failed key-frame is not a key-frame of the track: frame 0 is held over the whole range.
    ASSERT_EQ(p.frames.size(), 21u);
    EXPECT_TRUE(p.frames[0].keyframe);
    EXPECT_FALSE(p.frames[12].keyframe);
    EXPECT_LT(maxError(p.frames[0].joints, posingFeatures(truth.bodies[0], truth.poses[0][0])), 1e-3);
    EXPECT_LT(maxError(p.frames[12].joints, p.frames[0].joints), 1e-12);
}

TEST(Sportpose_SceneSolver, playerWithoutAnySolvableKeyframeIsKeptWithItsFailures)
{
    std::mt19937 rng(44);
    Truth truth;
    Scene scene = makeScene(rng, {{3, 7}}, truth, {0});
    useGivenCamera(scene, truth);
    for (ScenePlayerKeyframe& k : scene.players[0].keyframes)
        removeTrunk(k);
    const Reconstruction r = reconstructScene(scene);  // the ball is still there to be solved
    ASSERT_EQ(r.players.size(), 1u);
    const ReconstructionPlayer& p = r.players[0];
    EXPECT_EQ(p.id, "p1");
    EXPECT_TRUE(p.frames.empty());
    EXPECT_EQ(p.failed_keyframes, (std::vector<int>{3, 7}));
    ASSERT_EQ(p.failures.size(), 2u);
    for (const String& why : p.failures)
        EXPECT_NE(why.find("trunk"), std::string::npos) << why;
    EXPECT_NEAR(p.body.stature(), truth.bodies[0].stature(), 1e-9);  // the given stature is kept
    ASSERT_EQ(r.balls.size(), 1u);
    EXPECT_EQ(r.balls[0].frames.size(), 21u);
}

TEST(Sportpose_SceneSolver, ballKeyframeAboveTheHorizonIsSkippedAndListed)
{
    std::mt19937 rng(45);
    Truth truth;
    Scene scene = makeScene(rng, {}, truth, {0});
    const PinholeCamera low = useLowCamera(scene, truth);
    // Frame 20: a ball on the floor marked at the top of the image, which is above this camera's horizon.
    ASSERT_THROW(low.floorPoint(Point2d(960, 0)), cv::Exception);
    scene.balls[0].keyframes[1].image = Point2d(960, 0);
    const Reconstruction r = reconstructScene(scene);
    ASSERT_EQ(r.balls.size(), 1u);
    const ReconstructionBall& b = r.balls[0];
    ASSERT_EQ(b.frames.size(), 21u);  // the frame-0 key-frame, held
    EXPECT_TRUE(b.frames[0].keyframe);
    EXPECT_FALSE(b.frames[20].keyframe);
    EXPECT_LT(norm(b.frames[0].position - truth.ball_positions[0][0]), 1e-3);
    EXPECT_EQ(b.frames[20].position, b.frames[0].position);
    EXPECT_EQ(b.failed_keyframes, std::vector<int>{20});
    ASSERT_EQ(b.failures.size(), 1u);
    EXPECT_FALSE(b.failures[0].empty());
}

TEST(Sportpose_SceneSolver, nothingSolvableIsUnsolvableGeometry)
{
    std::mt19937 rng(46);
    Truth truth;
    Scene scene = makeScene(rng, {{0}}, truth, {0});
    useLowCamera(scene, truth);
    removeTrunk(scene.players[0].keyframes[0]);
    for (SceneBallKeyframe& k : scene.balls[0].keyframes)
        k.image = k.ground = Point2d(960, 0);
    try
    {
        reconstructScene(scene);
        FAIL() << "a scene with nothing solvable was reconstructed";
    }
    catch (const cv::Exception& e)
    {
        EXPECT_TRUE(isUnsolvableGeometry(e)) << e.err;
        EXPECT_NE(e.err.find("p1"), std::string::npos) << e.err;
        EXPECT_NE(e.err.find("ball"), std::string::npos) << e.err;
    }
}

TEST(Sportpose_SceneSolver, keyframesOutsideTheFrameRangeAreUsedButNotListed)
{
    std::mt19937 rng(47);
    Truth truth;
    Scene scene = makeScene(rng, {{0, 10}}, truth, {0, 20});
    removeTrunk(scene.players[0].keyframes[0]);  // its failure is outside the range too
    scene.frame_range = Vec2i(5, 15);
    const Reconstruction r = reconstructScene(scene, createFitter(exactMarksParams()));  // noise-free marks
    // Both floor key-frames lie outside: the cameras in the range are interpolated between them.
    ASSERT_EQ(r.cameras.size(), 11u);
    for (size_t i = 0; i < r.cameras.size(); ++i)
    {
        EXPECT_EQ(r.cameras[i].frame, 5 + (int)i);
        EXPECT_FALSE(r.cameras[i].keyframe);
    }
    ASSERT_EQ(r.players.size(), 1u);
    ASSERT_EQ(r.players[0].frames.size(), 11u);
    const ReconstructionPlayerFrame& key = r.players[0].frames[10 - 5];
    EXPECT_EQ(key.frame, 10);
    EXPECT_TRUE(key.keyframe);
    // Hints are marked over 2 cm only (the solver's reading of a hint): a joint nearer its parent's depth may take
    // the other root, a few cm off.
    EXPECT_LT(maxError(key.joints, posingFeatures(truth.bodies[0], truth.poses[0][1])), 0.05);
    for (const ReconstructionPlayerFrame& f : r.players[0].frames)
        EXPECT_EQ(f.keyframe, f.frame == 10);
    EXPECT_TRUE(r.players[0].failed_keyframes.empty());
    EXPECT_TRUE(r.players[0].failures.empty());
    ASSERT_EQ(r.balls.size(), 1u);
    // The ball's key-frames (0 and 20) lie outside: every frame of the range is between them, none a key-frame.
    ASSERT_EQ(r.balls[0].frames.size(), 11u);
    for (const ReconstructionBallFrame& f : r.balls[0].frames)
        EXPECT_FALSE(f.keyframe);
    const double t = 5.0 / 20.0;
    EXPECT_LT(norm(r.balls[0].frames[0].position -
                   ((1 - t) * truth.ball_positions[0][0] + t * truth.ball_positions[0][1])), 1e-3);
}

TEST(Sportpose_SceneSolver, smoothInterpolationKeepsTheKeyframesAndCurvesBetweenThem)
{
    std::mt19937 rng(48);
    Truth truth;
    Scene scene = makeScene(rng, {{0, 4, 20}}, truth, {0});
    useGivenCamera(scene, truth);
    // The marks hold no contacts: without this, each solve would guess them and fit the player three times, which
    // is not what is tested.
    FitterSettings params;
    params.infer_contacts = false;
    const Reconstruction linear = reconstructScene(scene, params);
    scene.interpolation = Scene::INTERPOLATION_SMOOTH;
    const Reconstruction smooth = reconstructScene(scene, params);
    const std::vector<ReconstructionPlayerFrame>& a = linear.players[0].frames;
    const std::vector<ReconstructionPlayerFrame>& b = smooth.players[0].frames;
    ASSERT_EQ(a.size(), 21u);
    ASSERT_EQ(b.size(), 21u);
    for (int k : {0, 4, 20})
    {
        EXPECT_TRUE(b[k].keyframe);
        EXPECT_EQ(a[k].joints, b[k].joints);  // the key-frames' own solve, whatever the mode
    }
    // Three uneven key-frames: Catmull-Rom leaves the straight segments of the linear mode.
    double differs = 0;
    for (int i = 5; i < 20; ++i)
    {
        differs = std::max(differs, norm(a[i].pose.root_position - b[i].pose.root_position));
        EXPECT_TRUE(JointLimits().isFeasible(b[i].pose)) << i;
    }
    EXPECT_GT(differs, 1e-3);
}
