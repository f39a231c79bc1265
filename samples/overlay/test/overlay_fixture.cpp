// This file is part of sportpose. Test and benchmark helper of sportpose_overlay: writes a synthetic
// reconstruction and the scene (doc/formats.md) a user would have marked, for a clip of a given size,
// so that a clip generated with ffmpeg's lavfi sources has something to be drawn on it.
//
//   sportpose_overlay_fixture --size W H --frames FIRST LAST [--fps F] [--players N] [--keyframe-step K]
//                             [--camera X Y Z FOCAL] -r RECON [-s SCENE]
//
// A 10 m x 6 m floor rectangle filmed from 7 m up and 14 m behind its near side (or from X Y Z with a focal of
// FOCAL image widths) by a camera that pans slowly;
// N players walk across it swinging arms and legs; a ball bounces between them. Every frame of the range is in
// the reconstruction; every K-th is a key-frame of the camera, the floor, the players and the ball, and the scene
// marks there the projected key-points (a few of them 3 px off, so the residuals show).
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/sportpose/reconstruction_io.hpp>
#include <opencv2/sportpose/scene.hpp>

using namespace cv;
using namespace cv::sportpose;
using nlohmann::json;

namespace {

// A camera at `eye` looking at `target`, the world's Z up in the image.
PinholeCamera lookAt(double focal, Size size, const Vec3d& eye, const Vec3d& target)
{
    const Vec3d z = normalize(target - eye), x = normalize(z.cross(Vec3d(0, 0, 1))), y = z.cross(x);
    const Matx33d camera_R_world(x[0], x[1], x[2], y[0], y[1], y[2], z[0], z[1], z[2]);
    PinholeCamera c;
    c.fx = c.fy = focal;
    c.cx = 0.5 * (size.width - 1);
    c.cy = 0.5 * (size.height - 1);
    Rodrigues(camera_R_world, c.rvec);
    c.tvec = -(camera_R_world * eye);
    return c;
}

Vec4d axisAngle(const Vec3d& axis, double angle)
{
    const Vec3d a = normalize(axis) * std::sin(angle / 2);
    return Vec4d(std::cos(angle / 2), a[0], a[1], a[2]);
}

json point(const Point2d& p)
{
    return json::array({p.x, p.y});
}

int fail(const std::string& message)
{
    std::cerr << "error: " << message << "\n";
    return 2;
}

}  // namespace

