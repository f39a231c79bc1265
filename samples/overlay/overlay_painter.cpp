// This file is part of sportpose. What sportpose_overlay draws on a frame.
#include "overlay_painter.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>
#include <opencv2/sportpose/body_model.hpp>
#include <opencv2/sportpose/floor_calibrator.hpp>

#include "clipped_projection.hpp"

using namespace cv;
using namespace cv::sportpose;

namespace sportpose_overlay {

namespace {

const double kPoleHeight = 1.8;   // the paper's height check (its Fig. 7)
const double kHeadRadius = 0.11;  // metres, to draw the head as a circle
const double kBallRadius = 0.11;  // a football

//! Bones between posing features; -1 stands for the neck, the midpoint of the two shoulders.
struct Bone
{
    int a, b;
    int side;  // 0 trunk, 1 left, 2 right
};
const int kNeck = -1;
const Bone kBones[] = {
    {FEATURE_PELVIS, kNeck, 0},           {kNeck, FEATURE_HEAD, 0},
    {FEATURE_PELVIS, FEATURE_L_HIP, 1},   {FEATURE_L_HIP, FEATURE_L_KNEE, 1},
    {FEATURE_L_KNEE, FEATURE_L_ANKLE, 1}, {kNeck, FEATURE_L_SHOULDER, 1},
    {FEATURE_L_SHOULDER, FEATURE_L_ELBOW, 1}, {FEATURE_L_ELBOW, FEATURE_L_WRIST, 1},
    {FEATURE_PELVIS, FEATURE_R_HIP, 2},   {FEATURE_R_HIP, FEATURE_R_KNEE, 2},
    {FEATURE_R_KNEE, FEATURE_R_ANKLE, 2}, {kNeck, FEATURE_R_SHOULDER, 2},
    {FEATURE_R_SHOULDER, FEATURE_R_ELBOW, 2}, {FEATURE_R_ELBOW, FEATURE_R_WRIST, 2},
};

int featureSide(int f)
{
    if (f == FEATURE_PELVIS || f == FEATURE_HEAD)
        return 0;
    return posingFeatureName(f)[0] == 'l' ? 1 : 2;
}

// The entry of a frame-ordered list for `frame`: one entry per frame is the rule, a search the fallback.
template <class T>
const T* atFrame(const std::vector<T>& list, int first, long frame)
{
    const long i = frame - first;
    if (i >= 0 && i < (long)list.size() && list[i].frame == frame)
        return &list[i];
    auto it = std::lower_bound(list.begin(), list.end(), frame,
                               [](const T& entry, long f) { return entry.frame < f; });
    return it != list.end() && it->frame == frame ? &*it : nullptr;
}

template <class T>
const T* keyframeAt(const std::vector<T>& keyframes, long frame)
{
    auto it = std::lower_bound(keyframes.begin(), keyframes.end(), frame,
                               [](const T& k, long f) { return k.frame < f; });
    return it != keyframes.end() && it->frame == frame ? &*it : nullptr;
}

// Text through a coverage mask: cv::putText renders into a small mask, the canvas blends it.
void text(YuvCanvas& canvas, const std::string& s, Point2d baseline_left, double scale, int thickness,
          const YuvColor& color, double opacity = 1.0)
{
    int baseline = 0;
    const Size size = getTextSize(s, FONT_HERSHEY_SIMPLEX, scale, thickness, &baseline);
    const int pad = thickness + 1;
    Mat mask(size.height + baseline + 2 * pad, size.width + 2 * pad, CV_8UC1, Scalar(0));
    putText(mask, s, Point(pad, pad + size.height), FONT_HERSHEY_SIMPLEX, scale, Scalar(255), thickness, LINE_AA);
    canvas.mask(mask, Point((int)std::lround(baseline_left.x) - pad, (int)std::lround(baseline_left.y) - pad - size.height),
                color, opacity);
}

}  // namespace

//! Colours and sizes for one canvas.
struct OverlayPainter::Style
{
    double unit;  // pixels per pixel-at-1080-lines
    YuvColor white, black, left, right, trunk, pole, mark, residual, key;

