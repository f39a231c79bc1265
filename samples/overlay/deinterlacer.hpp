// This file is part of sportpose. The overlay's deinterlacer: libavfilter's bwdif on the decoded frames of an
// interlaced stream, one frame out per frame in, so the frame count and timestamps stay the input's.
#ifndef SPORTPOSE_OVERLAY_DEINTERLACER_HPP
#define SPORTPOSE_OVERLAY_DEINTERLACER_HPP

#include <cstdint>  // libavutil's UINT64_C in C++

extern "C" {
#include <libavfilter/avfilter.h>
#include <libavutil/frame.h>
}

namespace sportpose_overlay {

/** @brief bwdif (motion-adaptive, "Bob Weaver") in its one-frame-per-frame mode on the frames flagged interlaced;
progressive frames pass through unchanged. It holds one frame back (it looks at the next to fill a field), so
frames come out of pull() one call late and flush() lets the last one out. */
class Deinterlacer
{
public:
    /** Sets up the filter graph for frames like @p first (size, pixel format, sample aspect ratio) in
    @p time_base; throws OverlayError when libavfilter cannot. */
    Deinterlacer(const AVFrame* first, AVRational time_base);
    ~Deinterlacer();
    Deinterlacer(const Deinterlacer&) = delete;
    Deinterlacer& operator=(const Deinterlacer&) = delete;

    //! Hands @p frame (its reference is taken over) to the filter.
    void push(AVFrame* frame);
    //! No more frames: the one held back is let out.
    void flush();
    //! The next deinterlaced frame into @p frame; false when none is ready yet.
    bool pull(AVFrame* frame);

private:
    AVFilterGraph* graph_ = nullptr;
    AVFilterContext* source_ = nullptr;
    AVFilterContext* sink_ = nullptr;
    AVRational time_base_;
};

//! Whether a decoded frame is one of an interlaced stream (its fields from two instants).
bool isInterlaced(const AVFrame* frame);

}  // namespace sportpose_overlay

#endif