int main(int argc, char** argv)
{
    Size size(320, 240);
    int first = 0, last = 49, players = 2, step = 10;
    double fps = 25;
    std::string recon_path, scene_path;
    Vec3d eye(5, -14, 7);
    double focal_widths = 1.1;
    for (int i = 1; i < argc; ++i)
    {
        const std::string a = argv[i];
        auto need = [&](int n) {
            if (i + n >= argc)
                std::exit(fail(a + ": expects " + std::to_string(n) + " values"));
        };
        if (a == "--size")
            need(2), size = Size(std::atoi(argv[i + 1]), std::atoi(argv[i + 2])), i += 2;
        else if (a == "--frames")
            need(2), first = std::atoi(argv[i + 1]), last = std::atoi(argv[i + 2]), i += 2;
        else if (a == "--fps")
            need(1), fps = std::atof(argv[++i]);
        else if (a == "--players")
            need(1), players = std::atoi(argv[++i]);
        else if (a == "--keyframe-step")
            need(1), step = std::max(1, std::atoi(argv[++i]));
        else if (a == "--camera")
            need(4), eye = Vec3d(std::atof(argv[i + 1]), std::atof(argv[i + 2]), std::atof(argv[i + 3])),
                focal_widths = std::atof(argv[i + 4]), i += 4;
        else if (a == "-r")
            need(1), recon_path = argv[++i];
        else if (a == "-s")
            need(1), scene_path = argv[++i];
        else
            return fail("unknown argument '" + a + "'");
    }
    if (recon_path.empty() || size.width <= 0 || size.height <= 0 || last < first || players < 0 || fps <= 0)
        return fail("usage: sportpose_overlay_fixture --size W H --frames FIRST LAST [--fps F] [--players N] "
                    "[--keyframe-step K] -r RECON [-s SCENE]");
    try
    {
        Reconstruction r;
        r.image_size = size;
        r.fps = fps;
        r.frame_range = Vec2i(first, last);
        const Size2d rect(10, 6);
        r.world_corners = {Vec3d(0, 0, 0), Vec3d(rect.width, 0, 0), Vec3d(rect.width, rect.height, 0),
                           Vec3d(0, rect.height, 0)};
        const double focal = focal_widths * size.width;
        auto isKey = [&](int frame) { return (frame - first) % step == 0 || frame == last; };
        for (int f = first; f <= last; ++f)
        {
            const double t = (f - first) / fps;
            ReconstructionCamera c;
            c.frame = f;
            c.keyframe = isKey(f);
            c.camera = lookAt(focal, size, eye, Vec3d(5 + 0.8 * std::sin(0.4 * t), 3, 0));
            r.cameras.push_back(c);
        }
        for (int p = 0; p < players; ++p)
        {
            ReconstructionPlayer player;
            player.id = "p" + std::to_string(p + 1);
            player.body = BodyDimensions(1.70 + 0.05 * (p % 4));
            // Player p walks from one side of the rectangle to the other, on its own lane.
            const Vec3d start(1.5 + 1.5 * (p % 5), 1 + 1.1 * (p % 4), 0);
            const double heading = (p % 2 ? -1 : 1) * (0.6 + 0.3 * p);
            const Vec3d direction(-std::sin(heading), std::cos(heading), 0);  // the body's +Y turned by heading
            for (int f = first; f <= last; ++f)
            {
                const double t = (f - first) / fps, phase = 2 * CV_PI * 0.9 * t + p;
                BodyPose pose = BodyPose::rest(player.body);
                pose.setRootOrientation(axisAngle(Vec3d(0, 0, 1), heading));
                const Vec3d at = start + direction * (1.2 * std::fmod(t, 5.0));
                pose.root_position = Vec3d(at[0], at[1], pose.root_position[2]);
                pose.setRotation(JOINT_L_SHOULDER, axisAngle(Vec3d(1, 0, 0), 0.5 * std::sin(phase)));
                pose.setRotation(JOINT_R_SHOULDER, axisAngle(Vec3d(1, 0, 0), -0.5 * std::sin(phase)));
                pose.setRotation(JOINT_L_ELBOW, axisAngle(Vec3d(1, 0, 0), 0.4));
                pose.setRotation(JOINT_R_ELBOW, axisAngle(Vec3d(1, 0, 0), 0.4));
                pose.setRotation(JOINT_L_HIP, axisAngle(Vec3d(1, 0, 0), -0.35 * std::sin(phase)));
                pose.setRotation(JOINT_R_HIP, axisAngle(Vec3d(1, 0, 0), 0.35 * std::sin(phase)));
                ReconstructionPlayerFrame frame;
                frame.frame = f;
                frame.keyframe = isKey(f);
                frame.pose = pose;
                frame.joints = posingFeatures(player.body, pose);
                frame.reprojection_px = frame.keyframe ? 0.0 : std::numeric_limits<double>::quiet_NaN();
                player.frames.push_back(frame);
            }
            r.players.push_back(player);
        }
        ReconstructionBall ball;
        ball.id = "ball";
        for (int f = first; f <= last; ++f)
        {
            const double t = (f - first) / fps;
            ReconstructionBallFrame b;
            b.frame = f;
            b.keyframe = isKey(f);
            b.position = Vec3d(3 + 4 * std::fabs(std::sin(0.3 * t)), 2.5, 0.11 + 1.5 * std::fabs(std::sin(2 * t)));
            ball.frames.push_back(b);
        }
        r.balls.push_back(ball);
        writeReconstruction(recon_path, r);

        if (scene_path.empty())
            return 0;
        json j;
        j["format"] = "sportpose-scene";
        j["version"] = 1;
        j["image_size"] = {size.width, size.height};
        j["fps"] = fps;
        j["frame_range"] = {first, last};
        j["camera"]["keyframes"] = json::array();
        j["floor"]["rectangle"] = {rect.width, rect.height};
        j["floor"]["keyframes"] = json::array();
        for (const ReconstructionCamera& c : r.cameras)
        {
            if (!c.keyframe)
                continue;
            const PinholeCamera& k = c.camera;
            j["camera"]["keyframes"].push_back({{"frame", c.frame}, {"fx", k.fx}, {"fy", k.fy}, {"cx", k.cx},
                                               {"cy", k.cy}, {"rvec", {k.rvec[0], k.rvec[1], k.rvec[2]}},
                                               {"tvec", {k.tvec[0], k.tvec[1], k.tvec[2]}}});
            json corners = json::array();
            for (const Vec3d& w : r.world_corners)
                corners.push_back(point(k.project(w)));
            j["floor"]["keyframes"].push_back({{"frame", c.frame}, {"corners", corners}});
        }
        j["players"] = json::array();
        for (const ReconstructionPlayer& p : r.players)
        {
            json player = {{"id", p.id}, {"keyframes", json::array()}};
            for (const ReconstructionPlayerFrame& f : p.frames)
            {
                if (!f.keyframe)
                    continue;
                const PinholeCamera& k = r.cameras[f.frame - first].camera;
                json keypoints = json::object();
                for (int i = 0; i < FEATURE_COUNT; ++i)
                {
                    // The wrists marked a little off, as a user would: their residuals show.
                    const Point2d off = (i == FEATURE_L_WRIST || i == FEATURE_R_WRIST) ? Point2d(3, -2) : Point2d();
                    keypoints[posingFeatureName(i)] = point(k.project(f.joints[i]) + off);
                }
                player["keyframes"].push_back({{"frame", f.frame}, {"keypoints", keypoints}});
            }
            j["players"].push_back(player);
        }
        json ball_keyframes = json::array();
        for (const ReconstructionBallFrame& b : r.balls[0].frames)
            if (b.keyframe)
            {
                const PinholeCamera& k = r.cameras[b.frame - first].camera;
                ball_keyframes.push_back({{"frame", b.frame}, {"image", point(k.project(b.position))},
                                          {"ground", point(k.project(Vec3d(b.position[0], b.position[1], 0)))}});
            }
        j["balls"] = json::array({{{"id", "ball"}, {"keyframes", ball_keyframes}}});
        const std::string text = j.dump(1);
        parseScene(text, false, scene_path);  // what the fixture writes must be a valid scene
        std::ofstream out(scene_path);
        out << text << "\n";
        if (!out)
            return fail(scene_path + ": cannot write");
    }
    catch (const cv::Exception& e)
    {
        return fail(e.err);
    }
    return 0;
}
