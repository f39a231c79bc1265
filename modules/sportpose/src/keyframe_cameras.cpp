// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "precomp.hpp"
#include "floor_feature_calibration.hpp"

#include <map>

#include "opencv2/sportpose/keyframe_cameras.hpp"

namespace cv {
namespace sportpose {

String cameraSourceName(int source)
{
    switch (source)
    {
    case CAMERA_SOURCE_MARKED: return "marked";
    case CAMERA_SOURCE_GIVEN: return "given";
    case CAMERA_SOURCE_INTERPOLATED: return "interpolated";
    case CAMERA_SOURCE_TRACKED: return "tracked";
    case CAMERA_SOURCE_HELD: return "held";
    default: CV_Error_(Error::StsOutOfRange, ("%d is not a CameraSource", source));
    }
}

namespace {

// Between two key-frames on a camera model: the centre linear (one and the same for "ptz"), the rotation SLERP,
// the focal in log scale (a zoom changes it by equal factors in equal times), the principal point linear.
PinholeCamera interpolateOnModel(const PinholeCamera& a, const PinholeCamera& b, double t)
{
    PinholeCamera c = interpolateCamera(a, b, t);
    c.fx = std::exp((1 - t) * std::log(a.fx) + t * std::log(b.fx));
    c.fy = std::exp((1 - t) * std::log(a.fy) + t * std::log(b.fy));
    return c;
}

const TrackedCamera* trackedAt(const std::vector<TrackedCamera>& tracked, int frame)
{
    const auto it = std::lower_bound(tracked.begin(), tracked.end(), frame,
                                     [](const TrackedCamera& k, int f) { return k.frame < f; });
    return it != tracked.end() && it->frame == frame ? &*it : nullptr;
}

}  // namespace

PinholeCamera KeyframeCameras::at(int frame) const
{
    CV_Assert(!cameras.empty());
    const auto after = std::lower_bound(cameras.begin(), cameras.end(), frame,
                                        [](const KeyframeCamera& k, int f) { return k.frame < f; });
    if (after != cameras.end() && after->frame == frame)
        return after->camera;
    if (const TrackedCamera* t = trackedAt(tracked, frame))
        return t->camera;
    if (after == cameras.begin())
        return after->camera;
    if (after == cameras.end())
        return cameras.back().camera;
    const KeyframeCamera& before = *(after - 1);
    const double t = double(frame - before.frame) / (after->frame - before.frame);
    return model < 0 ? interpolateCamera(before.camera, after->camera, t)
                     : interpolateOnModel(before.camera, after->camera, t);
}

int KeyframeCameras::sourceAt(int frame) const
{
    CV_Assert(!cameras.empty());
    const auto after = std::lower_bound(cameras.begin(), cameras.end(), frame,
                                        [](const KeyframeCamera& k, int f) { return k.frame < f; });
    if (after != cameras.end() && after->frame == frame)
        return after->from_floor ? CAMERA_SOURCE_MARKED : CAMERA_SOURCE_GIVEN;
    if (trackedAt(tracked, frame))
        return CAMERA_SOURCE_TRACKED;
    if (after == cameras.begin() || after == cameras.end())
        return CAMERA_SOURCE_HELD;
    return CAMERA_SOURCE_INTERPOLATED;
}

KeyframeCameras KeyframeCameras::sampledAt(const std::vector<int>& frames) const
{
    KeyframeCameras out = *this;
    std::map<int, KeyframeCamera> by_frame;
    for (const KeyframeCamera& k : cameras)
        by_frame[k.frame] = k;
    for (int f : frames)
        if (!by_frame.count(f))
        {
            KeyframeCamera k;
            k.frame = f;
            k.camera = at(f);
            by_frame[f] = k;
        }
    out.cameras.clear();
    for (const auto& kv : by_frame)
        out.cameras.push_back(kv.second);
    return out;
}

const PinholeCamera& KeyframeCameras::nearest(int frame) const
{
    CV_Assert(!cameras.empty());
    const auto after = std::lower_bound(cameras.begin(), cameras.end(), frame,
                                        [](const KeyframeCamera& k, int f) { return k.frame < f; });
    if (after == cameras.begin())
        return after->camera;
    if (after == cameras.end())
        return cameras.back().camera;
    const auto before = after - 1;
    return (frame - before->frame <= after->frame - frame) ? before->camera : after->camera;
}

std::vector<Vec3d> KeyframeCameras::worldCorners(const Size2d& rectangle) const
{
    std::vector<Vec3d> corners;
    for (const Point2d& p : rectangleFloorPoints(rectangle))
        corners.push_back(Vec3d(p.x, floor_y_sign * p.y, 0.0));
    return corners;
}

namespace {

// The calibrator names views by their index: name the frames instead.
std::string namingFrames(std::string message, const std::vector<int>& frames)
{
    for (size_t v = 0; v < frames.size(); ++v)
    {
        const std::string view = format("view %d", (int)v);
        const std::string frame = format("floor key-frame %d", frames[v]);
        for (size_t at = message.find(view); at != std::string::npos; at = message.find(view, at))
        {
            const size_t end = at + view.size();
            if (end < message.size() && std::isdigit((unsigned char)message[end]))
            {
                at = end;
                continue;
            }
            message.replace(at, view.size(), frame);
            at += frame.size();
        }
    }
    return message;
}

// Marks in square pixels: image v divided by the pixel aspect (width over height of a pixel).
FloorFeatures squarePixels(FloorFeatures f, double aspect)
{
    for (FloorPointFeature& p : f.points)
        p.image.y /= aspect;
    for (FloorLineFeature& l : f.lines)
        for (Point2d& p : l.image)
            p.y /= aspect;
    for (FloorCircleFeature& c : f.circles)
        for (Point2d& p : c.image)
            p.y /= aspect;
    return f;
}

// A camera of square pixels back in the image's pixels.
PinholeCamera imagePixels(PinholeCamera c, double aspect)
{
    c.fy = c.fx * aspect;
    c.cy *= aspect;
    return c;
}

/* The floor key-frames on the scene's camera model: each alone, then together on the model; a key-frame that
contradicts the shared centre is named and left out. Appends to `by_frame`, `out.failed_frames` and
`out.failures`. */
void solveOnModel(const Scene& scene, KeyframeCameras& out, std::map<int, KeyframeCamera>& by_frame)
{
    const double aspect = scene.pixel_aspect;
    FloorCalibrator::Params params;
    params.image_size = scene.image_size;
    params.use_principal_point = true;
    const Point2d pp = scene.has_principal_point
                           ? scene.principal_point
                           : Point2d((scene.image_size.width - 1) * 0.5, (scene.image_size.height - 1) * 0.5);
    params.principal_point = Point2d(pp.x, pp.y / aspect);
    if (scene.has_principal_point)
        params.principal_point_sigma = 0;  // given: held
    params.focal = scene.focal;
    params.per_view_focal = scene.intrinsics == Scene::INTRINSICS_PER_KEYFRAME;
    // The field templates' floor coordinates turn counter-clockwise seen from above; a rectangle's either way.
    params.floor_y_sign = scene.floor_template.empty() ? 0 : 1;
    const Ptr<FloorCalibrator> calibrator = FloorCalibrator::create(params);

    // Each view alone, once: the starts of every joint refinement below and the measure of a view that does not
    // fit the shared centre.
    std::vector<FloorFeatures> views;
    std::vector<int> frames;
    std::vector<FloorCalibration> alone;
    std::vector<bool> observed;
    for (const SceneFloorKeyframe& k : scene.floor_keyframes)
    {
        const FloorFeatures f = squarePixels(k.allFeatures(scene.rectangle), aspect);
        try
        {
            alone.push_back(calibrator->calibrateFeatures(f));
            observed.push_back(true);
            views.push_back(f);
            frames.push_back(k.frame);
        }
        catch (const cv::Exception& e)
        {
            // With one focal for the clip, a view that cannot observe it alone may still be placed with the others.
            if (isUnsolvableGeometry(e) && scene.intrinsics == Scene::INTRINSICS_FIXED && scene.focal == 0 &&
                e.err.find("focal") != std::string::npos)
            {
                alone.emplace_back();
                observed.push_back(false);
                views.push_back(f);
                frames.push_back(k.frame);
                continue;
            }
            out.failed_frames.push_back(k.frame);
            out.failures.push_back(format("floor key-frame %d: %s", k.frame, e.err.c_str()));
        }
    }
    std::vector<FloorCalibration> calibrations;
    while (!views.empty())
    {
        try
        {
            calibrations = detail::calibrateFeatureViewsFrom(views, alone, observed, scene.camera_model, params,
                                                             params.principal_point);
        }
        catch (const cv::Exception& e)
        {
            CV_Error(e.code, "floor: " + namingFrames(e.err, frames));  // keeps the code: bad input or unsolvable
        }
        if (scene.camera_model == CAMERA_MODEL_FREE)
            break;
        // The key-frame that fits the shared centre worst, if it does not fit it at all.
        int worst = -1;
        double worst_ratio = 3;
        for (size_t v = 0; v < views.size() && views.size() > 2; ++v)
        {
            const double ratio = calibrations[v].rms_px / std::max(alone[v].rms_px, 1e-9);
            if (calibrations[v].rms_px > 2.0 && observed[v] && ratio > worst_ratio)
            {
                worst = (int)v;
                worst_ratio = ratio;
            }
        }
        if (worst < 0)
            break;
        out.failed_frames.push_back(frames[worst]);
        out.failures.push_back(format("floor key-frame %d: contradicts the clip's fixed camera centre (%.1f px under "
                                      "camera.model \"%s\", %.1f px alone): the camera moved (camera.model "
                                      "\"free\"), or a mark is wrong",
                                      frames[worst], calibrations[worst].rms_px,
                                      scene.camera_model == CAMERA_MODEL_PTZ ? "ptz" : "static", alone[worst].rms_px));
        views.erase(views.begin() + worst);
        frames.erase(frames.begin() + worst);
        alone.erase(alone.begin() + worst);
        observed.erase(observed.begin() + worst);
        calibrations.clear();
    }
    for (size_t i = 0; i < calibrations.size(); ++i)
    {
        KeyframeCamera k;
        k.frame = frames[i];
        k.camera = imagePixels(calibrations[i].camera, aspect);
        k.from_floor = true;
        k.calibration = calibrations[i];
        k.calibration.camera = k.camera;
        by_frame[k.frame] = k;
    }
    if (!calibrations.empty())
        out.floor_y_sign = calibrations[0].floor_y_sign;
}

}  // namespace

KeyframeCameras solveKeyframeCameras(const Scene& scene)
{
    KeyframeCameras out;
    out.fps = scene.fps;
    const int model = sceneCameraModel(scene);
    out.model = model >= 0 ? model : -1;
    std::map<int, KeyframeCamera> by_frame;
    bool features = scene.pixel_aspect != 1.0;
    for (const SceneFloorKeyframe& k : scene.floor_keyframes)
        features = features || k.corners.empty() || k.features.markCount() > 0;
    if (!scene.floor_keyframes.empty() && (model >= 0 || features))
    {
        // Marks other than corners (or non-square pixels) without a model: each key-frame its own camera.
        Scene on_model = scene;
        on_model.camera_model = model >= 0 ? model : CAMERA_MODEL_FREE;
        solveOnModel(on_model, out, by_frame);
    }
    else if (!scene.floor_keyframes.empty())
    {
        FloorCalibrator::Params params;
        params.image_size = scene.image_size;
        params.use_principal_point = scene.has_principal_point;
        params.principal_point = scene.principal_point;
        params.focal = scene.focal;
        params.per_view_focal = scene.intrinsics == Scene::INTRINSICS_PER_KEYFRAME;
        const Ptr<FloorCalibrator> calibrator = FloorCalibrator::create(params);
        const std::vector<Point2d> floor = rectangleFloorPoints(scene.rectangle);
        std::vector<FloorCalibration> calibrations;
        std::vector<int> frames;
        if (params.per_view_focal || scene.floor_keyframes.size() == 1)
        {
            // Independent views: a key-frame that fails is named and the others stand.
            for (const SceneFloorKeyframe& k : scene.floor_keyframes)
            {
                try
                {
                    calibrations.push_back(calibrator->calibrate(k.corners, scene.rectangle));
                    frames.push_back(k.frame);
                }
                catch (const cv::Exception& e)
                {
                    out.failed_frames.push_back(k.frame);
                    out.failures.push_back(format("floor key-frame %d: %s", k.frame, e.err.c_str()));
                }
            }
        }
        else
        {
            // One focal for the clip: the views are solved together, so one bad view spoils them all and the
            // error names it.
            std::vector<std::vector<Point2d>> image, floors;
            for (const SceneFloorKeyframe& k : scene.floor_keyframes)
            {
                image.push_back(k.corners);
                floors.push_back(floor);
                frames.push_back(k.frame);
            }
            try
            {
                calibrations = calibrator->calibrateViews(image, floors);
            }
            catch (const cv::Exception& e)
            {
                CV_Error(e.code, "floor: " + namingFrames(e.err, frames));  // keeps the code: bad input or unsolvable
            }
        }
        for (size_t i = 0; i < calibrations.size(); ++i)
        {
            if (i > 0 && calibrations[i].floor_y_sign != calibrations[0].floor_y_sign)
                CV_Error_(Error::StsBadArg, ("floor key-frame %d: the corners turn the other way round than in key-frame "
                                             "%d; mark them in the same order in every key-frame",
                                             frames[i], frames[0]));
            KeyframeCamera k;
            k.frame = frames[i];
            k.camera = calibrations[i].camera;
            k.from_floor = true;
            k.calibration = calibrations[i];
            by_frame[k.frame] = k;
        }
        if (!calibrations.empty())
            out.floor_y_sign = calibrations[0].floor_y_sign;
    }
    for (const SceneCameraKeyframe& given : scene.camera_keyframes)
    {
        KeyframeCamera k;
        k.frame = given.frame;
        k.camera = given.camera;
        by_frame[k.frame] = k;
    }
    if (by_frame.empty())
    {
        std::string why;
        for (const String& f : out.failures)
            why += (why.empty() ? "" : "; ") + f;
        CV_Error(ERROR_UNSOLVABLE_GEOMETRY, "no camera could be solved: " + why);
    }
    for (const auto& kv : by_frame)
        out.cameras.push_back(kv.second);
    return out;
}

}  // namespace sportpose
}  // namespace cv
