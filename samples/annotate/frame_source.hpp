// This file is part of sportpose. The frames the annotator shows: a video, an image sequence or one image,
// through cv::VideoCapture, with the last frame kept so that redrawing does not decode again.
#ifndef SPORTPOSE_ANNOTATE_FRAME_SOURCE_HPP
#define SPORTPOSE_ANNOTATE_FRAME_SOURCE_HPP

#include <string>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

namespace sportpose_annotate {

class FrameSource
{
public:
    /** Opens @p path; throws std::runtime_error naming the file when it cannot be opened or its first frame
    cannot be decoded. */
    explicit FrameSource(const std::string& path);
    int frameCount() const { return frame_count_; }
    cv::Size size() const { return size_; }
    double fps() const { return fps_; }
    //! A pixel's width over its height as the stream says (cv::CAP_PROP_SAR_NUM / _DEN); 1 when it says nothing.
    double pixelAspect() const { return pixel_aspect_; }
    /** The frame @p index (BGR); one that looks interlaced (cv::sportpose::looksInterlaced) by its top field. A frame that cannot be decoded gives a grey image and @p error says so (the
    annotator shows the message and goes on: the marks do not need the pixels). */
    const cv::Mat& frame(int index, std::string* error = nullptr);

private:
    std::string path_;
    cv::VideoCapture capture_;
    int frame_count_ = 0, current_ = -1, next_ = 0;
    cv::Size size_;
    double fps_ = 25;
    double pixel_aspect_ = 1;
    cv::Mat frame_;
};

}  // namespace sportpose_annotate

#endif
