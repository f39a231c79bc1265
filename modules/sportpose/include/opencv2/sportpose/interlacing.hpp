// This file is part of sportpose, a module in the style of OpenCV contrib.
#ifndef OPENCV_SPORTPOSE_INTERLACING_HPP
#define OPENCV_SPORTPOSE_INTERLACING_HPP

#include <opencv2/core.hpp>

namespace cv {
namespace sportpose {

//! @addtogroup sportpose
//! @{

/** @brief Whether @p frame looks like the two fields of an interlaced frame taken at two instants: its neighbouring
rows are, over the whole frame, less alike than rows two apart (the same field's). A progressive frame, or an
interlaced one of a still picture, is not. cv::VideoCapture does not say whether a stream is interlaced (legacy TV
footage usually is), so this reads it from the pixels.
@param frame 8-bit, one or three channels, at least 3 rows */
CV_EXPORTS_W bool looksInterlaced(InputArray frame);

/** @brief The top field of @p frame (rows 0, 2, 4, ...) at the frame's size: those rows kept where they are and each
row between them the mean of its neighbours (the last row, when it has one neighbour, a copy of it). So a point
of the picture stays at its pixel coordinates, and what was seen at one instant is all the frame shows.
@param frame 8-bit, one or three channels
@param out the deinterlaced frame, same size and type */
CV_EXPORTS_W void keepTopField(InputArray frame, OutputArray out);

//! @}

}  // namespace sportpose
}  // namespace cv

#endif
