// This file is part of sportpose. The overlay's deinterlacer (see deinterlacer.hpp).
#include "deinterlacer.hpp"

#include <string>

extern "C" {
#include <libavfilter/buffersink.h>
#include <libavfilter/buffersrc.h>
#include <libavutil/mathematics.h>
#include <libavutil/pixdesc.h>
}

#include "overlay_error.hpp"

namespace sportpose_overlay {

bool isInterlaced(const AVFrame* frame)
{
    return frame->interlaced_frame != 0;
}

Deinterlacer::Deinterlacer(const AVFrame* first, AVRational time_base) : time_base_(time_base)
{
    graph_ = avfilter_graph_alloc();
    if (!graph_)
        throw OverlayError("out of memory");
    const AVRational sar = first->sample_aspect_ratio.num > 0 ? first->sample_aspect_ratio : AVRational{1, 1};
    const std::string source_args = "video_size=" + std::to_string(first->width) + "x" +
                                    std::to_string(first->height) + ":pix_fmt=" + std::to_string(first->format) +
                                    ":time_base=" + std::to_string(time_base.num) + "/" +
                                    std::to_string(time_base.den) + ":pixel_aspect=" + std::to_string(sar.num) +
                                    "/" + std::to_string(sar.den);
    // send_frame: one frame per frame; parity from each frame's flags; only frames flagged interlaced.
    if (avfilter_graph_create_filter(&source_, avfilter_get_by_name("buffer"), "in", source_args.c_str(), nullptr,
                                     graph_) < 0 ||
        avfilter_graph_create_filter(&sink_, avfilter_get_by_name("buffersink"), "out", nullptr, nullptr, graph_) <
            0)
    {
        avfilter_graph_free(&graph_);
        throw OverlayError("libavfilter cannot take " + std::string(av_get_pix_fmt_name((AVPixelFormat)first->format)) +
                           " frames");
    }
    AVFilterContext* bwdif = nullptr;
    if (avfilter_graph_create_filter(&bwdif, avfilter_get_by_name("bwdif"), "deinterlace",
                                     "mode=send_frame:parity=auto:deint=interlaced", nullptr, graph_) < 0 ||
        avfilter_link(source_, 0, bwdif, 0) < 0 || avfilter_link(bwdif, 0, sink_, 0) < 0 ||
        avfilter_graph_config(graph_, nullptr) < 0)
    {
        avfilter_graph_free(&graph_);
        throw OverlayError("cannot set up the deinterlacer (libavfilter's bwdif) for " +
                           std::string(av_get_pix_fmt_name((AVPixelFormat)first->format)) + " frames");
    }
}

Deinterlacer::~Deinterlacer()
{
    avfilter_graph_free(&graph_);
}

void Deinterlacer::push(AVFrame* frame)
{
    if (av_buffersrc_add_frame_flags(source_, frame, 0) < 0)
        throw OverlayError("the deinterlacer refused a frame (out of memory?)");
}

void Deinterlacer::flush()
{
    if (av_buffersrc_add_frame_flags(source_, nullptr, 0) < 0)
        throw OverlayError("the deinterlacer could not be flushed (out of memory?)");
}

bool Deinterlacer::pull(AVFrame* frame)
{
    if (av_buffersink_get_frame(sink_, frame) < 0)
        return false;
    // bwdif counts time in half frames (it can send a frame per field): back into the stream's time base.
    if (frame->pts != AV_NOPTS_VALUE)
        frame->pts = av_rescale_q(frame->pts, av_buffersink_get_time_base(sink_), time_base_);
    return true;
}

}  // namespace sportpose_overlay
