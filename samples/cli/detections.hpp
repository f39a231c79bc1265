// This file is part of sportpose. 2D key-points of a person detector (COCO-17, OpenPose BODY_25, MediaPipe
// Pose), read from the files those tools write and mapped to the 14 posing features.
#ifndef SPORTPOSE_CLI_DETECTIONS_HPP
#define SPORTPOSE_CLI_DETECTIONS_HPP

#include <array>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/sportpose/body_model.hpp>

namespace sportpose_cli {

//! One person found on one frame, in the 14 posing features.
struct Detection
{
    long long frame = 0;
    std::string track;  //!< the detector's track id ("" when it gives none)
    std::array<cv::Point2d, cv::sportpose::FEATURE_COUNT> points;
    std::array<bool, cv::sportpose::FEATURE_COUNT> found{};  //!< detected with a score >= the threshold
    std::string where;  //!< the file and field it came from, for messages
    int foundCount() const;
};

/** What a detector names, before the mapping: the face points and the twelve limb joints, each with its score
(< 0: not given). */
struct DetectorPoints
{
    enum Name
    {
        NOSE = 0, L_EYE, R_EYE, L_EAR, R_EAR,
        L_SHOULDER, R_SHOULDER, L_ELBOW, R_ELBOW, L_WRIST, R_WRIST,
        L_HIP, R_HIP, L_KNEE, R_KNEE, L_ANKLE, R_ANKLE,
        MID_HIP,  //!< OpenPose's MidHip
        COUNT
    };
    std::array<cv::Point2d, COUNT> p;
    std::array<double, COUNT> score;
    DetectorPoints() { score.fill(-1); }
};

/** The 14 posing features of a detector's points (doc/formats.md, "Detector key-points"): the limb joints as
they are; `pelvis` the detector's mid-hip, else the midpoint of the hips; `head` the midpoint of the ears, else
the one ear seen, else the midpoint of the eyes, else the nose. A point is found when every detector point it is
made of has a score >= @p min_score and lies in the image (within half a pixel of its border). */
void mapToFeatures(const DetectorPoints& in, double min_score, cv::Size image_size, Detection& out);

//! How the frame numbers of the files are read.
struct FrameNumbering
{
    long long offset = 0;  //!< added to every frame number read
    double fps = 25;       //!< the scene's, for MediaPipe's `timestamp_ms`
};

/** COCO-17 key-points: a results list (`[{"image_id", "category_id", "keypoints": [51 numbers], "score",
"track_id"}]`, as MMPose, Detectron2 and OpenPifPaf write it) whose `image_id` is the frame number or a file
name ending in it, or a COCO file `{"images": [{"id", "file_name"}], "annotations": [...]}` whose file names end
in the frame number. Throws CliError naming the file and the field on anything else. */
std::vector<Detection> readCocoDetections(const std::string& path, const FrameNumbering& numbering,
                                          double min_score, cv::Size image_size);

/** OpenPose BODY_25 (`--write_json`): one file per frame, `{"people": [{"person_id", "pose_keypoints_2d": [75
numbers]}]}`, the frame number at the end of the file name (`<name>_000000000012_keypoints.json`). */
std::vector<Detection> readOpenPoseDetections(const std::string& path, const FrameNumbering& numbering,
                                              double min_score, cv::Size image_size);

/** MediaPipe Pose's 33 landmarks, normalised to the image (x * width, y * height): a frame object
`{"frame" | "timestamp_ms", "pose_landmarks": [[33 x {"x", "y", "z", "visibility", "presence"}], ...]}` (the
Tasks API's PoseLandmarkerResult; `"landmarks": [33]` for one pose, as the older Solutions API gives it), a list
of them, or `{"frames": [...]}`; without `frame` or `timestamp_ms` the frame number is the file name's. */
std::vector<Detection> readMediaPipeDetections(const std::string& path, const FrameNumbering& numbering,
                                               double min_score, cv::Size image_size);

}  // namespace sportpose_cli

#endif