    explicit Style(const YuvCanvas& c)
    {
        unit = std::min(2.5, std::max(0.5, c.height() / 1080.0));
        white = c.color(255, 255, 255);
        black = c.color(0, 0, 0);
        left = c.color(40, 170, 255);
        right = c.color(255, 120, 30);
        trunk = c.color(255, 225, 70);
        pole = c.color(255, 60, 255);
        mark = c.color(70, 255, 70);
        residual = c.color(255, 40, 40);
        key = c.color(255, 210, 0);
    }
};

OverlayPainter::OverlayPainter(Reconstruction reconstruction, const Scene* scene, double grid_margin)
    : recon_(std::move(reconstruction))
{
    if (scene)
    {
        has_scene_ = true;
        scene_ = *scene;
    }
    if (recon_.world_corners.size() == 4)
    {
        double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
        for (const Vec3d& c : recon_.world_corners)
            x0 = std::min(x0, c[0]), y0 = std::min(y0, c[1]), x1 = std::max(x1, c[0]), y1 = std::max(y1, c[1]);
        has_rectangle_ = true;
        rectangle_ = Rect2d(x0, y0, x1 - x0, y1 - y0);
        grid_ = Rect2d(x0 - grid_margin, y0 - grid_margin, x1 - x0 + 2 * grid_margin, y1 - y0 + 2 * grid_margin);
    }
    else
    {
        // No rectangle: a grid around where the players and balls go.
        double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
        auto add = [&](const Vec3d& p) {
            x0 = std::min(x0, p[0]), y0 = std::min(y0, p[1]), x1 = std::max(x1, p[0]), y1 = std::max(y1, p[1]);
        };
        for (const ReconstructionPlayer& p : recon_.players)
            for (const ReconstructionPlayerFrame& f : p.frames)
                if (!f.joints.empty())
                    add(f.joints[FEATURE_PELVIS]);
        for (const ReconstructionBall& b : recon_.balls)
            for (const ReconstructionBallFrame& f : b.frames)
                add(f.position);
        if (x0 <= x1)
        {
            const double m = std::max(2.0, grid_margin);
            grid_ = Rect2d(std::floor(x0 - m), std::floor(y0 - m), std::ceil(x1 - x0 + 2 * m),
                           std::ceil(y1 - y0 + 2 * m));
        }
    }
    // Far beyond any sensible floor the grid would only be noise (and many lines to draw).
    const double limit = 400;
    if (grid_.width > limit || grid_.height > limit)
        grid_ = Rect2d();
}

bool OverlayPainter::draws(long frame) const
{
    return frame >= recon_.frame_range[0] && frame <= recon_.frame_range[1] &&
           atFrame(recon_.cameras, recon_.frame_range[0], frame) != nullptr;
}

void OverlayPainter::paintFloor(const ClippedProjection& projection, bool camera_keyframe, YuvCanvas& canvas,
                                const Style& s) const
{
    Point2d a, b;
    const double grid_width = 1.25 * s.unit, inside = 0.5, outside = 0.22;
    auto grid_line = [&](const Vec3d& p, const Vec3d& q, double opacity) {
        if (projection.segment(p, q, a, b))
            canvas.line(a, b, grid_width, s.white, opacity);
    };
    if (grid_.area() > 0)
    {
        const Rect2d& g = grid_;
        const Rect2d& r = rectangle_;
        // Lines x = const, then y = const, each split into the part over the rectangle and the parts beyond.
        for (double x = std::ceil(g.x); x <= g.x + g.width; x += 1)
        {
            if (has_rectangle_ && x >= r.x && x <= r.x + r.width)
            {
                grid_line(Vec3d(x, g.y, 0), Vec3d(x, r.y, 0), outside);
                grid_line(Vec3d(x, r.y, 0), Vec3d(x, r.y + r.height, 0), inside);
                grid_line(Vec3d(x, r.y + r.height, 0), Vec3d(x, g.y + g.height, 0), outside);
            }
            else
                grid_line(Vec3d(x, g.y, 0), Vec3d(x, g.y + g.height, 0), has_rectangle_ ? outside : inside);
        }
        for (double y = std::ceil(g.y); y <= g.y + g.height; y += 1)
        {
            if (has_rectangle_ && y >= r.y && y <= r.y + r.height)
            {
                grid_line(Vec3d(g.x, y, 0), Vec3d(r.x, y, 0), outside);
                grid_line(Vec3d(r.x, y, 0), Vec3d(r.x + r.width, y, 0), inside);
                grid_line(Vec3d(r.x + r.width, y, 0), Vec3d(g.x + g.width, y, 0), outside);
            }
            else
                grid_line(Vec3d(g.x, y, 0), Vec3d(g.x + g.width, y, 0), has_rectangle_ ? outside : inside);
        }
    }
    const std::vector<Vec3d>& c = recon_.world_corners;
    if (c.size() != 4)
        return;
    for (int i = 0; i < 4; ++i)
        if (projection.segment(c[i], c[(i + 1) % 4], a, b))
            canvas.line(a, b, 2.5 * s.unit, s.white, 0.9);
    if (!camera_keyframe)
        return;
    // The height check: what a 1.8 m person standing on each corner would look like.
    for (const Vec3d& corner : c)
    {
        const Vec3d top_world(corner[0], corner[1], kPoleHeight);
        Point2d foot, top;
        if (projection.depth(Vec3d(corner[0], corner[1], 0)) > 0.05 && projection.depth(top_world) > 0.05)
            verticalPoleImage(projection.camera(), corner, kPoleHeight, foot, top);
        else if (!projection.segment(Vec3d(corner[0], corner[1], 0), top_world, foot, top))
            continue;
        canvas.line(foot, top, 5 * s.unit, s.black, 0.45);
        canvas.line(foot, top, 3 * s.unit, s.pole);
        canvas.disc(top, 3.5 * s.unit, s.pole);
    }
}

void OverlayPainter::paintPlayer(const ClippedProjection& projection, const ReconstructionPlayer& player,
                                 const ReconstructionPlayerFrame& frame, YuvCanvas& canvas, const Style& s) const
{
    if (frame.joints.size() != (size_t)FEATURE_COUNT)
        return;
    const std::vector<Vec3d>& j = frame.joints;
    const Vec3d neck = 0.5 * (j[FEATURE_L_SHOULDER] + j[FEATURE_R_SHOULDER]);
    auto joint = [&](int f) -> const Vec3d& { return f == kNeck ? neck : j[f]; };
    const YuvColor* side_color[] = {&s.trunk, &s.left, &s.right};
    const double bone = 3 * s.unit;
    Point2d a, b;
    // A dark edge under every bone first, so the colours read on any background.
    for (const Bone& k : kBones)
        if (projection.segment(joint(k.a), joint(k.b), a, b))
            canvas.line(a, b, bone + 2 * s.unit, s.black, 0.4);
    for (const Bone& k : kBones)
        if (projection.segment(joint(k.a), joint(k.b), a, b))
            canvas.line(a, b, bone, *side_color[k.side]);
    for (int f = 0; f < FEATURE_COUNT; ++f)
        if (f != FEATURE_HEAD && projection.point(j[f], a))
            canvas.disc(a, 1.1 * bone, *side_color[featureSide(f)]);
    Point2d head;
    if (projection.point(j[FEATURE_HEAD], head))
    {
        const double r = std::max(3 * s.unit, kHeadRadius * projection.pixelsPerMetre(j[FEATURE_HEAD]));
        canvas.ring(head, r, 2 * s.unit, s.trunk);
        int baseline = 0;
        const double scale = 0.55 * s.unit;
        const Size size = getTextSize(player.id, FONT_HERSHEY_SIMPLEX, scale, 1, &baseline);
        text(canvas, player.id, Point2d(head.x - 0.5 * size.width, head.y - r - 6 * s.unit), scale,
             std::max(1, (int)std::lround(1.5 * s.unit)), s.white);
    }
}

void OverlayPainter::paintBall(const ClippedProjection& projection, const Vec3d& position, YuvCanvas& canvas,
                               const Style& s) const
{
    Point2d a, b;
    const Vec3d ground(position[0], position[1], 0);
    if (position[2] > 0.15 && projection.segment(position, ground, a, b))
    {
        canvas.line(a, b, 1.5 * s.unit, s.white, 0.6);
        if (projection.point(ground, a))
            canvas.disc(a, 2.5 * s.unit, s.black, 0.6);
    }
    if (projection.point(position, a))
    {
        const double r = std::max(3 * s.unit, kBallRadius * projection.pixelsPerMetre(position));
        canvas.disc(a, r, s.white);
        canvas.ring(a, r, 1.5 * s.unit, s.black, 0.8);
    }
}

void OverlayPainter::paintMarks(long frame, const ClippedProjection& projection, YuvCanvas& canvas,
                                const Style& s) const
{
    const double w = 1.5 * s.unit, r = 4.5 * s.unit;
    for (const ScenePlayer& player : scene_.players)
    {
        const ScenePlayerKeyframe* k = keyframeAt(player.keyframes, frame);
        if (!k)
            continue;
        const ReconstructionPlayerFrame* solved = nullptr;
        for (const ReconstructionPlayer& p : recon_.players)
            if (p.id == player.id)
                solved = atFrame(p.frames, recon_.frame_range[0], frame);
        for (int f = 0; f < FEATURE_COUNT && f < (int)k->marked.size(); ++f)
        {
            if (!k->marked[f])
                continue;
            const Point2d marked = k->keypoints[f];
            Point2d reprojected;
            if (solved && solved->joints.size() == (size_t)FEATURE_COUNT &&
                projection.point(solved->joints[f], reprojected))
                canvas.line(marked, reprojected, w, s.residual);
            canvas.ring(marked, r, w, s.mark);
        }
    }
    for (const SceneFloorKeyframe& k : scene_.floor_keyframes)
        if (k.frame == frame)
            for (const Point2d& c : k.corners)
            {
                canvas.line(c - Point2d(2 * r, 0), c + Point2d(2 * r, 0), w, s.mark);
                canvas.line(c - Point2d(0, 2 * r), c + Point2d(0, 2 * r), w, s.mark);
            }
    for (const SceneBall& ball : scene_.balls)
        if (const SceneBallKeyframe* k = keyframeAt(ball.keyframes, frame))
        {
            canvas.ring(k->image, r + 2 * s.unit, w, s.mark);
            if (k->has_ground)
                canvas.ring(k->ground, r, w, s.mark);
        }
}

void OverlayPainter::paintLabel(long frame, const std::string& keyframes, YuvCanvas& canvas, const Style& s) const
{
    const double scale = 0.8 * s.unit;
    const int thickness = std::max(1, (int)std::lround(2 * s.unit));
    const std::string label = "frame " + std::to_string(frame);
    int baseline = 0;
    const Size size = getTextSize(label, FONT_HERSHEY_SIMPLEX, scale, thickness, &baseline);
    const Point2d origin(14 * s.unit, 14 * s.unit + size.height);
    Size key_size(0, 0);
    const std::string key_text = keyframes.empty() ? "" : "KEY " + keyframes;
    if (!key_text.empty())
        key_size = getTextSize(key_text, FONT_HERSHEY_SIMPLEX, scale, thickness, &baseline);
    const double key_x = origin.x + size.width + 18 * s.unit;
    const double right = key_text.empty() ? origin.x + size.width : key_x + 2.2 * size.height + key_size.width;
    canvas.rectangle(Point2d(6 * s.unit, 6 * s.unit), Point2d(right + 8 * s.unit, origin.y + baseline + 6 * s.unit),
                     s.black, 0.5);
    text(canvas, label, origin, scale, thickness, s.white);
    if (key_text.empty())
        return;
    // The key-frame marker: a yellow bar, then which tracks have a key-frame here.
    const double h = 0.5 * size.height;
    const Point2d centre(key_x + h, origin.y - h);
    canvas.line(centre - Point2d(0, h), centre + Point2d(0, h), 1.2 * h, s.key);
    text(canvas, key_text, Point2d(key_x + 2.2 * size.height, origin.y), scale, thickness, s.key);
}

void OverlayPainter::paint(long frame, YuvCanvas& canvas) const
{
    const ReconstructionCamera* camera = atFrame(recon_.cameras, recon_.frame_range[0], frame);
    if (!draws(frame) || !camera)
        return;
    const Style style(canvas);
    const ClippedProjection projection(camera->camera, Size(canvas.width(), canvas.height()), 12 * style.unit);
    std::string keyframes = camera->keyframe ? "camera" : "";
    paintFloor(projection, camera->keyframe, canvas, style);

    // Players and balls, the farthest first so that nearer ones are drawn over them.
    struct Item
    {
        double depth;
        const ReconstructionPlayer* player;
        const ReconstructionPlayerFrame* player_frame;
        const ReconstructionBallFrame* ball_frame;
    };
    std::vector<Item> items;
    for (const ReconstructionPlayer& p : recon_.players)
        if (const ReconstructionPlayerFrame* f = atFrame(p.frames, recon_.frame_range[0], frame))
        {
            if (f->joints.size() != (size_t)FEATURE_COUNT)
                continue;
            items.push_back({projection.depth(f->joints[FEATURE_PELVIS]), &p, f, nullptr});
            if (f->keyframe)
                keyframes += (keyframes.empty() ? "" : " ") + p.id;
        }
    for (const ReconstructionBall& b : recon_.balls)
        if (const ReconstructionBallFrame* f = atFrame(b.frames, recon_.frame_range[0], frame))
        {
            items.push_back({projection.depth(f->position), nullptr, nullptr, f});
            if (f->keyframe)
                keyframes += (keyframes.empty() ? "" : " ") + b.id;
        }
    std::sort(items.begin(), items.end(), [](const Item& a, const Item& b) { return a.depth > b.depth; });
    for (const Item& item : items)
        if (item.player)
            paintPlayer(projection, *item.player, *item.player_frame, canvas, style);
        else
            paintBall(projection, item.ball_frame->position, canvas, style);

    if (has_scene_)
        paintMarks(frame, projection, canvas, style);
    paintLabel(frame, keyframes, canvas, style);
}

}  // namespace sportpose_overlay
