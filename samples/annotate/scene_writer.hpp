// This file is part of sportpose. The scene as JSON (doc/formats.md): what the annotator saves and what its live fit
// parses back (so the fit sees exactly what a saved file would give `sportpose fit`).
#ifndef SPORTPOSE_ANNOTATE_SCENE_WRITER_HPP
#define SPORTPOSE_ANNOTATE_SCENE_WRITER_HPP

#include <string>
#include <vector>

#include <opencv2/sportpose/scene.hpp>

namespace sportpose_annotate {

/** @brief The scene JSON (doc/formats.md) of a scene being marked.

What could not be read back is left out and said in @p omitted (one line each): a floor key-frame with fewer
than four corners, floor corners while the rectangle size is not known yet, a player key-frame with no marked
point, a player or ball with no key-frame. Depth hints on points that cannot carry one are dropped silently
(the editor never sets them).
@param scene the scene
@param omitted if not null, receives what was left out
*/
std::string formatScene(const cv::sportpose::Scene& scene, std::vector<std::string>* omitted = nullptr);

}  // namespace sportpose_annotate

#endif
