// This file is part of sportpose. Synthetic scene for tests and measurements (see synthetic_scene.hpp).
#include "synthetic_scene.hpp"

#include <cmath>

#include <opencv2/calib3d.hpp>
#include <opencv2/sportpose/body_model.hpp>
#include <opencv2/sportpose/floor_calibrator.hpp>

namespace sportpose_annotate {

using namespace cv::sportpose;

PinholeCamera syntheticCamera()
{
    const cv::Vec3d eye(10, -14, 9), target(10, 5, 0);
    const cv::Vec3d forward = cv::normalize(target - eye);
    const cv::Vec3d right = cv::normalize(forward.cross(cv::Vec3d(0, 0, 1)));
    const cv::Vec3d down = forward.cross(right);
    const cv::Matx33d camera_R_world(right[0], right[1], right[2], down[0], down[1], down[2], forward[0], forward[1],
                                     forward[2]);
    PinholeCamera c;
    c.fx = c.fy = 900;
    c.cx = 639.5;
    c.cy = 359.5;
    cv::Rodrigues(camera_R_world, c.rvec);
    c.tvec = -(camera_R_world * eye);
    return c;
}

namespace {
cv::Point2d rounded(const cv::Point2d& p) { return cv::Point2d(std::round(p.x * 10) / 10, std::round(p.y * 10) / 10); }
}  // namespace

Scene syntheticScene(int keyframes)
{
    const PinholeCamera camera = syntheticCamera();
    Scene scene;
    scene.image_size = cv::Size(1280, 720);
    scene.fps = 25;
    scene.frame_range = cv::Vec2i(0, 5 * std::max(1, keyframes) - 1);
    scene.rectangle = cv::Size2d(20, 10);
    SceneFloorKeyframe floor;
    floor.frame = 0;
    for (const cv::Point2d& c : rectangleFloorPoints(scene.rectangle))
        floor.corners.push_back(rounded(camera.project(cv::Vec3d(c.x, c.y, 0))));
    scene.floor_keyframes.push_back(floor);

    const BodyDimensions body(1.80);
    ScenePlayer player;
    player.id = "p1";
    player.stature = 1.80;
    SceneBall ball;
    ball.id = "ball";
    for (int k = 0; k < keyframes; ++k)
    {
        BodyPose pose = BodyPose::rest(body);
        const double heading = 0.08 * k;  // turning slowly while walking along X
        pose.setRootOrientation(cv::Vec4d(std::cos(heading / 2), 0, 0, std::sin(heading / 2)));
        pose.root_position[0] = 4 + 0.5 * k;
        pose.root_position[1] = 4 + 0.1 * k;
        const std::vector<cv::Vec3d> features = posingFeatures(body, pose);
        ScenePlayerKeyframe kf;
        kf.frame = 5 * k;
        for (int f = 0; f < FEATURE_COUNT; ++f)
        {
            kf.keypoints[f] = rounded(camera.project(features[f]));
            kf.marked[f] = 1;
        }
        kf.contacts[FEATURE_L_ANKLE] = kf.contacts[FEATURE_R_ANKLE] = 1;
        player.keyframes.push_back(kf);
        if (k % 5 == 0)
        {
            SceneBallKeyframe b;
            b.frame = 5 * k;
            const cv::Vec3d at(6 + 0.4 * k, 6, 0.5 + 0.1 * k);
            b.image = rounded(camera.project(at));
            b.has_ground = true;
            b.ground = rounded(camera.project(cv::Vec3d(at[0], at[1], 0)));
            ball.keyframes.push_back(b);
        }
    }
    scene.players.push_back(player);
    scene.balls.push_back(ball);
    return scene;
}

}  // namespace sportpose_annotate
