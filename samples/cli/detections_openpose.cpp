// This file is part of sportpose. OpenPose BODY_25 key-points in (see detections.hpp).
#include "detection_files.hpp"

namespace sportpose_cli {

namespace {

// BODY_25's index of each DetectorPoints name (OpenPose doc/02_output.md, "Pose Output Format (BODY_25)").
const int kBody25[DetectorPoints::COUNT] = {
    0,           // nose
    16, 15,      // l_eye, r_eye
    18, 17,      // l_ear, r_ear
    5, 2,        // l_shoulder, r_shoulder
    6, 3,        // l_elbow, r_elbow
    7, 4,        // l_wrist, r_wrist
    12, 9,       // l_hip, r_hip
    13, 10,      // l_knee, r_knee
    14, 11,      // l_ankle, r_ankle
    8            // MidHip
};

// OpenPose's person_id: [-1] (or -1) without tracking, else the track.
std::string personId(const JsonField& id)
{
    if (!id.exists() || (id.isArray() && id.arraySize() == 0))
        return "";
    const std::string text = idText(id.isArray() ? id.at(0) : id);
    return text == "-1" ? "" : text;
}

}  // namespace

std::vector<Detection> readOpenPoseDetections(const std::string& path, const FrameNumbering& numbering,
                                              double min_score, cv::Size image_size)
{
    const nlohmann::json root = readJsonFile(path);
    const JsonField top(&root, "", path);
    top.object();
    const long long named_frame = frameNumberOfName(path);
    if (named_frame < 0)
        top.fail("the file name does not end in a frame number (OpenPose writes <name>_<frame>_keypoints.json)");
    const long long frame = offsetFrame(top, named_frame, numbering);
    const JsonField people = top["people"];
    std::vector<Detection> out;
    for (size_t i = 0, n = people.arraySize(); i < n; ++i)
    {
        const JsonField person = people.at(i);
        person.object();
        const JsonField k = person["pose_keypoints_2d"];
        if (k.arraySize() == 54)
            k.fail("holds 54 numbers, the 18 points of OpenPose's COCO model; BODY_25 (75 numbers) is read");
        const std::vector<double> v = k.numbers(75, "25 key-points: x, y, confidence");
        DetectorPoints points;
        for (int j = 0; j < DetectorPoints::COUNT; ++j)
        {
            const int b = kBody25[j];
            points.p[j] = cv::Point2d(v[3 * b], v[3 * b + 1]);
            points.score[j] = v[3 * b + 2];  // OpenPose writes 0, 0, 0 for a point it did not find
        }
        Detection d;
        d.frame = frame;
        d.track = personId(person["person_id"]);
        d.where = path + ": people[" + std::to_string(i) + "]";
        mapToFeatures(points, min_score, image_size, d);
        out.push_back(d);
    }
    return out;
}

}  // namespace sportpose_cli
