// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: the fit's stages whose key-frames are independent, run on OpenCV's threads.
#ifndef OPENCV_SPORTPOSE_FIT_KEYFRAME_PARALLEL_HPP
#define OPENCV_SPORTPOSE_FIT_KEYFRAME_PARALLEL_HPP

#include "precomp.hpp"

#include <functional>

namespace cv {
namespace sportpose {
namespace detail {

/** body(k) for every key-frame k < n, on OpenCV's threads (cv::parallel_for_, as many as cv::getNumThreads()), for a
stage whose key-frames are independent: body(k) reads what no other key-frame's call writes, and writes key-frame k's
results alone. The results are therefore the same for any number of threads. An exception thrown for a key-frame is
rethrown after the loop, the lowest key-frame's, as the same loop run in order would have thrown it. */
void forEachKeyframe(size_t n, const std::function<void(size_t)>& body);

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
