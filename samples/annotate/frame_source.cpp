// This file is part of sportpose. Frames through cv::VideoCapture (see frame_source.hpp).
#include "frame_source.hpp"

#include <cmath>
#include <stdexcept>

#include <opencv2/sportpose/interlacing.hpp>

namespace sportpose_annotate {

namespace {

// A frame whose two fields were taken at two instants is shown by its top field, so that nothing combs.
void deinterlace(cv::Mat& frame)
{
    if (frame.rows >= 3 && frame.depth() == CV_8U && (frame.channels() == 1 || frame.channels() == 3) &&
        cv::sportpose::looksInterlaced(frame))
        cv::sportpose::keepTopField(frame, frame);
}

}  // namespace

FrameSource::FrameSource(const std::string& path) : path_(path)
{
    if (!capture_.open(path) || !capture_.read(frame_) || frame_.empty())
        throw std::runtime_error(path + ": cannot read it as a video, an image sequence or an image");
    deinterlace(frame_);
    current_ = 0;
    next_ = 1;
    size_ = frame_.size();
    const double count = capture_.get(cv::CAP_PROP_FRAME_COUNT);
    frame_count_ = std::isfinite(count) && count >= 1 ? static_cast<int>(count) : 1;
    const double fps = capture_.get(cv::CAP_PROP_FPS);
    if (std::isfinite(fps) && fps > 0 && fps < 1000)
        fps_ = fps;
    const double sar_num = capture_.get(cv::CAP_PROP_SAR_NUM), sar_den = capture_.get(cv::CAP_PROP_SAR_DEN);
    if (std::isfinite(sar_num) && std::isfinite(sar_den) && sar_num > 0 && sar_den > 0 &&
        sar_num / sar_den >= 0.25 && sar_num / sar_den <= 4)
        pixel_aspect_ = sar_num / sar_den;
}

const cv::Mat& FrameSource::frame(int index, std::string* error)
{
    if (index == current_)
        return frame_;
    cv::Mat f;
    // Reading on is much cheaper than seeking (which decodes from the previous key-frame of the codec).
    if (index != next_)
        capture_.set(cv::CAP_PROP_POS_FRAMES, index);
    const bool ok = capture_.read(f) && !f.empty();
    next_ = index + 1;
    current_ = index;
    if (!ok || f.size() != size_)
    {
        frame_ = cv::Mat(size_, CV_8UC3, cv::Scalar(64, 64, 64));
        if (error)
            *error = path_ + ": cannot decode frame " + std::to_string(index);
        next_ = -1;
    }
    else
    {
        frame_ = f;
        deinterlace(frame_);
        if (error)
            error->clear();
    }
    return frame_;
}

}  // namespace sportpose_annotate
