// This file is part of sportpose, a module in the style of OpenCV contrib.
#ifndef OPENCV_SPORTPOSE_ERRORS_HPP
#define OPENCV_SPORTPOSE_ERRORS_HPP

#include <opencv2/core.hpp>

namespace cv {
namespace sportpose {

//! @addtogroup sportpose
//! @{

/** @brief The cv::Exception code thrown when well-formed input describes geometry that cannot be solved.

Collinear or repeated floor corners, a view in which the focal length cannot be observed, a player without a
trunk: the input parses and every number is finite, but no unique answer exists. Every other cv::Exception the
module throws (cv::Error::StsBadArg, StsBadSize, StsOutOfRange, StsAssert, ...) means the input itself is
malformed. The command-line tools map the first to exit code 3 and the rest to exit code 2.
*/
enum
{
    ERROR_UNSOLVABLE_GEOMETRY = cv::Error::StsNoConv
};

//! @brief True when @p e reports unsolvable geometry rather than malformed input.
inline bool isUnsolvableGeometry(const cv::Exception& e)
{
    return e.code == ERROR_UNSOLVABLE_GEOMETRY;
}

//! @}

}  // namespace sportpose
}  // namespace cv

#endif
