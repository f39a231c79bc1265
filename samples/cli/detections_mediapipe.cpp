// This file is part of sportpose. MediaPipe Pose landmarks in (see detections.hpp).
#include <algorithm>
#include <cmath>

#include "detection_files.hpp"

namespace sportpose_cli {

namespace {

// The index among MediaPipe Pose's 33 landmarks of each DetectorPoints name (the Pose Landmarker's model card:
// 0 nose, 2 left eye, 5 right eye, 7 left ear, 8 right ear, 11-16 shoulders, elbows, wrists, 23-28 hips, knees,
// ankles); MediaPipe has no mid-hip.
const int kPose33[DetectorPoints::COUNT] = {0, 2, 5, 7, 8, 11, 12, 13, 14, 15, 16, 23, 24, 25, 26, 27, 28, -1};

// One pose of 33 normalised landmarks, in pixels: x and y are fractions of the image's width and height measured
// from its top-left corner, so the centre of the top-left pixel (OpenCV's origin) is at (0.5 / W, 0.5 / H).
DetectorPoints pose(const JsonField& landmarks, cv::Size size)
{
    if (landmarks.arraySize() != 33)
        landmarks.fail("must hold the 33 landmarks of MediaPipe Pose, got " + std::to_string(landmarks.arraySize()));
    DetectorPoints points;
    for (int j = 0; j < DetectorPoints::COUNT; ++j)
    {
        if (kPose33[j] < 0)
            continue;
        const JsonField l = landmarks.at(kPose33[j]);
        l.object();
        points.p[j] = cv::Point2d(l["x"].number() * size.width - 0.5, l["y"].number() * size.height - 0.5);
        double score = 1;  // a model without visibility and presence scores says nothing against the point
        for (const char* s : {"visibility", "presence"})
            if (l[s].exists())
                score = std::min(score, l[s].number());
        points.score[j] = score;
    }
    return points;
}

long long frameOf(const JsonField& f, const std::string& path, const FrameNumbering& numbering)
{
    if (f["frame"].exists())
        return offsetFrame(f["frame"], f["frame"].integer(0, 1e12), numbering);
    if (f["timestamp_ms"].exists())
    {
        const double ms = f["timestamp_ms"].number();
        if (ms < 0)
            f["timestamp_ms"].fail("must be >= 0");
        return offsetFrame(f["timestamp_ms"], std::llround(ms * numbering.fps / 1000.0), numbering);
    }
    const long long named = frameNumberOfName(path);
    if (named < 0)
        f.fail("no \"frame\" or \"timestamp_ms\", and the file name does not end in a frame number");
    return offsetFrame(f, named, numbering);
}

void readFrame(const JsonField& f, const std::string& path, const FrameNumbering& numbering, double min_score,
               cv::Size size, std::vector<Detection>& out)
{
    f.object();
    const long long frame = frameOf(f, path, numbering);
    std::vector<JsonField> poses;
    const JsonField many = f["pose_landmarks"], one = f["landmarks"];
    if (many.exists())
    {
        // A list of poses; a single pose written without the outer list is taken too.
        if (many.arraySize() > 0 && many.at(0).isObject())
            poses.push_back(many);
        else
            for (size_t i = 0, n = many.arraySize(); i < n; ++i)
                poses.push_back(many.at(i));
    }
    else if (one.exists())
        poses.push_back(one);
    else
        f.fail("has neither \"pose_landmarks\" (a list of poses) nor \"landmarks\" (one pose)");
    for (const JsonField& p : poses)
    {
        Detection d;
        d.frame = frame;
        d.where = path + ": " + p.path();
        mapToFeatures(pose(p, size), min_score, size, d);
        out.push_back(d);
    }
}

}  // namespace

std::vector<Detection> readMediaPipeDetections(const std::string& path, const FrameNumbering& numbering,
                                               double min_score, cv::Size image_size)
{
    const nlohmann::json root = readJsonFile(path);
    const JsonField top(&root, "", path);
    std::vector<Detection> out;
    JsonField frames = top;
    if (top.isObject() && top["frames"].exists())
        frames = top["frames"];
    else if (top.isObject())
    {
        readFrame(top, path, numbering, min_score, image_size, out);
        return out;
    }
    for (size_t i = 0, n = frames.arraySize(); i < n; ++i)
        readFrame(frames.at(i), path, numbering, min_score, image_size, out);
    return out;
}

}  // namespace sportpose_cli
