// This file is part of sportpose. The overlay's input side: demuxer and decoder.
#include "video_input.hpp"

extern "C" {
#include <libavutil/imgutils.h>
}

#include "interrupt.hpp"
#include "overlay_error.hpp"

namespace sportpose_overlay {

VideoInput::VideoInput(const std::string& path, int threads) : path_(path)
{
    // A constructor that throws runs no destructor: what open() allocated before its error is freed here.
    try
    {
        open(path, threads);
    }
    catch (...)
    {
        release();
        throw;
    }
}

void VideoInput::open(const std::string& path, int threads)
{
    format_ = avformat_alloc_context();
    if (!format_)
        throw OverlayError("out of memory");
    format_->interrupt_callback.callback = interruptCallback;
    int r = avformat_open_input(&format_, path.c_str(), nullptr, nullptr);
    if (r < 0)
    {
        format_ = nullptr;
        throw OverlayError(path + ": cannot open the video: " + avErrorText(r));
    }
    r = avformat_find_stream_info(format_, nullptr);
    if (r < 0 && interrupted())
        throw OverlayError(path + ": interrupted before the first frame");
    if (r < 0)
        throw OverlayError(path + ": not a video libav can read: " + avErrorText(r));
    // Look for any video stream first, so that one with an unknown codec is named as such.
    for (unsigned i = 0; i < format_->nb_streams && video_index_ < 0; ++i)
        if (format_->streams[i]->codecpar->codec_type == AVMEDIA_TYPE_VIDEO &&
            !(format_->streams[i]->disposition & AV_DISPOSITION_ATTACHED_PIC))
            video_index_ = (int)i;
    if (video_index_ < 0)
        throw OverlayError(path + ": has no video stream");
    const AVCodec* codec = nullptr;
    r = av_find_best_stream(format_, AVMEDIA_TYPE_VIDEO, -1, -1, &codec, 0);
    if (r >= 0)
        video_index_ = r;
    const AVCodecParameters* par = format_->streams[video_index_]->codecpar;
    if (!codec)
        codec = avcodec_find_decoder(par->codec_id);
    if (!codec)
        throw OverlayError(path + ": the video codec '" + avcodec_get_name(par->codec_id) +
                           "' is not supported by this libav (no decoder)");
    decoder_ = avcodec_alloc_context3(codec);
    if (!decoder_)
        throw OverlayError("out of memory");
    r = avcodec_parameters_to_context(decoder_, par);
    if (r < 0)
        throw OverlayError(path + ": bad video stream parameters: " + avErrorText(r));
    decoder_->thread_count = threads;
    decoder_->thread_type = FF_THREAD_FRAME | FF_THREAD_SLICE;
    decoder_->pkt_timebase = format_->streams[video_index_]->time_base;
    r = avcodec_open2(decoder_, codec, nullptr);
    if (r < 0)
        throw OverlayError(path + ": cannot open the " + codec->name + " decoder: " + avErrorText(r));
    width_ = decoder_->width;
    height_ = decoder_->height;
    if (width_ <= 0 || height_ <= 0)
        throw OverlayError(path + ": the video stream has no frame size");

    r = av_find_best_stream(format_, AVMEDIA_TYPE_AUDIO, -1, video_index_, nullptr, 0);
    audio_index_ = r >= 0 ? r : -1;
    // Only the streams used are demuxed at all.
    for (unsigned i = 0; i < format_->nb_streams; ++i)
        if ((int)i != video_index_ && (int)i != audio_index_)
            format_->streams[i]->discard = AVDISCARD_ALL;

    const AVRational rate = frameRate();
    if (rate.num > 0 && rate.den > 0)
        frame_step_ = std::max<int64_t>(1, av_rescale_q(1, av_inv_q(rate), videoStream()->time_base));
    decoded_ = av_frame_alloc();
    if (!decoded_)
        throw OverlayError("out of memory");
}

VideoInput::~VideoInput()
{
    release();
}

void VideoInput::release()
{
    av_frame_free(&decoded_);
    sws_freeContext(sws_);
    avcodec_free_context(&decoder_);
    avformat_close_input(&format_);
}

AVRational VideoInput::frameRate() const
{
    return av_guess_frame_rate(format_, format_->streams[video_index_], nullptr);
}

AVRational VideoInput::sampleAspectRatio() const
{
    return av_guess_sample_aspect_ratio(format_, format_->streams[video_index_], nullptr);
}

long VideoInput::expectedFrames() const
{
    const AVStream* st = videoStream();
    if (st->nb_frames > 0)
        return (long)st->nb_frames;
    const AVRational rate = frameRate();
    if (rate.num <= 0 || rate.den <= 0)
        return 0;
    if (st->duration > 0)
        return (long)(st->duration * av_q2d(st->time_base) * av_q2d(rate) + 0.5);
    if (format_->duration > 0)
        return (long)(format_->duration / (double)AV_TIME_BASE * av_q2d(rate) + 0.5);
    return 0;
}

// Moves the decoded frame into `frame` as YUV 4:2:0 of the stream's size; false when it cannot be converted.
bool VideoInput::toYuv420(AVFrame* frame)
{
    const AVPixelFormat format = (AVPixelFormat)decoded_->format;
    const bool same_size = decoded_->width == width_ && decoded_->height == height_;
    if (same_size && (format == AV_PIX_FMT_YUV420P || format == AV_PIX_FMT_YUVJ420P))
    {
        av_frame_move_ref(frame, decoded_);
        if (format == AV_PIX_FMT_YUVJ420P)
        {
            // The same planes; the J formats are deprecated in favour of saying the range.
            frame->format = AV_PIX_FMT_YUV420P;
            frame->color_range = AVCOL_RANGE_JPEG;
        }
        return true;
    }
    sws_ = sws_getCachedContext(sws_, decoded_->width, decoded_->height, format, width_, height_,
                                AV_PIX_FMT_YUV420P, SWS_BILINEAR, nullptr, nullptr, nullptr);
    if (!sws_)
        return false;
    frame->format = AV_PIX_FMT_YUV420P;
    frame->width = width_;
    frame->height = height_;
    if (av_frame_get_buffer(frame, 0) < 0)
        throw OverlayError("out of memory");
    av_frame_copy_props(frame, decoded_);
    sws_scale(sws_, decoded_->data, decoded_->linesize, 0, decoded_->height, frame->data, frame->linesize);
    if (format == AV_PIX_FMT_YUVJ420P || format == AV_PIX_FMT_YUVJ422P || format == AV_PIX_FMT_YUVJ444P)
        frame->color_range = AVCOL_RANGE_JPEG;
    av_frame_unref(decoded_);
    return true;
}

// A truncated file ends in a packet cut short; the demuxer flags it only sometimes. Copied, it would make the
// output fail to decode at its end, so it is left out. ADTS AAC (MPEG-TS) says its frame length in its header.
bool VideoInput::truncatedAudio(const AVPacket* packet) const
{
    if (packet->flags & AV_PKT_FLAG_CORRUPT)
        return true;
    const AVCodecParameters* par = format_->streams[audio_index_]->codecpar;
    const uint8_t* p = packet->data;
    if (par->codec_id == AV_CODEC_ID_AAC && packet->size >= 7 && p[0] == 0xFF && (p[1] & 0xF0) == 0xF0)
    {
        const int frame_length = ((p[3] & 0x03) << 11) | (p[4] << 3) | (p[5] >> 5);
        return frame_length > packet->size;
    }
    return false;
}

VideoInput::Item VideoInput::read(AVFrame* frame, AVPacket* packet)
{
    av_frame_unref(frame);
    av_packet_unref(packet);
    int failures_in_a_row = 0;
    while (!finished_)
    {
        int r = avcodec_receive_frame(decoder_, decoded_);
        if (r >= 0)
        {
            int64_t pts = decoded_->best_effort_timestamp;
            if (pts == AV_NOPTS_VALUE)
                pts = last_pts_ == AV_NOPTS_VALUE ? 0 : last_pts_ + frame_step_;
            else if (last_pts_ != AV_NOPTS_VALUE && pts <= last_pts_)
                pts = last_pts_ + 1;  // the encoder and the muxer need strictly increasing timestamps
            last_pts_ = pts;
            decoded_->pts = pts;
            // Drawn on an interlaced picture the overlay would comb with it: the first interlaced frame starts the
            // deinterlacer, which holds one frame back.
            if (!deinterlacer_ && isInterlaced(decoded_))
                deinterlacer_.reset(new Deinterlacer(decoded_, videoStream()->time_base));
            if (deinterlacer_)
            {
                deinterlacer_->push(decoded_);
                if (!deinterlacer_->pull(decoded_))
                    continue;
            }
            if (!toYuv420(frame))
            {
                av_frame_unref(decoded_);
                ++corrupt_packets_;
                continue;
            }
            return ITEM_FRAME;
        }
        if (r == AVERROR_EOF)
        {
            // The decoder is empty: the frame the deinterlacer holds back comes out last.
            if (deinterlacer_ && !deinterlacer_flushed_)
            {
                deinterlacer_->flush();
                deinterlacer_flushed_ = true;
            }
            if (deinterlacer_ && deinterlacer_->pull(decoded_))
            {
                if (toYuv420(frame))
                    return ITEM_FRAME;
                av_frame_unref(decoded_);
                ++corrupt_packets_;
                continue;
            }
            break;
        }
        if (r != AVERROR(EAGAIN))
        {
            if (r == AVERROR(ENOMEM))
                throw OverlayError("out of memory");
            ++corrupt_packets_;
            if (++failures_in_a_row > 1000)
                break;  // a decoder that keeps failing without consuming anything
            continue;
        }
        if (draining_)
            break;
        r = av_read_frame(format_, packet);
        if (r < 0)
        {
            if (r != AVERROR_EOF)
                read_error_ = avErrorText(r);
            draining_ = true;
            avcodec_send_packet(decoder_, nullptr);
            continue;
        }
        if (packet->stream_index == audio_index_)
        {
            if (!truncatedAudio(packet))
                return ITEM_AUDIO;
            ++dropped_audio_packets_;
        }
        if (packet->stream_index == video_index_)
        {
            r = avcodec_send_packet(decoder_, packet);
            if (r < 0 && r != AVERROR(EAGAIN))
            {
                if (r == AVERROR(ENOMEM))
                    throw OverlayError("out of memory");
                ++corrupt_packets_;
            }
        }
        av_packet_unref(packet);
    }
    finished_ = true;
    return ITEM_END;
}

}  // namespace sportpose_overlay
