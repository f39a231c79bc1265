// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "precomp.hpp"

#include "opencv2/sportpose/interlacing.hpp"

namespace cv {
namespace sportpose {

namespace {

void checkFrame(const Mat& frame, const char* what)
{
    if (frame.empty())
        CV_Error_(Error::StsBadArg, ("%s: the frame is empty", what));
    if (frame.depth() != CV_8U || (frame.channels() != 1 && frame.channels() != 3))
        CV_Error_(Error::StsUnsupportedFormat, ("%s: the frame must be 8-bit with one or three channels", what));
}

}  // namespace

bool looksInterlaced(InputArray frame_in)
{
    const Mat frame = frame_in.getMat();
    checkFrame(frame, "looksInterlaced");
    if (frame.rows < 3)
        CV_Error(Error::StsBadSize, "looksInterlaced: the frame needs at least 3 rows");
    const int n = frame.rows - 2;
    const double adjacent = norm(frame.rowRange(0, n), frame.rowRange(1, n + 1), NORM_L1);
    const double apart = norm(frame.rowRange(0, n), frame.rowRange(2, n + 2), NORM_L1);
    return adjacent > apart;
}

void keepTopField(InputArray frame_in, OutputArray out_arg)
{
    const Mat frame = frame_in.getMat();
    checkFrame(frame, "keepTopField");
    Mat out = frame.clone();
    for (int r = 1; r < frame.rows; r += 2)
        if (r + 1 < frame.rows)
            addWeighted(frame.row(r - 1), 0.5, frame.row(r + 1), 0.5, 0.0, out.row(r));
        else
            frame.row(r - 1).copyTo(out.row(r));
    out_arg.assign(out);
}

}  // namespace sportpose
}  // namespace cv
