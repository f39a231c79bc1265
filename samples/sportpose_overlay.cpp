// This file is part of sportpose. sportpose_overlay (doc/overlay.md): draws a reconstruction on its video with
// libav directly — decode, draw on the YUV planes, encode H.264, mux MP4 with the audio copied.
// The pieces live in samples/overlay/: video_input (demuxer, decoder), video_output (encoder, muxer),
// overlay_painter (what is drawn) on yuv_canvas (how), progress_bar, overlay_options (the command line).
#include <cmath>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

extern "C" {
#include <libavutil/log.h>
}

#include <opencv2/sportpose/reconstruction_io.hpp>
#include <opencv2/sportpose/scene.hpp>

#include "overlay/interrupt.hpp"
#include "overlay/overlay_error.hpp"
#include "overlay/overlay_options.hpp"
#include "overlay/overlay_painter.hpp"
#include "overlay/progress_bar.hpp"
#include "overlay/video_input.hpp"
#include "overlay/video_output.hpp"

using namespace sportpose_overlay;

namespace {

std::string oneLine(std::string text)
{
    for (char& c : text)
        if (c == '\n' || c == '\r')
            c = ' ';
    return text;
}

// BT.709 for HD and for frames that say so; BT.601 for SD frames that say nothing (what players assume).
bool isBt709(const AVFrame* frame)
{
    if (frame->colorspace == AVCOL_SPC_BT709)
        return true;
    if (frame->colorspace != AVCOL_SPC_UNSPECIFIED)
        return false;
    return frame->height >= 720;
}

/* The stream's pixel shape against the cameras': a PAL stream (16:15 pixels) solved as if its pixels were square
draws its floor off sideways, which only the scene's "pixel_aspect" (fy = pixel_aspect * fx) puts right. */
void warnOnPixelAspect(const VideoInput& input, const cv::sportpose::Reconstruction& recon,
                       const OverlayOptions& options)
{
    const AVRational sar = input.sampleAspectRatio();
    if (sar.num <= 0 || sar.den <= 0 || recon.cameras.empty())
        return;
    const double stream = av_q2d(sar), cameras = recon.cameras[0].camera.fy / recon.cameras[0].camera.fx;
    if (std::abs(stream / cameras - 1) > 0.005)
        std::cerr << "warning: " << options.input << ": its pixels are " << sar.num << ":" << sar.den
                  << " (width to height) but the cameras of " << options.reconstruction << " have fy/fx = "
                  << cameras << ": its scene should say \"pixel_aspect\": " << stream << "\n";
}

int run(const OverlayOptions& options)
{
    cv::sportpose::Reconstruction recon;
    std::unique_ptr<cv::sportpose::Scene> scene;
    try
    {
        recon = cv::sportpose::readReconstruction(options.reconstruction);
        if (!options.scene.empty())
            scene.reset(new cv::sportpose::Scene(cv::sportpose::readScene(options.scene)));
    }
    catch (const cv::Exception& e)
    {
        throw OverlayError(oneLine(e.err));
    }
    if (scene && scene->image_size != recon.image_size)
        throw OverlayError(options.scene + ": the scene is for " + std::to_string(scene->image_size.width) + "x" +
                           std::to_string(scene->image_size.height) + " images but the reconstruction " +
                           options.reconstruction + " for " + std::to_string(recon.image_size.width) + "x" +
                           std::to_string(recon.image_size.height));

    VideoInput input(options.input, options.threads);
    if (input.width() != recon.image_size.width || input.height() != recon.image_size.height)
        throw OverlayError(options.input + ": the video is " + std::to_string(input.width()) + "x" +
                           std::to_string(input.height()) + " but the reconstruction " + options.reconstruction +
                           " is for " + std::to_string(recon.image_size.width) + "x" +
                           std::to_string(recon.image_size.height) + " images");
    warnOnPixelAspect(input, recon, options);
    const OverlayPainter painter(std::move(recon), scene.get(), options.grid_margin);

    VideoOutputSettings settings;
    settings.codec = options.codec;
    settings.preset = options.preset;
    settings.crf = options.crf;
    settings.threads = options.threads;
    settings.width = input.width();
    settings.height = input.height();
    settings.time_base = input.videoStream()->time_base;
    settings.frame_rate = input.frameRate();
    const AVCodecContext* decoder = input.decoder();
    settings.sample_aspect_ratio = decoder->sample_aspect_ratio;
    settings.color_range = decoder->color_range;
    if (decoder->pix_fmt == AV_PIX_FMT_YUVJ420P)
        settings.color_range = AVCOL_RANGE_JPEG;
    settings.colorspace = decoder->colorspace;
    settings.color_primaries = decoder->color_primaries;
    settings.color_trc = decoder->color_trc;
    settings.chroma_location = decoder->chroma_sample_location;
    settings.audio = input.audioStream();
    VideoOutput output(options.output, settings);

    std::unique_ptr<AVFrame, void (*)(AVFrame*)> frame(av_frame_alloc(), [](AVFrame* f) { av_frame_free(&f); });
    std::unique_ptr<AVPacket, void (*)(AVPacket*)> packet(av_packet_alloc(), [](AVPacket* p) { av_packet_free(&p); });
    if (!frame || !packet)
        throw OverlayError("out of memory");
    ProgressBar progress(input.expectedFrames(), !options.quiet);
    long frames = 0;
    try
    {
    while (!interrupted())
    {
        const VideoInput::Item item = input.read(frame.get(), packet.get());
        if (item == VideoInput::ITEM_END)
            break;
        if (item == VideoInput::ITEM_AUDIO)
        {
            output.writeAudio(packet.get());
            continue;
        }
        if (options.draw && painter.draws(frames))
        {
            // Decoded frames are shared with the decoder's reference pictures: draw on a copy.
            if (av_frame_make_writable(frame.get()) < 0)
                throw OverlayError("out of memory");
            YuvCanvas canvas(frame->data[0], frame->linesize[0], frame->data[1], frame->linesize[1],
                             frame->data[2], frame->linesize[2], frame->width, frame->height,
                             isBt709(frame.get()), frame->color_range == AVCOL_RANGE_JPEG);
            painter.paint(frames, canvas);
        }
        output.writeVideo(frame.get());
        ++frames;
        progress.update(frames);
    }
    }
    catch (...)
    {
        progress.breakLine();  // the error then has a line of its own
        throw;
    }
    if (frames == 0)
        throw OverlayError(options.input + ": no video frame could be decoded" +
                           (input.readError().empty() ? "" : " (" + input.readError() + ")"));
    output.finish();
    progress.finish(frames);
    const long expected = input.expectedFrames();
    if (interrupted())
        std::cerr << "warning: interrupted; " << options.output << " holds the first " << frames << " frames\n";
    else if (!input.readError().empty())
        std::cerr << "warning: " << options.input << ": reading stopped after " << frames << " frames ("
                  << input.readError() << "); the output holds those\n";
    else if (input.videoStream()->nb_frames > 0 && frames < expected)
        std::cerr << "warning: " << options.input << ": the video ended after " << frames << " of the " << expected
                  << " frames it announces (truncated?); the output holds those\n";
    if (input.corruptPackets() > 0)
        std::cerr << "warning: " << options.input << ": " << input.corruptPackets()
                  << " video packets could not be decoded and were skipped\n";
    return interrupted() ? EXIT_INTERRUPTED : EXIT_OK;
}

}  // namespace

int main(int argc, char** argv)
{
    try
    {
        const OverlayOptions options = parseOverlayOptions(std::vector<std::string>(argv + 1, argv + argc));
        if (options.help)
        {
            std::cout << overlayUsage();
            return EXIT_OK;
        }
        av_log_set_level(options.verbose ? AV_LOG_WARNING : AV_LOG_QUIET);
        installInterruptHandler();
        return run(options);
    }
    catch (const OverlayError& e)
    {
        std::cerr << "error: " << oneLine(e.what()) << "\n";
    }
    catch (const cv::Exception& e)
    {
        std::cerr << "error: " << oneLine(e.err) << "\n";
    }
    catch (const std::exception& e)
    {
        std::cerr << "error: " << oneLine(e.what()) << "\n";
    }
    return EXIT_BAD_INPUT;
}
