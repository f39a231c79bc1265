// This file is part of sportpose. The overlay's output side: encoder and MP4 muxer.
#include "video_output.hpp"

#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <sstream>

extern "C" {
#include <libavutil/opt.h>
}

#include "overlay_error.hpp"
#include "stderr_capture.hpp"

namespace sportpose_overlay {

VideoOutput::VideoOutput(const std::string& path, const VideoOutputSettings& s)
    : path_(path), temporary_(path + ".tmp-" + std::to_string(::getpid()))
{
    // A constructor that throws runs no destructor: what open() allocated, and the temporary file should the
    // header fail, are removed here.
    try
    {
        open(s);
    }
    catch (...)
    {
        release();
        throw;
    }
}

void VideoOutput::open(const VideoOutputSettings& s)
{
    const AVCodec* codec = avcodec_find_encoder_by_name(s.codec.c_str());
    if (!codec || codec->type != AVMEDIA_TYPE_VIDEO)
        throw OverlayError("--codec: '" + s.codec + "' is not a video encoder of this libav");
    bool yuv420 = !codec->pix_fmts;
    for (const AVPixelFormat* f = codec->pix_fmts; f && *f != AV_PIX_FMT_NONE; ++f)
        yuv420 = yuv420 || *f == AV_PIX_FMT_YUV420P;
    if (!yuv420)
        throw OverlayError("--codec: '" + s.codec + "' cannot encode YUV 4:2:0 frames");
    encoder_ = avcodec_alloc_context3(codec);
    packet_ = av_packet_alloc();
    if (!encoder_ || !packet_)
        throw OverlayError("out of memory");
    encoder_->width = s.width;
    encoder_->height = s.height;
    encoder_->pix_fmt = AV_PIX_FMT_YUV420P;
    encoder_->time_base = s.time_base;
    encoder_->framerate = s.frame_rate;
    encoder_->sample_aspect_ratio = s.sample_aspect_ratio;
    encoder_->color_range = s.color_range;
    encoder_->colorspace = s.colorspace;
    encoder_->color_primaries = s.color_primaries;
    encoder_->color_trc = s.color_trc;
    encoder_->chroma_sample_location = s.chroma_location;
    encoder_->thread_count = s.threads;
    if (av_opt_set(encoder_->priv_data, "preset", s.preset.c_str(), 0) < 0)
        std::cerr << "warning: the encoder " << s.codec << " has no option 'preset'; --preset ignored\n";
    if (av_opt_set_double(encoder_->priv_data, "crf", s.crf, 0) < 0)
        std::cerr << "warning: the encoder " << s.codec << " has no option 'crf'; --crf ignored\n";

    int r = avformat_alloc_output_context2(&muxer_, nullptr, "mp4", temporary_.c_str());
    if (r < 0 || !muxer_)
        throw OverlayError("cannot create an MP4 muxer: " + avErrorText(r));
    if (muxer_->oformat->flags & AVFMT_GLOBALHEADER)
        encoder_->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    std::string library_says;
    {
        StderrCapture capture;  // libx264 prints a bad preset's error itself
        r = avcodec_open2(encoder_, codec, nullptr);
        if (r < 0)
            library_says = lastLibraryMessage(capture.take());
    }
    if (r < 0)
    {
        std::ostringstream what;
        what << "cannot open the encoder " << s.codec << " (--preset " << s.preset << ", --crf " << s.crf << ", "
             << s.width << "x" << s.height << "): " << (library_says.empty() ? avErrorText(r) : library_says);
        throw OverlayError(what.str());
    }

    video_out_ = avformat_new_stream(muxer_, nullptr);
    if (!video_out_)
        throw OverlayError("out of memory");
    r = avcodec_parameters_from_context(video_out_->codecpar, encoder_);
    if (r < 0)
        throw OverlayError("cannot set up the MP4 video stream: " + avErrorText(r));
    video_out_->time_base = encoder_->time_base;
    video_out_->avg_frame_rate = s.frame_rate;
    video_out_->sample_aspect_ratio = s.sample_aspect_ratio;

    if (s.audio)
    {
        const AVCodecID id = s.audio->codecpar->codec_id;
        if (avformat_query_codec(muxer_->oformat, id, FF_COMPLIANCE_NORMAL) == 1)
        {
            audio_out_ = avformat_new_stream(muxer_, nullptr);
            if (!audio_out_)
                throw OverlayError("out of memory");
            r = avcodec_parameters_copy(audio_out_->codecpar, s.audio->codecpar);
            if (r < 0)
                throw OverlayError("cannot set up the MP4 audio stream: " + avErrorText(r));
            audio_out_->codecpar->codec_tag = 0;  // the MP4 tag, not the input container's
            audio_out_->time_base = s.audio->time_base;
            audio_in_time_base_ = s.audio->time_base;
        }
        else
            std::cerr << "warning: the audio codec '" << avcodec_get_name(id)
                      << "' cannot be copied into MP4; the output has no audio\n";
    }

    r = avio_open(&muxer_->pb, temporary_.c_str(), AVIO_FLAG_WRITE);
    if (r < 0)
        throw OverlayError(path_ + ": cannot write: " + avErrorText(r));
    r = avformat_write_header(muxer_, nullptr);
    if (r < 0)
        throw OverlayError(path_ + ": cannot write the MP4 header: " + avErrorText(r));
}

VideoOutput::~VideoOutput()
{
    release();
}

void VideoOutput::release()
{
    if (muxer_ && muxer_->pb)
    {
        avio_closep(&muxer_->pb);
        if (!finished_)
            std::remove(temporary_.c_str());
    }
    avformat_free_context(muxer_);
    muxer_ = nullptr;
    avcodec_free_context(&encoder_);
    av_packet_free(&packet_);
}

void VideoOutput::mux(AVPacket* packet)
{
    const int r = av_interleaved_write_frame(muxer_, packet);
    if (r < 0)
        throw OverlayError(path_ + ": cannot write: " + avErrorText(r));
}

void VideoOutput::drain(bool flushing)
{
    for (;;)
    {
        const int r = avcodec_receive_packet(encoder_, packet_);
        if (r == AVERROR(EAGAIN) && !flushing)
            return;
        if (r == AVERROR_EOF)
            return;
        if (r < 0)
            throw OverlayError("the encoder failed: " + avErrorText(r));
        packet_->stream_index = video_out_->index;
        av_packet_rescale_ts(packet_, encoder_->time_base, video_out_->time_base);
        mux(packet_);
    }
}

void VideoOutput::writeVideo(AVFrame* frame)
{
    // The decoder's picture types would make the encoder copy the input's GOP (ffmpeg resets them too).
    frame->pict_type = AV_PICTURE_TYPE_NONE;
    const int r = avcodec_send_frame(encoder_, frame);
    if (r < 0)
        throw OverlayError("the encoder refused frame " + std::to_string(frames_) + ": " + avErrorText(r));
    ++frames_;
    drain(false);
}

void VideoOutput::writeAudio(AVPacket* packet)
{
    if (!audio_out_)
    {
        av_packet_unref(packet);
        return;
    }
    av_packet_rescale_ts(packet, audio_in_time_base_, audio_out_->time_base);
    packet->stream_index = audio_out_->index;
    packet->pos = -1;
    mux(packet);
}

void VideoOutput::finish()
{
    int r = avcodec_send_frame(encoder_, nullptr);
    if (r < 0)
        throw OverlayError("the encoder failed to flush: " + avErrorText(r));
    drain(true);
    r = av_write_trailer(muxer_);
    if (r < 0)
        throw OverlayError(path_ + ": cannot write the MP4 trailer: " + avErrorText(r));
    r = avio_closep(&muxer_->pb);
    if (r < 0)
    {
        std::remove(temporary_.c_str());
        throw OverlayError(path_ + ": cannot write: " + avErrorText(r));
    }
    if (std::rename(temporary_.c_str(), path_.c_str()) != 0)
    {
        std::remove(temporary_.c_str());
        throw OverlayError(path_ + ": cannot rename the temporary file " + temporary_ + " into place");
    }
    finished_ = true;
}

}  // namespace sportpose_overlay
