// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: the scene file as a JSON tree, whichever syntax it was written in.
#ifndef OPENCV_SPORTPOSE_SCENE_TREE_HPP
#define OPENCV_SPORTPOSE_SCENE_TREE_HPP

#include <string>

#include <nlohmann/json.hpp>

namespace cv {
namespace sportpose {
namespace detail {

/** Parses JSON (nlohmann) or YAML (libyaml's events) into one tree, so that a single
validator serves both syntaxes. Throws cv::Exception (StsParseError) naming `name` on a syntax error. */
nlohmann::json parseSceneTree(const std::string& text, bool yaml, const std::string& name);

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
