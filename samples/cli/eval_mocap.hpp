// This file is part of sportpose. `sportpose eval-mocap`: real motion capture filmed by a synthetic broadcast
// camera, marked as a user would, solved by the code of `sportpose fit`, scored against the capture.
#ifndef SPORTPOSE_CLI_EVAL_MOCAP_HPP
#define SPORTPOSE_CLI_EVAL_MOCAP_HPP

#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/sportpose/camera.hpp>
#include <opencv2/sportpose/reconstruction.hpp>

namespace sportpose_cli {

//! The options of `sportpose eval-mocap` that shape the synthetic scene.
struct EvalMocapSetup
{
    std::string clip;                 //!< the BVH file
    double unit = 0;                  //!< metres per BVH unit, 0: detected by bvhFeatureMap()
    double fps = 25;                  //!< the scene's frame rate (the clip is resampled to it)
    int first_frame = 0, last_frame = -1;  //!< --frames A B, in frames at `fps`; -1: to the end
    double camera_height = 12;        //!< metres above the floor
    double camera_distance = 40;      //!< metres, horizontal, from the floor rectangle's centre
    double azimuth_deg = 20;          //!< degrees about Z; 0: the camera on the -Y side looking along +Y
    double player_height_px = 250;    //!< the player's stature in pixels at the rectangle's centre
    cv::Size image_size = cv::Size(1920, 1080);
    double noise_px = 0;              //!< Gaussian sigma of the key-point marks, pixels per coordinate
    double corner_noise_px = 1;       //!< Gaussian sigma of the floor-corner marks
    double outlier_share = 0;         //!< share of the key-point marks clicked wrongly, [0, 1]
    double outlier_px = 30;           //!< how far a wrong click lies from its joint, pixels, in a random direction
    bool proposed = false;            //!< the key-points as a tool's proposals (the scene's "proposed"), not a user's
    int keyframe_step = 5;            //!< a player (and floor) key-frame every N frames
    int floor_step = 0;               //!< a floor key-frame every N frames; 0: every key-frame
    bool follow = false;              //!< the camera turns on its head to keep the player in the middle
    double zoom_pct = 0;              //!< the focal swings up by this much over 2 s and back over the next 2 s
    bool hints = false;               //!< depth hints and floor contacts as a user would mark them
    double hint_threshold = 0.03;     //!< metres: a hint only where the depth difference exceeds it
    bool same_depth = true;           //!< with `hints`, mark "same depth" where the difference does not exceed it
    double contact_height = 0.11;     //!< metres: an ankle below this touches the floor
    bool give_stature = false;        //!< write the true stature into the scene (a user who knows it)
    unsigned long long seed = 1;      //!< the noise's seed
};

//! The motion capture placed on the floor, and the synthetic scene a user would have marked on its film.
struct MocapScene
{
    std::vector<std::vector<cv::Vec3d> > truth;  //!< per scene frame, FEATURE_COUNT world points (metres)
    std::vector<int> keyframes;                  //!< player key-frames (scene frame numbers)
    std::vector<int> floor_keyframes;            //!< floor key-frames
    cv::sportpose::PinholeCamera camera;         //!< the true camera of the first frame (of every frame when static)
    std::vector<cv::sportpose::PinholeCamera> cameras;  //!< the true camera of every frame
    cv::Size2d rectangle;                        //!< the floor rectangle |c1c2| x |c1c4|, metres
    double stature = 0;                          //!< the capture's stature estimate from its legs, metres
    double standing_height = 0;                  //!< the capture's height standing upright (BodyDimensions::stature())
    double source_fps = 0;                       //!< the clip's own frame rate
    std::string skeleton;                        //!< recognised BVH skeleton
    nlohmann::json scene;                        //!< the scene file (doc/formats.md)
};

//! Reads the clip, places it, films it and marks it (eval_mocap_scene.cpp). Throws CliError / cv::Exception.
MocapScene synthesizeMocapScene(const EvalMocapSetup& setup);

//! Scores a reconstruction against the capture (eval_mocap_score.cpp): the fields of `--help` and diagnostics.
nlohmann::json scoreMocapReconstruction(const MocapScene& truth, const cv::sportpose::Reconstruction& recon);

}  // namespace sportpose_cli

#endif
