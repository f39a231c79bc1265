// This file is part of sportpose, a module in the style of OpenCV contrib.
// Writing an output file so that a reader never sees half of it (README.md: outputs are never half-written).
#ifndef OPENCV_SPORTPOSE_ATOMIC_FILE_HPP
#define OPENCV_SPORTPOSE_ATOMIC_FILE_HPP

#include <opencv2/core.hpp>

namespace cv {
namespace sportpose {
namespace detail {

/** Writes @p text to a temporary file beside @p path and renames it into place: the target is either the old file
or the whole new one. Throws cv::Exception (StsError) naming @p path when the folder cannot be written. */
void writeFileAtomically(const String& path, const String& text);

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
