// This file is part of sportpose. The overlay's input side: demuxer and decoder (libavformat / libavcodec).
#ifndef SPORTPOSE_OVERLAY_VIDEO_INPUT_HPP
#define SPORTPOSE_OVERLAY_VIDEO_INPUT_HPP

#include <memory>
#include <string>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libswscale/swscale.h>
}

#include "deinterlacer.hpp"

namespace sportpose_overlay {

/** @brief Reads a video file: its best video stream decoded into YUV 4:2:0 frames, its best audio stream as
packets (for copying), in file order.

The decoder runs with codec threads. Frames come out as AV_PIX_FMT_YUV420P (full-range JPEG variants keep their
planes and say so in `color_range`); any other pixel format is converted with libswscale, the one case where a
whole frame is converted. Every frame carries a presentation timestamp in videoTimeBase() (the decoder's best
effort, or one frame after the previous one when the file has none). From the first frame flagged interlaced on,
the frames are deinterlaced (Deinterlacer: bwdif, one frame per frame). A packet that does not decode is counted and
skipped; a read error ends the stream early (a truncated file), as the end of the file does.
*/
class VideoInput
{
public:
    //! What read() produced.
    enum Item
    {
        ITEM_FRAME,  //!< a decoded video frame
        ITEM_AUDIO,  //!< a packet of audioStream()
        ITEM_END     //!< nothing more
    };

    //! Opens @p path; throws OverlayError naming the file when it is missing, unreadable, has no video stream
    //! or a codec this libav cannot decode. @param threads decoder threads, 0 = automatic
    VideoInput(const std::string& path, int threads);
    ~VideoInput();
    VideoInput(const VideoInput&) = delete;
    VideoInput& operator=(const VideoInput&) = delete;

    /** @brief The next frame (into @p frame, which is unreferenced first) or audio packet (into @p packet).
    Throws OverlayError only on errors that are not the input's fault (out of memory). */
    Item read(AVFrame* frame, AVPacket* packet);

    //! The frame size: the stream's, which every frame is scaled to should it change mid-stream.
    int width() const { return width_; }
    int height() const { return height_; }
    const AVCodecContext* decoder() const { return decoder_; }
    const AVStream* videoStream() const { return format_->streams[video_index_]; }
    //! The audio stream to copy, or nullptr.
    const AVStream* audioStream() const { return audio_index_ >= 0 ? format_->streams[audio_index_] : nullptr; }
    //! The frame rate libav guesses for the video stream (0/1 when unknown).
    AVRational frameRate() const;
    //! A pixel's width over its height, as the stream or its container says (0/1 when neither does).
    AVRational sampleAspectRatio() const;
    //! The number of frames the file announces or its duration implies, <= 0 when unknown.
    long expectedFrames() const;
    //! The number of video packets that did not decode (skipped).
    long corruptPackets() const { return corrupt_packets_; }
    //! The number of audio packets left out because they were cut short (the end of a truncated file).
    long droppedAudioPackets() const { return dropped_audio_packets_; }
    //! Why the stream ended before its end (a read error), empty when it did not.
    const std::string& readError() const { return read_error_; }

private:
    void open(const std::string& path, int threads);
    void release();
    bool toYuv420(AVFrame* frame);
    bool truncatedAudio(const AVPacket* packet) const;

    std::string path_;
    AVFormatContext* format_ = nullptr;
    AVCodecContext* decoder_ = nullptr;
    SwsContext* sws_ = nullptr;
    AVFrame* decoded_ = nullptr;
    int video_index_ = -1;
    int width_ = 0, height_ = 0;
    int audio_index_ = -1;
    bool draining_ = false;   //!< the demuxer is done; the decoder is being flushed
    bool finished_ = false;
    long corrupt_packets_ = 0;
    long dropped_audio_packets_ = 0;
    std::string read_error_;
    int64_t last_pts_ = AV_NOPTS_VALUE;
    int64_t frame_step_ = 1;  //!< one frame in the stream's time base, for frames without a timestamp
    std::unique_ptr<Deinterlacer> deinterlacer_;  //!< from the first frame flagged interlaced on
    bool deinterlacer_flushed_ = false;
};

}  // namespace sportpose_overlay

#endif
