// This file is part of sportpose. `sportpose eval-mocap`, part 1: the capture placed on a floor, a synthetic
// broadcast camera, and the scene a user would have marked on its pictures (only the scene goes to the solver).
#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include <opencv2/calib3d.hpp>
#include <opencv2/sportpose/body_model.hpp>
#include <opencv2/sportpose/bvh.hpp>
#include <opencv2/sportpose/scene.hpp>

#include "cli_common.hpp"
#include "eval_mocap.hpp"

namespace sportpose_cli {

using namespace cv;
using namespace cv::sportpose;
using nlohmann::json;

namespace {

// Euler angles wrap at +-180 degrees: interpolate the short way.
double lerpAngleDeg(double a, double b, double s)
{
    double d = std::fmod(b - a, 360.0);
    if (d > 180)
        d -= 360;
    else if (d < -180)
        d += 360;
    return a + s * d;
}

/* The capture's height standing upright, in the sense of BodyDimensions::stature() (sole to the top of the head):
the model's ankle height, the legs (@p leg, thigh + shank), the longest pelvis-to-head distance of the whole clip
(the trunk at its most upright) and the model's top half of the head. This is what a user who knows the player's
height gives; the legs' share of a stature (`leg_stature`, which sets the focal) is Winter's and can be 10 % off for
a capture rig (CMU 13: legs 1.80 m by their share, standing 1.66 m). */
double standingHeight(const BvhClip& clip, const BvhFeatureMap& map, double leg, double leg_stature)
{
    double trunk = 0;
    for (int f = 0; f < clip.frameCount(); ++f)
    {
        const std::vector<Vec3d> p = bvhPosingFeatures(clip, f, map);
        trunk = std::max(trunk, norm(p[FEATURE_HEAD] - p[FEATURE_PELVIS]));
    }
    const BodyDimensions b(leg_stature);
    return b.ankle_height + leg + trunk + b.headTop();
}

/* The clip at `fps`: every channel interpolated between the two nearest source frames (rotations the short way),
so that forward kinematics keeps every bone rigid (interpolating joint positions would shorten them). */
BvhClip resample(const BvhClip& clip, double fps)
{
    CV_Assert(clip.frame_time > 0 && clip.frameCount() > 0);
    const int n = clip.frameCount();
    const double duration = (n - 1) * clip.frame_time;
    const int m = (int)std::floor(duration * fps + 1e-9) + 1;
    std::vector<bool> is_rotation(clip.channelCount(), false);
    for (const BvhJoint& j : clip.joints)
        for (size_t c = 0; c < j.channels.size(); ++c)
            is_rotation[j.first_channel + c] = j.channels[c] >= BVH_X_ROTATION;
    BvhClip out = clip;
    out.frame_time = 1.0 / fps;
    out.motion.create(m, clip.motion.cols, CV_64F);
    for (int k = 0; k < m; ++k)
    {
        const double s = std::min(k / fps / clip.frame_time, (double)(n - 1));
        const int i0 = std::min((int)std::floor(s), n - 1), i1 = std::min(i0 + 1, n - 1);
        const double w = s - i0;
        for (int c = 0; c < clip.motion.cols; ++c)
        {
            const double a = clip.motion.at<double>(i0, c), b = clip.motion.at<double>(i1, c);
            out.motion.at<double>(k, c) = is_rotation[c] ? lerpAngleDeg(a, b, w) : a + w * (b - a);
        }
    }
    return out;
}

// camera_R_world of a camera at `position` looking at `target`, image x to the right, y down (OpenCV), Z world up.
Matx33d lookAt(const Vec3d& position, const Vec3d& target)
{
    const Vec3d z = normalize(target - position);
    const Vec3d x = normalize(z.cross(Vec3d(0, 0, 1)));
    const Vec3d y = z.cross(x);
    return Matx33d(x[0], x[1], x[2], y[0], y[1], y[2], z[0], z[1], z[2]);
}

bool inImage(const Point2d& p, const Size& size, double margin)
{
    return p.x >= margin && p.y >= margin && p.x <= size.width - 1 - margin && p.y <= size.height - 1 - margin;
}

json jpoint(const Point2d& p)
{
    return json::array({p.x, p.y});
}

std::string fmt(double v)
{
    std::ostringstream s;
    s.precision(3);
    s << std::fixed << v;
    return s.str();
}

}  // namespace

MocapScene synthesizeMocapScene(const EvalMocapSetup& o)
{
    MocapScene ms;
    const BvhClip source = readBvh(o.clip);
    if (source.frameCount() < 1 || !(source.frame_time > 0))
        throw CliError(o.clip + ": no motion (frames or Frame Time missing)");
    const BvhFeatureMap map = bvhFeatureMap(source, o.unit);
    ms.skeleton = map.skeleton;
    ms.source_fps = 1.0 / source.frame_time;
    const BvhClip clip = resample(source, o.fps);

    const int available = clip.frameCount();
    const int first = o.first_frame;
    int last = o.last_frame < 0 ? available - 1 : o.last_frame;
    if (first < 0 || first >= available || last < first)
        throw CliError("--frames: " + std::to_string(o.first_frame) + " " + std::to_string(o.last_frame) +
                       " is not a range of the clip's " + std::to_string(available) + " frames at " +
                       fmt(o.fps) + " fps");
    last = std::min(last, available - 1);
    // Whole key-frame steps only: the last scored frame is a key-frame, as a user marks the end of a clip.
    // With a floor step of its own, whole steps of both, so the last frame is a floor key-frame too.
    const int whole = o.floor_step > 0 ? std::lcm(o.keyframe_step, o.floor_step) : o.keyframe_step;
    const int steps = (last - first) / whole * (whole / o.keyframe_step);
    if (steps < 1)
        throw CliError("--floor-step: the clip is shorter than a step of both key-frames");
    last = first + steps * o.keyframe_step;
    for (int k = 0; k <= steps; ++k)
        ms.keyframes.push_back(k * o.keyframe_step);

    std::vector<std::vector<Vec3d> > mocap;
    for (int f = first; f <= last; ++f)
        mocap.push_back(bvhPosingFeatures(clip, f, map));
    const int frames = (int)mocap.size();

    // The capture's stature, from its legs and the anthropometric share they have of a stature (Winter's table
    // as BodyDimensions holds it): what "a player P px tall" refers to.
    double leg = 0;
    for (const auto& p : mocap)
        leg += 0.5 * (norm(p[FEATURE_L_HIP] - p[FEATURE_L_KNEE]) + norm(p[FEATURE_L_KNEE] - p[FEATURE_L_ANKLE]) +
                      norm(p[FEATURE_R_HIP] - p[FEATURE_R_KNEE]) + norm(p[FEATURE_R_KNEE] - p[FEATURE_R_ANKLE]));
    leg /= frames;
    const BodyDimensions unit_body(1.0);
    ms.stature = leg / (unit_body.thigh + unit_body.shank);
    const double ankle_height = BodyDimensions(ms.stature).ankle_height;
    ms.standing_height = standingHeight(clip, map, leg, ms.stature);

    // On the floor: the lowest ankle of the clip (2nd percentile, against a stray frame) at the model's ankle
    // height, since the capture's own floor height differs between studios.
    std::vector<double> low_ankle;
    for (const auto& p : mocap)
        low_ankle.push_back(std::min(p[FEATURE_L_ANKLE][2], p[FEATURE_R_ANKLE][2]));
    std::sort(low_ankle.begin(), low_ankle.end());
    const double floor_shift = ankle_height - low_ankle[(size_t)(0.02 * (frames - 1))];
    double min_x = 1e300, max_x = -1e300, min_y = 1e300, max_y = -1e300;
    for (auto& p : mocap)
        for (Vec3d& v : p)
        {
            v[2] += floor_shift;
            min_x = std::min(min_x, v[0]);
            max_x = std::max(max_x, v[0]);
            min_y = std::min(min_y, v[1]);
            max_y = std::max(max_y, v[1]);
        }

    // The floor rectangle (world origin at c1, doc/formats.md) contains the motion with a 1 m margin and is then
    // grown about its centre as far as the view allows, as a court marking around the player would be.
    const double margin = 1.0;
    const double half_a0 = 0.5 * (max_x - min_x) + margin, half_b0 = 0.5 * (max_y - min_y) + margin;
    const Vec2d motion_centre(0.5 * (min_x + max_x), 0.5 * (min_y + max_y));

    // The camera looks at the player's mid-height over the rectangle's centre; its focal makes the stature
    // player_height_px tall there.
    const double az = o.azimuth_deg * CV_PI / 180;
    auto cameraFor = [&](const Vec2d& centre) {
        const Vec3d target(centre[0], centre[1], 0.5 * ms.stature);
        const Vec3d position(centre[0] - o.camera_distance * std::sin(az),
                             centre[1] - o.camera_distance * std::cos(az), o.camera_height);
        PinholeCamera cam;
        const Matx33d R = lookAt(position, target);
        Rodrigues(R, cam.rvec);
        cam.tvec = -(R * position);
        cam.fx = cam.fy = o.player_height_px * norm(target - position) / ms.stature;
        cam.cx = (o.image_size.width - 1) * 0.5;
        cam.cy = (o.image_size.height - 1) * 0.5;
        return cam;
    };
    // The rectangle is [0, A] x [0, B] in the world: the motion is moved so that its centre is the rectangle's.
    const double edge_px = 10;  // corners at least this far inside the image, as a user must see them
    auto fits = [&](double half_a, double half_b, PinholeCamera& cam) {
        cam = cameraFor(Vec2d(half_a, half_b));
        const Vec3d corners[4] = {Vec3d(0, 0, 0), Vec3d(2 * half_a, 0, 0), Vec3d(2 * half_a, 2 * half_b, 0),
                                  Vec3d(0, 2 * half_b, 0)};
        for (const Vec3d& c : corners)
            if (cam.toCamera(c)[2] <= 0 || !inImage(cam.project(c), o.image_size, edge_px))
                return false;
        return true;
    };
    PinholeCamera cam;
    if (!fits(half_a0, half_b0, cam))
        throw CliError(o.clip + ": the motion spans " + fmt(max_x - min_x) + " x " + fmt(max_y - min_y) +
                       " m on the floor, more than a camera that makes the player " + fmt(o.player_height_px) +
                       " px tall sees (with a 1 m margin); use --frames to take a part of the clip, a smaller "
                       "--player-height-px or another --azimuth");
    double lo = 1, hi = 4;
    for (int it = 0; it < 30; ++it)
    {
        const double mid = 0.5 * (lo + hi);
        (fits(mid * half_a0, mid * half_b0, cam) ? lo : hi) = mid;
    }
    // Round the sides down to 10 cm, as court markings are (and so the corners stay in view).
    const double side_a = std::floor(20 * lo * half_a0) / 10, side_b = std::floor(20 * lo * half_b0) / 10;
    const double half_a = std::max(0.5 * side_a, half_a0), half_b = std::max(0.5 * side_b, half_b0);
    ms.rectangle = Size2d(2 * half_a, 2 * half_b);
    CV_Assert(fits(half_a, half_b, cam));
    ms.camera = cam;
    const Vec3d shift(half_a - motion_centre[0], half_b - motion_centre[1], 0);
    ms.truth = mocap;
    for (auto& p : ms.truth)
        for (Vec3d& v : p)
            v += shift;

    // The camera of every frame: the static one, or on a fixed head turning to follow the player's pelvis (smoothed
    // over a second, as a camera operator does) and zooming.
    const Vec3d C = cam.position();
    const int half_window = (int)std::lround(0.5 * o.fps);
    for (int f = 0; f < frames; ++f)
    {
        PinholeCamera c = cam;
        if (o.follow)
        {
            Vec3d aim(0, 0, 0);
            int n = 0;
            for (int g = std::max(0, f - half_window); g <= std::min(frames - 1, f + half_window); ++g, ++n)
                aim += ms.truth[g][FEATURE_PELVIS];
            aim *= 1.0 / n;
            aim[2] = 0.5 * ms.stature;
            const Matx33d R = lookAt(C, aim);
            Rodrigues(R, c.rvec);
            c.tvec = -(R * C);
        }
        const double t = f / o.fps;
        c.fx = c.fy = cam.fx * (1 + 0.01 * o.zoom_pct * 0.5 * (1 - std::cos(CV_PI * t / 2.0)));
        ms.cameras.push_back(c);
    }

    // The player must be in view on every frame (a user marks what is there).
    for (int f = 0; f < frames; ++f)
        for (int i = 0; i < FEATURE_COUNT; ++i)
            if (ms.cameras[f].toCamera(ms.truth[f][i])[2] <= 0 ||
                !inImage(ms.cameras[f].project(ms.truth[f][i]), o.image_size, 0))
                throw CliError(o.clip + ": at frame " + std::to_string(f) + " the " + posingFeatureName(i) +
                               " leaves the picture; use --frames, a smaller --player-height-px or another "
                               "--azimuth");

    // The marks: the floor (1 px noise) on every floor key-frame, and the 14 key-points (`noise_px`) on every
    // key-frame, seeded. A static camera sees the floor rectangle's four corners; a moving one its corners and
    // sides as far as they are in view, marked as points and lines.
    RNG rng((uint64)o.seed);
    const bool moving = o.follow || o.zoom_pct != 0;
    // With a floor step of its own or a moving camera, the floor's noise comes from a stream of its own, so that
    // runs that differ only in the camera mark the player with the same noise (a paired comparison); otherwise the
    // floor's and the key-points' noise interleave as they always have.
    RNG own_floor_rng((uint64)o.seed * 7919 + 17);
    RNG outlier_rng((uint64)o.seed * 104729 + 31);  // wrong clicks: the other marks' noise stays as it is
    RNG& floor_rng = o.floor_step > 0 || moving ? own_floor_rng : rng;
    const int floor_step = o.floor_step > 0 ? o.floor_step : o.keyframe_step;
    json floor_kf = json::array(), player_kf = json::array();
    const Vec3d corners[4] = {Vec3d(0, 0, 0), Vec3d(ms.rectangle.width, 0, 0),
                              Vec3d(ms.rectangle.width, ms.rectangle.height, 0), Vec3d(0, ms.rectangle.height, 0)};
    const auto noisy = [&](const Point2d& u) {
        return jpoint(Point2d(u.x + floor_rng.gaussian(o.corner_noise_px), u.y + floor_rng.gaussian(o.corner_noise_px)));
    };
    const auto markFloor = [&](int f) {
        const PinholeCamera& c = ms.cameras[f];
        json k = {{"frame", f}};
        if (!moving)
        {
            json marks = json::array();
            for (const Vec3d& X : corners)
                marks.push_back(noisy(c.project(X)));
            k["corners"] = marks;
        }
        else
        {
            json points = json::array(), lines = json::array();
            int constraints = 0;
            for (const Vec3d& X : corners)
                if (c.toCamera(X)[2] > 0 && inImage(c.project(X), o.image_size, edge_px))
                {
                    points.push_back({{"floor", json::array({X[0], X[1]})}, {"image", noisy(c.project(X))}});
                    constraints += 2;
                }
            for (int side = 0; side < 4; ++side)
            {
                const Vec3d a = corners[side], b = corners[(side + 1) % 4];
                std::vector<Point2d> seen;
                for (int s = 0; s <= 200; ++s)
                {
                    const Vec3d X = a + (b - a) * (s / 200.0);
                    if (c.toCamera(X)[2] > 0 && inImage(c.project(X), o.image_size, edge_px))
                        seen.push_back(c.project(X));
                }
                if (seen.size() < 2 || norm(seen.back() - seen.front()) < 30)
                    continue;
                json image = json::array();
                for (int m = 0; m < 6; ++m)
                    image.push_back(noisy(seen[(size_t)std::lround(m * (seen.size() - 1) / 5.0)]));
                lines.push_back({{"floor", json::array({json::array({a[0], a[1]}), json::array({b[0], b[1]})})},
                                 {"image", image}});
                constraints += 2;
            }
            if (constraints < 8)
                return;  // too little of the floor in view to mark
            if (!points.empty())
                k["points"] = points;
            if (!lines.empty())
                k["lines"] = lines;
        }
        floor_kf.push_back(k);
        ms.floor_keyframes.push_back(f);
    };
    // Frame by frame, the floor's marks before the key-points' (the noise's order of a static camera marked at
    // every key-frame, as it has always been drawn).
    for (int f = 0; f < frames; ++f)
    {
        if (f % floor_step == 0)
            markFloor(f);
        if (f % o.keyframe_step != 0)
            continue;
        const PinholeCamera& cam = ms.cameras[f];
        const std::vector<Vec3d>& X = ms.truth[f];
        json kp = json::object(), hints = json::object(), contacts = json::array(), same_depth = json::array();
        for (int i = 0; i < FEATURE_COUNT; ++i)
        {
            const Point2d u = cam.project(X[i]);
            Point2d m(u.x + rng.gaussian(o.noise_px), u.y + rng.gaussian(o.noise_px));
            if (o.outlier_share > 0 && outlier_rng.uniform(0.0, 1.0) < o.outlier_share)
            {
                const double a = outlier_rng.uniform(0.0, 2 * CV_PI);
                m += o.outlier_px * Point2d(std::cos(a), std::sin(a));
            }
            kp[posingFeatureName(i)] = jpoint(m);
        }
        if (o.hints)
        {
            for (int i = 0; i < FEATURE_COUNT; ++i)
            {
                const int parent = depthHintParent(i);
                if (parent < 0)
                    continue;
                // The solver's meaning (doc/multibody_fit.md): +1 when the joint lies before the point of its
                // own line of sight that is closest to the parent, -1 beyond it.
                const Vec3d ray = normalize(X[i] - C);
                const double along = norm(X[i] - C) - (X[parent] - C).dot(ray);
                if (std::abs(along) > o.hint_threshold)
                    hints[posingFeatureName(i)] = along < 0 ? 1 : -1;
                else if (o.same_depth)
                    same_depth.push_back(posingFeatureName(i));
            }
            for (int i : {FEATURE_L_ANKLE, FEATURE_R_ANKLE})
                if (X[i][2] < o.contact_height)
                    contacts.push_back(posingFeatureName(i));
        }
        json k = {{"frame", f}, {"keypoints", kp}};
        if (o.proposed)
            k["proposed"] = true;
        if (o.hints)
        {
            k["depth_hints"] = hints;
            k["contacts"] = contacts;
            if (!same_depth.empty())
                k["same_depth"] = same_depth;
        }
        player_kf.push_back(k);
    }

    json player = {{"id", "mocap"}, {"keyframes", player_kf}};
    if (o.give_stature)
        player["stature"] = ms.standing_height;
    ms.scene = {{"format", "sportpose-scene"},
                {"version", 1},
                {"image_size", json::array({o.image_size.width, o.image_size.height})},
                {"fps", o.fps},
                {"frame_range", json::array({0, frames - 1})},
                {"camera", moving ? json{{"intrinsics", o.zoom_pct != 0 ? "per_keyframe" : "fixed"}, {"model", "ptz"}}
                                  : json{{"intrinsics", "fixed"}, {"model", "independent"}}},
                {"floor", {{"rectangle", json::array({ms.rectangle.width, ms.rectangle.height})},
                           {"keyframes", floor_kf}}},
                {"players", json::array({player})}};
    return ms;
}

}  // namespace sportpose_cli
