// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "precomp.hpp"

#include <map>

#include "opencv2/sportpose/keyframe_cameras.hpp"

namespace cv {
namespace sportpose {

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

KeyframeCameras solveKeyframeCameras(const Scene& scene)
{
    KeyframeCameras out;
    out.fps = scene.fps;
    std::map<int, KeyframeCamera> by_frame;
    if (!scene.floor_keyframes.empty())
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
                // Name the frames instead of the view indices.
                std::string message = e.err;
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
                CV_Error(e.code, "floor: " + message);  // keeps the code: bad input or unsolvable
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
