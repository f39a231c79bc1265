// This file is part of sportpose. Drawing of the frame view: the video frame, the marks, the live fit
// (skeleton, reprojection residual per point, height-check poles), the prompt and the messages.
#ifndef SPORTPOSE_ANNOTATE_FRAME_VIEW_HPP
#define SPORTPOSE_ANNOTATE_FRAME_VIEW_HPP

#include <string>

#include <opencv2/core.hpp>

#include "editor.hpp"
#include "live_fit.hpp"

namespace sportpose_annotate {

//! The bones drawn between posing features (pairs of PosingFeature values), shared with the orbit view.
const std::vector<std::pair<int, int>>& skeletonBones();
//! A distinct colour (BGR) for the i-th track.
cv::Scalar trackColour(int i);

/** @brief The frame view: @p frame with the marks of the current frame, the live fit and the text lines.
@param frame the video frame (BGR), not changed
@param editor the editor (frame, mode, selection, prompt, status)
@param fit the live fit
@param message an extra message (a frame that could not be decoded, a save that failed), shown in red
*/
cv::Mat drawFrameView(const cv::Mat& frame, const Editor& editor, const FitResult& fit,
                      const std::string& message = std::string());

}  // namespace sportpose_annotate

#endif
