// This file is part of sportpose. The annotator's live fit (see live_fit.hpp).
#include "live_fit.hpp"

#include <chrono>

#include <opencv2/sportpose/ball.hpp>
#include <opencv2/sportpose/keyframe_cameras.hpp>
#include <opencv2/sportpose/scene_solver.hpp>

#include "scene_writer.hpp"

namespace sportpose_annotate {

using namespace cv::sportpose;

namespace {
double since(std::chrono::steady_clock::time_point start)
{
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

void addFailures(FitResult& r)
{
    for (size_t i = 0; i < r.reconstruction.failed_camera_keyframes.size(); ++i)
        r.warnings.push_back("floor key-frame " + std::to_string(r.reconstruction.failed_camera_keyframes[i]) + ": " +
                             r.reconstruction.camera_failures[i]);
    for (const ReconstructionPlayer& p : r.reconstruction.players)
        for (size_t i = 0; i < p.failed_keyframes.size(); ++i)
            r.warnings.push_back("player " + p.id + ", key-frame " + std::to_string(p.failed_keyframes[i]) + ": " +
                                 p.failures[i]);
    for (const ReconstructionBall& b : r.reconstruction.balls)
        for (size_t i = 0; i < b.failed_keyframes.size(); ++i)
            r.warnings.push_back("ball " + b.id + ", key-frame " + std::to_string(b.failed_keyframes[i]) + ": " +
                                 b.failures[i]);
}
}  // namespace

namespace {
// The quick stage adds hints that only keep the roots of the last solve, also where a joint is level with its
// parent: those must not push it off that depth (the fitter's setting hint_margin, `sportpose params`). The body
// is held in this stage, and the margin matters for the body fit of the full stage. Nor does it weigh the pose
// prior: the prior judges only joints left open, and the hints that keep the last roots close them, so a warm solve
// would lose the pull a cold one had and jump by centimetres on a 1 px edit; the full stage weighs it.
cv::Ptr<PlayerFitter> quickFitter()
{
    PlayerFitter::Params params;
    params.use_pose_prior = false;
    cv::Ptr<PlayerFitter> f = PlayerFitter::create(params);
    cv::FileStorage in("%YAML:1.0\ntuning: { hint_margin: 0 }\n", cv::FileStorage::READ | cv::FileStorage::MEMORY);
    f->read(in.root());
    return f;
}
}  // namespace

LiveFit::LiveFit(FullFit mode) : mode_(mode), fitter_(quickFitter())
{
    if (mode_ == FULL_BACKGROUND)
        thread_ = std::thread([this] { worker(); });
}

LiveFit::~LiveFit()
{
    if (thread_.joinable())
    {
        {
            std::lock_guard<std::mutex> lock(mutex_);
            stop_ = true;
        }
        wake_.notify_all();
        thread_.join();
    }
}

bool LiveFit::busy() const
{
    std::lock_guard<std::mutex> lock(mutex_);
    return running_ || !requested_.empty() || finished_ != nullptr;
}

FitResult LiveFit::solveFull(const std::string& text) const
{
    const auto start = std::chrono::steady_clock::now();
    FitResult r;
    r.complete = true;
    try
    {
        r.reconstruction = reconstructScene(parseScene(text, false, "the annotated scene"));
        r.ok = true;
        addFailures(r);
    }
    catch (const cv::Exception& e)
    {
        r.message = "no fit: " + e.err;  // not solvable yet is the normal state while marking
    }
    catch (const std::exception& e)
    {
        r.message = std::string("no fit: ") + e.what();
    }
    r.milliseconds = since(start);
    return r;
}

FitResult LiveFit::solveQuick(const std::string& text, int frame)
{
    const auto start = std::chrono::steady_clock::now();
    FitResult r;
    try
    {
        const Scene scene = parseScene(text, false, "the annotated scene");
        const KeyframeCameras cameras = solveKeyframeCameras(scene);
        const PinholeCamera& camera = cameras.nearest(frame);
        Reconstruction& out = r.reconstruction;
        out.image_size = scene.image_size;
        out.fps = scene.fps;
        out.frame_range = cv::Vec2i(frame, frame);
        if (scene.rectangle.width > 0 && !scene.floor_keyframes.empty())
            out.world_corners = cameras.worldCorners(scene.rectangle);
        ReconstructionCamera rc;
        rc.frame = frame;
        rc.camera = camera;
        for (const KeyframeCamera& k : cameras.cameras)
            rc.keyframe = rc.keyframe || k.frame == frame;
        out.cameras.push_back(rc);
        out.failed_camera_keyframes = cameras.failed_frames;
        out.camera_failures = cameras.failures;
        // Warm start: the body dimensions of the last full solve (the quick stage does not fit them).
        const Reconstruction* previous = full_.ok ? &full_.reconstruction : nullptr;
        for (const ScenePlayer& player : scene.players)
        {
            ReconstructionPlayer p;
            p.id = player.id;
            p.body = BodyDimensions(player.stature > 0 ? player.stature : fitter_->getParams().stature_prior);
            BodyPose initial;
            if (previous)
                for (const ReconstructionPlayer& q : previous->players)
                    if (q.id == player.id && !q.frames.empty())
                    {
                        if (player.stature <= 0 || std::abs(q.body.stature() - player.stature) < 0.02)
                            p.body = q.body;
                    }
            for (const ScenePlayerKeyframe& marked : player.keyframes)
            {
                if (marked.frame != frame)
                    continue;
                ScenePlayerKeyframe kf = marked;
                const auto it = solved_.find({player.id, frame});
                if (it != solved_.end() && it->second.features.size() == FEATURE_COUNT)
                {
                    initial = it->second.pose;
                    const std::vector<cv::Vec3d>& x = it->second.features;
                    for (int f = 0; f < FEATURE_COUNT; ++f)
                    {
                        const int parent = depthHintParent(f);
                        if (parent < 0 || !kf.marked[f] || kf.depth_hints[f] != 0)
                            continue;
                        // The root the last solve took: the nearer one has the joint before its parent along the
                        // ray (the fitter's reading of a +1 hint).
                        const cv::Vec3d d = camera.rayDirection(kf.keypoints[f]);
                        kf.depth_hints[f] = (x[f] - x[parent]).dot(d) < 0 ? 1 : -1;
                    }
                }
                const PlayerKeyframeFit k = fitter_->fitKeyframe(kf, camera, p.body, initial);
                if (!k.ok)
                {
                    p.failed_keyframes.push_back(frame);
                    p.failures.push_back(k.failure);
                    continue;
                }
                ReconstructionPlayerFrame f;
                f.frame = frame;
                f.keyframe = true;
                f.joints = k.features;
                f.pose = k.pose;
                f.reprojection_px = k.reprojection_px;
                p.frames.push_back(f);
            }
            out.players.push_back(p);
        }
        for (const SceneBall& ball : scene.balls)
        {
            ReconstructionBall b;
            b.id = ball.id;
            for (const SceneBallKeyframe& kf : ball.keyframes)
            {
                if (kf.frame != frame)
                    continue;
                try
                {
                    ReconstructionBallFrame f;
                    f.frame = frame;
                    f.keyframe = true;
                    f.position = ballPosition(camera, kf.image, kf.has_ground, kf.ground);
                    b.frames.push_back(f);
                }
                catch (const cv::Exception& e)
                {
                    b.failed_keyframes.push_back(frame);
                    b.failures.push_back(e.err);
                }
            }
            out.balls.push_back(b);
        }
        r.ok = true;
        addFailures(r);
    }
    catch (const cv::Exception& e)
    {
        r.message = "no fit: " + e.err;
    }
    r.milliseconds = since(start);
    return r;
}

void LiveFit::remember(const Reconstruction& r, bool keyframes_only)
{
    for (const ReconstructionPlayer& p : r.players)
        for (const ReconstructionPlayerFrame& f : p.frames)
            if (f.keyframe || !keyframes_only)
                solved_[{p.id, f.frame}] = Solved{f.pose, f.joints};
}

const FitResult& LiveFit::update(const Scene& scene, int frame)
{
    std::vector<std::string> omitted;
    const std::string text = formatScene(scene, &omitted);
    current_text_ = text;
    if (mode_ == FULL_BACKGROUND)
    {
        std::lock_guard<std::mutex> lock(mutex_);
        if (finished_)
        {
            full_text_ = finished_->first;
            full_ = finished_->second;
            full_.warnings.insert(full_.warnings.begin(), omitted.begin(), omitted.end());
            full_.solves = ++solves_;
            finished_.reset();
            if (full_.ok)
                remember(full_.reconstruction, true);
        }
    }
    full_current_ = !full_text_.empty() && full_text_ == text;
    if (!full_current_ && (text != quick_text_ || frame != quick_frame_))
    {
        quick_ = solveQuick(text, frame);
        quick_.warnings.insert(quick_.warnings.begin(), omitted.begin(), omitted.end());
        quick_.solves = ++solves_;
        quick_ms_ = quick_.milliseconds;
        if (quick_.ok)
            remember(quick_.reconstruction, true);
        quick_text_ = text;
        quick_frame_ = frame;
    }
    if (!full_current_)
    {
        if (mode_ == FULL_SYNC)
            full(scene);
        else if (mode_ == FULL_BACKGROUND)
        {
            std::lock_guard<std::mutex> lock(mutex_);
            if (running_text_ != text && requested_ != text)
            {
                requested_ = text;  // only the latest scene matters: an older request is replaced
                wake_.notify_all();
            }
        }
    }
    quick_.pending = mode_ == FULL_BACKGROUND && !full_current_;
    return result();
}

const FitResult& LiveFit::full(const Scene& scene)
{
    std::vector<std::string> omitted;
    const std::string text = formatScene(scene, &omitted);
    if (full_text_ != text)
    {
        full_ = solveFull(text);
        full_.warnings.insert(full_.warnings.begin(), omitted.begin(), omitted.end());
        full_.solves = ++solves_;
        full_text_ = text;
        if (full_.ok)
            remember(full_.reconstruction, true);
    }
    full_current_ = current_text_.empty() || current_text_ == text;
    return full_;
}

void LiveFit::worker()
{
    std::unique_lock<std::mutex> lock(mutex_);
    while (true)
    {
        wake_.wait(lock, [this] { return stop_ || !requested_.empty(); });
        if (stop_)
            return;
        running_text_ = requested_;
        requested_.clear();
        running_ = true;
        const std::string text = running_text_;
        lock.unlock();
        FitResult r = solveFull(text);
        lock.lock();
        running_ = false;
        running_text_.clear();
        finished_.reset(new std::pair<std::string, FitResult>(text, std::move(r)));
    }
}

}  // namespace sportpose_annotate
