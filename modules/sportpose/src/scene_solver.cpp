// This file is part of sportpose, a module in the style of OpenCV contrib.
// A whole scene: cameras, then every player and every ball independently of one another.
#include "precomp.hpp"

#include "opencv2/sportpose/ball.hpp"
#include "opencv2/sportpose/errors.hpp"
#include "opencv2/sportpose/keyframe_cameras.hpp"
#include "opencv2/sportpose/keyframe_interpolator.hpp"
#include "opencv2/sportpose/scene_solver.hpp"

namespace cv {
namespace sportpose {

namespace {

// Failure reasons end up on one line of stderr: no line breaks inside.
String oneLine(String s)
{
    for (char& c : s)
        if (c == '\n' || c == '\r')
            c = ' ';
    return s;
}

/* The cameras a player's fit reads: with a camera model, every key-frame of the player gets the camera of its
own frame on the model (the fitter reads the nearest camera key-frame, which is then that frame's), and so does
every player key-frame with cameras tracked from the video. A scene without a model or tracking keeps the nearest
camera key-frame, as it always had. */
KeyframeCameras ownFrameCameras(const KeyframeCameras& cameras, const ScenePlayer& player)
{
    if (cameras.model < 0 && cameras.tracked.empty())
        return cameras;
    std::vector<int> frames;
    for (const ScenePlayerKeyframe& k : player.keyframes)
        frames.push_back(k.frame);
    return cameras.sampledAt(frames);
}

ReconstructionPlayer solvePlayer(const ScenePlayer& player, const KeyframeCameras& cameras,
                                 const PlayerFitter& fitter)
{
    ReconstructionPlayer out;
    out.id = player.id;
    try
    {
        const PlayerFit fit = fitter.fit(player, cameras);
        out.body = fit.body;
        for (const PlayerKeyframeFit& k : fit.keyframes)
        {
            if (!k.ok)
            {
                out.failed_keyframes.push_back(k.frame);
                out.failures.push_back(oneLine(k.failure));
                continue;
            }
            ReconstructionPlayerFrame f;
            f.frame = k.frame;
            f.keyframe = true;
            f.joints = k.features;
            f.pose = k.pose;
            f.reprojection_px = k.reprojection_px;
            for (const ScenePlayerKeyframe& marked : player.keyframes)
                if (marked.frame == k.frame && std::count(marked.contacts.begin(), marked.contacts.end(), 1) > 0)
                    f.contacts = marked.contacts;
            out.frames.push_back(f);
        }
        return out;
    }
    catch (const cv::Exception& e)
    {
        if (!isUnsolvableGeometry(e))
            throw;
        // Not fatal for the scene: the player is kept with every key-frame failed. The fit reports only the first
        // reason, so each key-frame is tried alone with the prior body to name its own.
        out = ReconstructionPlayer();
        out.id = player.id;
        out.body = BodyDimensions(player.stature > 0 ? player.stature : fitter.getParams().stature_prior);
        for (const ScenePlayerKeyframe& kf : player.keyframes)
        {
            String why;
            try
            {
                const PlayerKeyframeFit k = fitter.fitKeyframe(kf, cameras.nearest(kf.frame), out.body);
                why = k.ok ? String(e.err) : k.failure;
            }
            catch (const cv::Exception& inner)
            {
                why = inner.err;
            }
            out.failed_keyframes.push_back(kf.frame);
            out.failures.push_back(oneLine(why));
        }
        return out;
    }
}

ReconstructionBall solveBall(const SceneBall& ball, const KeyframeCameras& cameras)
{
    ReconstructionBall out;
    out.id = ball.id;
    for (const SceneBallKeyframe& kf : ball.keyframes)
    {
        try
        {
            ReconstructionBallFrame f;
            f.frame = kf.frame;
            f.keyframe = true;
            const bool own_frame = cameras.model >= 0 || !cameras.tracked.empty();
            f.position = ballPosition(own_frame ? cameras.at(kf.frame) : cameras.nearest(kf.frame), kf.image,
                                      kf.has_ground, kf.ground);
            out.frames.push_back(f);
        }
        catch (const cv::Exception& e)
        {
            if (!isUnsolvableGeometry(e))
                throw;
            out.failed_keyframes.push_back(kf.frame);
            out.failures.push_back(oneLine(e.err));
        }
    }
    return out;
}

// A reconstruction covers the scene's frame range only, one entry per frame of it in every list (doc/formats.md):
// the key-frames, which may lie outside the range and still shape the frames inside it, are interpolated over the
// range; failures are listed only for key-frames inside it.
void fillFrameRange(Reconstruction& r, const KeyframeInterpolator& interpolator, const KeyframeCameras& cameras)
{
    const auto outside = [&](int frame) { return frame < r.frame_range[0] || frame > r.frame_range[1]; };
    const auto dropFailures = [&](std::vector<int>& frames, std::vector<String>& why) {
        std::vector<int> kept_frames;
        std::vector<String> kept_why;
        for (size_t i = 0; i < frames.size(); ++i)
            if (!outside(frames[i]))
            {
                kept_frames.push_back(frames[i]);
                kept_why.push_back(i < why.size() ? why[i] : String());
            }
        frames.swap(kept_frames);
        why.swap(kept_why);
    };
    if (cameras.model < 0)
    {
        // A scene without a camera model: the key-frames interpolated as they always were.
        r.cameras = interpolator.interpolateCameras(r.cameras, r.frame_range);
        for (ReconstructionCamera& c : r.cameras)
        {
            c.source = cameras.sourceAt(c.frame);
            if (c.source == CAMERA_SOURCE_TRACKED)
                c.camera = cameras.at(c.frame);
        }
    }
    else
    {
        r.cameras.clear();
        for (int frame = r.frame_range[0]; frame <= r.frame_range[1]; ++frame)
        {
            ReconstructionCamera c;
            c.frame = frame;
            c.camera = cameras.at(frame);
            c.source = cameras.sourceAt(frame);
            c.keyframe = c.source == CAMERA_SOURCE_MARKED || c.source == CAMERA_SOURCE_GIVEN;
            r.cameras.push_back(c);
        }
    }
    // The tracking's residual at every tracked frame.
    for (ReconstructionCamera& c : r.cameras)
        for (const TrackedCamera& t : cameras.tracked)
            if (t.frame == c.frame)
                c.tracking_residual_px = t.residual_px;
    dropFailures(r.failed_camera_keyframes, r.camera_failures);
    for (ReconstructionPlayer& p : r.players)
    {
        p.frames = interpolator.interpolatePlayer(p.frames, p.body, r.frame_range);
        dropFailures(p.failed_keyframes, p.failures);
    }
    for (ReconstructionBall& b : r.balls)
    {
        b.frames = interpolator.interpolateBall(b.frames, r.frame_range);
        dropFailures(b.failed_keyframes, b.failures);
    }
}

}  // namespace

Reconstruction reconstructScene(const Scene& scene, const PlayerFitter::Params& params)
{
    return reconstructScene(scene, solveKeyframeCameras(scene), PlayerFitter::create(params));
}

Reconstruction reconstructScene(const Scene& scene, const Ptr<PlayerFitter>& fitter)
{
    return reconstructScene(scene, solveKeyframeCameras(scene), fitter);
}

Reconstruction reconstructScene(const Scene& scene, const KeyframeCameras& cameras, const PlayerFitter::Params& params)
{
    return reconstructScene(scene, cameras, PlayerFitter::create(params));
}

Reconstruction reconstructScene(const Scene& scene, const KeyframeCameras& cameras, const Ptr<PlayerFitter>& fitter)
{
    CV_Assert(!fitter.empty());
    CV_Assert(!cameras.cameras.empty());

    Reconstruction out;
    out.image_size = scene.image_size;
    out.fps = scene.fps;
    out.frame_range = scene.frame_range;
    if (scene.rectangle.width > 0 && scene.rectangle.height > 0)
        out.world_corners = cameras.worldCorners(scene.rectangle);
    for (const KeyframeCamera& k : cameras.cameras)
    {
        ReconstructionCamera c;
        c.frame = k.frame;
        c.keyframe = true;
        c.camera = k.camera;
        out.cameras.push_back(c);
    }
    out.failed_camera_keyframes = cameras.failed_frames;
    for (const String& why : cameras.failures)
        out.camera_failures.push_back(oneLine(why));

    size_t solved = 0;
    std::vector<String> reasons;
    for (const ScenePlayer& player : scene.players)
    {
        out.players.push_back(solvePlayer(player, ownFrameCameras(cameras, player), *fitter));
        solved += out.players.back().frames.size();
        if (out.players.back().frames.empty() && !out.players.back().failures.empty())
            reasons.push_back(format("player \"%s\", key-frame %d: %s", player.id.c_str(),
                                     out.players.back().failed_keyframes[0], out.players.back().failures[0].c_str()));
    }
    for (const SceneBall& ball : scene.balls)
    {
        out.balls.push_back(solveBall(ball, cameras));
        solved += out.balls.back().frames.size();
        if (out.balls.back().frames.empty() && !out.balls.back().failures.empty())
            reasons.push_back(format("ball \"%s\", key-frame %d: %s", ball.id.c_str(),
                                     out.balls.back().failed_keyframes[0], out.balls.back().failures[0].c_str()));
    }
    if (solved == 0)
    {
        String why;
        for (size_t i = 0; i < reasons.size(); ++i)
            why += (i ? "; " : "") + reasons[i];
        CV_Error(ERROR_UNSOLVABLE_GEOMETRY, "nothing in the scene could be solved" + (why.empty() ? String() : ": " + why));
    }
    KeyframeInterpolator::Params interpolation;
    interpolation.mode = scene.interpolation == Scene::INTERPOLATION_SMOOTH ? KeyframeInterpolator::INTERPOLATION_SMOOTH
                                                                           : KeyframeInterpolator::INTERPOLATION_LINEAR;
    // Foot locking belongs to the scene's "smooth" choice: the "linear" default stays the paper's method.
    interpolation.foot_locking = scene.interpolation == Scene::INTERPOLATION_SMOOTH;
    fillFrameRange(out, *KeyframeInterpolator::create(interpolation), cameras);
    return out;
}

}  // namespace sportpose
}  // namespace cv
