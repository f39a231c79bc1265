// This file is part of sportpose. The annotator's document model (see document.hpp).
#include "document.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/sportpose/body_model.hpp>

namespace sportpose_annotate {

using namespace cv::sportpose;

namespace {
const size_t kUndoDepth = 500;  // snapshots kept; the oldest are dropped beyond that

template <class Keyframes>
int indexAtFrame(const Keyframes& keyframes, int frame)
{
    for (size_t i = 0; i < keyframes.size(); ++i)
        if (keyframes[i].frame == frame)
            return static_cast<int>(i);
    return -1;
}

// The key-frame at `frame`, inserted in frame order (the scene file keeps each track sorted).
template <class Keyframes, class Make>
typename Keyframes::value_type& keyframeAt(Keyframes& keyframes, int frame, Make make)
{
    const int i = indexAtFrame(keyframes, frame);
    if (i >= 0)
        return keyframes[i];
    auto it = std::find_if(keyframes.begin(), keyframes.end(), [&](const auto& k) { return k.frame > frame; });
    it = keyframes.insert(it, make());
    it->frame = frame;
    return *it;
}

bool validTrack(size_t size, int track) { return track >= 0 && static_cast<size_t>(track) < size; }
}  // namespace

Document::Document(const Scene& scene) : scene_(scene) {}

Scene& Document::beginEdit()
{
    undo_.push_back(scene_);
    if (undo_.size() > kUndoDepth)
        undo_.pop_front();
    redo_.clear();
    ++revision_;
    return scene_;
}

Scene& Document::continueEdit()
{
    ++revision_;
    return scene_;
}

bool Document::undo()
{
    if (undo_.empty())
        return false;
    redo_.push_back(scene_);
    scene_ = undo_.back();
    undo_.pop_back();
    ++revision_;
    return true;
}

bool Document::redo()
{
    if (redo_.empty())
        return false;
    undo_.push_back(scene_);
    scene_ = redo_.back();
    redo_.pop_back();
    ++revision_;
    return true;
}

int floorKeyframeIndex(const Scene& scene, int frame) { return indexAtFrame(scene.floor_keyframes, frame); }

int playerKeyframeIndex(const Scene& scene, int player, int frame)
{
    return validTrack(scene.players.size(), player) ? indexAtFrame(scene.players[player].keyframes, frame) : -1;
}

int ballKeyframeIndex(const Scene& scene, int ball, int frame)
{
    return validTrack(scene.balls.size(), ball) ? indexAtFrame(scene.balls[ball].keyframes, frame) : -1;
}

ScenePlayerKeyframe& playerKeyframe(Scene& scene, int player, int frame)
{
    CV_Assert(validTrack(scene.players.size(), player));
    return keyframeAt(scene.players[player].keyframes, frame, [] { return ScenePlayerKeyframe(); });
}

SceneFloorKeyframe& floorKeyframe(Scene& scene, int frame)
{
    return keyframeAt(scene.floor_keyframes, frame, [] { return SceneFloorKeyframe(); });
}

SceneBallKeyframe& ballKeyframe(Scene& scene, int ball, int frame)
{
    CV_Assert(validTrack(scene.balls.size(), ball));
    return keyframeAt(scene.balls[ball].keyframes, frame, [] { return SceneBallKeyframe(); });
}

std::set<int> keyframeFrames(const Scene& scene)
{
    const std::vector<int> frames = cv::sportpose::sceneKeyframeFrames(scene);
    return std::set<int>(frames.begin(), frames.end());
}

bool pointPosition(const Scene& scene, const PointRef& ref, cv::Point2d& position)
{
    switch (ref.kind)
    {
    case POINT_FLOOR_CORNER: {
        const int k = floorKeyframeIndex(scene, ref.frame);
        if (k < 0 || ref.index < 0 || ref.index >= static_cast<int>(scene.floor_keyframes[k].corners.size()))
            return false;
        position = scene.floor_keyframes[k].corners[ref.index];
        return true;
    }
    case POINT_PLAYER: {
        const int k = playerKeyframeIndex(scene, ref.track, ref.frame);
        if (k < 0 || ref.index < 0 || ref.index >= FEATURE_COUNT)
            return false;
        const ScenePlayerKeyframe& kf = scene.players[ref.track].keyframes[k];
        if (!kf.marked[ref.index])
            return false;
        position = kf.keypoints[ref.index];
        return true;
    }
    case POINT_BALL_IMAGE:
    case POINT_BALL_GROUND: {
        const int k = ballKeyframeIndex(scene, ref.track, ref.frame);
        if (k < 0)
            return false;
        const SceneBallKeyframe& kf = scene.balls[ref.track].keyframes[k];
        if (ref.kind == POINT_BALL_GROUND && !kf.has_ground)
            return false;
        position = ref.kind == POINT_BALL_IMAGE ? kf.image : kf.ground;
        return true;
    }
    default:
        return false;
    }
}

void setPointPosition(Scene& scene, const PointRef& ref, const cv::Point2d& position)
{
    switch (ref.kind)
    {
    case POINT_FLOOR_CORNER: {
        CV_Assert(ref.index >= 0 && ref.index < 4);
        SceneFloorKeyframe& kf = floorKeyframe(scene, ref.frame);
        if (static_cast<int>(kf.corners.size()) <= ref.index)
            kf.corners.resize(ref.index + 1, position);
        kf.corners[ref.index] = position;
        break;
    }
    case POINT_PLAYER: {
        CV_Assert(ref.index >= 0 && ref.index < FEATURE_COUNT);
        ScenePlayerKeyframe& kf = playerKeyframe(scene, ref.track, ref.frame);
        kf.keypoints[ref.index] = position;
        kf.marked[ref.index] = 1;
        break;
    }
    case POINT_BALL_IMAGE:
        ballKeyframe(scene, ref.track, ref.frame).image = position;
        break;
    case POINT_BALL_GROUND: {
        SceneBallKeyframe& kf = ballKeyframe(scene, ref.track, ref.frame);
        kf.ground = position;
        kf.has_ground = true;
        break;
    }
    default:
        break;
    }
}

void removePoint(Scene& scene, const PointRef& ref)
{
    switch (ref.kind)
    {
    case POINT_FLOOR_CORNER: {
        const int k = floorKeyframeIndex(scene, ref.frame);
        if (k >= 0)
            scene.floor_keyframes.erase(scene.floor_keyframes.begin() + k);
        break;
    }
    case POINT_PLAYER: {
        const int k = playerKeyframeIndex(scene, ref.track, ref.frame);
        if (k < 0)
            break;
        auto& keyframes = scene.players[ref.track].keyframes;
        ScenePlayerKeyframe& kf = keyframes[k];
        kf.marked[ref.index] = 0;
        kf.depth_hints[ref.index] = 0;
        kf.contacts[ref.index] = 0;
        if (kf.isSameDepth(ref.index))
            kf.same_depth[ref.index] = 0;
        if (kf.markedCount() == 0)
            keyframes.erase(keyframes.begin() + k);
        break;
    }
    case POINT_BALL_IMAGE:
    case POINT_BALL_GROUND: {
        const int k = ballKeyframeIndex(scene, ref.track, ref.frame);
        if (k < 0)
            break;
        auto& keyframes = scene.balls[ref.track].keyframes;
        if (ref.kind == POINT_BALL_GROUND)
            keyframes[k].has_ground = false;
        else
            keyframes.erase(keyframes.begin() + k);  // the ground point alone means nothing
        break;
    }
    default:
        break;
    }
}

std::vector<PointRef> pointsAtFrame(const Scene& scene, int frame)
{
    std::vector<PointRef> points;
    const int f = floorKeyframeIndex(scene, frame);
    if (f >= 0)
        for (size_t i = 0; i < scene.floor_keyframes[f].corners.size(); ++i)
            points.push_back({POINT_FLOOR_CORNER, -1, static_cast<int>(i), frame});
    for (size_t p = 0; p < scene.players.size(); ++p)
    {
        const int k = playerKeyframeIndex(scene, static_cast<int>(p), frame);
        if (k < 0)
            continue;
        for (int i = 0; i < FEATURE_COUNT; ++i)
            if (scene.players[p].keyframes[k].marked[i])
                points.push_back({POINT_PLAYER, static_cast<int>(p), i, frame});
    }
    for (size_t b = 0; b < scene.balls.size(); ++b)
    {
        const int k = ballKeyframeIndex(scene, static_cast<int>(b), frame);
        if (k < 0)
            continue;
        points.push_back({POINT_BALL_IMAGE, static_cast<int>(b), 0, frame});
        if (scene.balls[b].keyframes[k].has_ground)
            points.push_back({POINT_BALL_GROUND, static_cast<int>(b), 0, frame});
    }
    return points;
}

PointRef pointNear(const Scene& scene, int frame, const cv::Point2d& position, double radius)
{
    PointRef best;
    double best_distance = radius;
    for (const PointRef& ref : pointsAtFrame(scene, frame))
    {
        cv::Point2d p;
        if (!pointPosition(scene, ref, p))
            continue;
        const double d = std::hypot(p.x - position.x, p.y - position.y);
        if (d <= best_distance)
        {
            best_distance = d;
            best = ref;
        }
    }
    return best;
}

namespace {
template <class Tracks>
std::string newId(const Tracks& tracks, const std::string& prefix)
{
    for (int n = static_cast<int>(tracks.size()) + 1;; ++n)
    {
        const std::string id = prefix + std::to_string(n);
        if (std::none_of(tracks.begin(), tracks.end(), [&](const auto& t) { return t.id == id; }))
            return id;
    }
}
}  // namespace

std::string newPlayerId(const Scene& scene) { return newId(scene.players, "p"); }
std::string newBallId(const Scene& scene) { return newId(scene.balls, "ball"); }

}  // namespace sportpose_annotate
