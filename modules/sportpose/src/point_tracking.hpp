// This file is part of sportpose, a module in the style of OpenCV contrib.
// What propagateKeypoints() and propagateSkeleton() share: their checked inputs and one step of the
// pyramidal Lucas–Kanade tracker with its forward–backward check.
#ifndef OPENCV_SPORTPOSE_POINT_TRACKING_HPP
#define OPENCV_SPORTPOSE_POINT_TRACKING_HPP

#include <vector>

#include <opencv2/core.hpp>

#include "opencv2/sportpose/keypoint_propagation.hpp"

namespace cv {
namespace sportpose {
namespace detail {

//! The checked inputs of both functions: the frames and the points on the first.
struct PropagationInputs
{
    std::vector<Mat> frames;
    std::vector<Point2f> points;
};

//! Checks @p params, the frames (two or more, 8-bit, 1 or 3 channels, one size) and the points; @p who names the
//! function in errors.
PropagationInputs checkedPropagationInputs(InputArrayOfArrays frames, InputArray points,
                                           const KeypointPropagationParams& params, const char* who);

//! A frame in grey (a BGR frame converted, a grey one as it is): what the tracker and the limb search read.
Mat greyFrame(const Mat& frame);

//! One frame as the tracker wants it: grey, its pyramid built once for both directions.
std::vector<Mat> trackerPyramid(const Mat& frame, const KeypointPropagationParams& params);

bool insideImage(const Point2f& q, const Size& size);

/** One step of the tracker for every point of `from`: where it is on the next frame, whether it was tracked there
(forward and back within the check, inside the image), and its forward-backward distance (-1 where the tracker lost
it). */
struct TrackStep
{
    std::vector<Point2f> to;
    std::vector<uchar> ok;
    std::vector<float> fb;
};
TrackStep trackStep(const std::vector<Mat>& previous, const std::vector<Mat>& next, const std::vector<Point2f>& from,
                    const Size& size, const KeypointPropagationParams& params,
                    const std::vector<Point2f>* guess = nullptr);

void writePropagationOutputs(const std::vector<Point2f>& carried, const std::vector<uchar>& status,
                             const std::vector<float>& errors, OutputArray carried_out, OutputArray status_out,
                             OutputArray errors_out);

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
