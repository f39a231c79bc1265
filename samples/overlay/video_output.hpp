// This file is part of sportpose. The overlay's output side: encoder and MP4 muxer (libavcodec / libavformat).
#ifndef SPORTPOSE_OVERLAY_VIDEO_OUTPUT_HPP
#define SPORTPOSE_OVERLAY_VIDEO_OUTPUT_HPP

#include <string>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
}

namespace sportpose_overlay {

//! How to encode, and what the video stream is.
struct VideoOutputSettings
{
    std::string codec = "libx264";   //!< encoder name
    std::string preset = "veryfast"; //!< encoder option `preset` (skipped with a warning if the encoder has none)
    double crf = 20;                 //!< encoder option `crf` (likewise)
    int threads = 0;                 //!< encoder threads, 0 = automatic
    int width = 0, height = 0;       //!< frame size
    AVRational time_base{1, 25};     //!< the timestamps of the frames given to writeVideo()
    AVRational frame_rate{0, 1};     //!< nominal frame rate (0/1 when unknown)
    AVRational sample_aspect_ratio{0, 1};
    AVColorRange color_range = AVCOL_RANGE_UNSPECIFIED;
    AVColorSpace colorspace = AVCOL_SPC_UNSPECIFIED;
    AVColorPrimaries color_primaries = AVCOL_PRI_UNSPECIFIED;
    AVColorTransferCharacteristic color_trc = AVCOL_TRC_UNSPECIFIED;
    AVChromaLocation chroma_location = AVCHROMA_LOC_UNSPECIFIED;
    const AVStream* audio = nullptr; //!< an input audio stream to copy, or nullptr
};

/** @brief Encodes YUV 4:2:0 frames and muxes them, with copied audio packets, into an MP4 file.

Everything goes to a temporary file beside the target; finish() flushes the encoder, writes the trailer and
renames the temporary onto the target. Destroyed before finish() (an error), it removes the temporary, so no
broken file is ever left under the target's name. Audio packets keep their timestamps (rescaled to the output
stream's time base); video frames keep theirs (the encoder's time base is the input stream's).
*/
class VideoOutput
{
public:
    //! Opens the encoder and the temporary file and writes the header; throws OverlayError naming the problem.
    VideoOutput(const std::string& path, const VideoOutputSettings& settings);
    ~VideoOutput();
    VideoOutput(const VideoOutput&) = delete;
    VideoOutput& operator=(const VideoOutput&) = delete;

    //! Encodes one frame (AV_PIX_FMT_YUV420P, the settings' size, pts in the settings' time base).
    void writeVideo(AVFrame* frame);
    //! Copies a packet of the settings' audio stream (ignored when the audio could not be mapped); unrefs it.
    void writeAudio(AVPacket* packet);
    //! Flushes, writes the trailer, renames the temporary onto the target.
    void finish();

    //! False when the input's audio codec cannot go into MP4 (the output then has no audio).
    bool hasAudio() const { return audio_out_ != nullptr; }
    //! Video frames given so far.
    long framesWritten() const { return frames_; }

private:
    void open(const VideoOutputSettings& s);
    void release();
    void drain(bool flushing);
    void mux(AVPacket* packet);

    std::string path_, temporary_;
    AVFormatContext* muxer_ = nullptr;
    AVCodecContext* encoder_ = nullptr;
    AVStream* video_out_ = nullptr;
    AVStream* audio_out_ = nullptr;
    AVRational audio_in_time_base_{1, 1};
    AVPacket* packet_ = nullptr;
    long frames_ = 0;
    bool finished_ = false;
};

}  // namespace sportpose_overlay

#endif
