// This file is part of sportpose. A synthetic scene as a user would have marked it (floor rectangle, one
// walking player at N key-frames, a ball): what the tests and the live-fit measurement (--measure-fit) use.
#ifndef SPORTPOSE_ANNOTATE_SYNTHETIC_SCENE_HPP
#define SPORTPOSE_ANNOTATE_SYNTHETIC_SCENE_HPP

#include <opencv2/sportpose/camera.hpp>
#include <opencv2/sportpose/scene.hpp>

namespace sportpose_annotate {

//! The camera of syntheticScene(): 1280x720, looking down at a 20 m x 10 m rectangle from 9 m up.
cv::sportpose::PinholeCamera syntheticCamera();

/** @brief A scene of @p keyframes player key-frames (every 5th frame) of one 1.80 m player walking across a
20 x 10 m floor rectangle marked at frame 0, filmed by syntheticCamera(); all 14 key-points marked (rounded
to 0.1 px), both ankles in contact with the floor, and one ball. */
cv::sportpose::Scene syntheticScene(int keyframes);

}  // namespace sportpose_annotate

#endif
