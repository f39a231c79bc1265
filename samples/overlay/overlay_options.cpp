// This file is part of sportpose. The command line of sportpose_overlay.
#include "overlay_options.hpp"

#include <cmath>
#include <cstdlib>

#include "overlay_error.hpp"

namespace sportpose_overlay {

std::string overlayUsage()
{
    return "usage: sportpose_overlay -i INPUT_VIDEO -r RECON [-s SCENE] -o OUTPUT.mp4\n"
           "                         [--codec libx264] [--preset veryfast] [--crf 20] [--threads N]\n"
           "                         [--grid-margin M] [--no-draw] [--quiet] [--verbose]\n"
           "\n"
           "Draws a reconstruction (`sportpose fit`) on its video and encodes the result as MP4 (H.264):\n"
           "for every frame of the reconstruction's frame range, the floor rectangle and a 1 m floor grid, every\n"
           "player's skeleton (the player's left in blue, right in orange), the ball, the frame number and a\n"
           "key-frame marker; on camera key-frames the height check (a 1.8 m pole at each floor corner); with -s,\n"
           "on key-frames, the marked key-points and their residuals to the reprojected joints. Frame n is the\n"
           "n-th decoded frame, counted from 0. Other frames pass through undrawn. The audio stream is copied.\n"
           "An interlaced stream is deinterlaced on decode (libavfilter's bwdif, one frame per frame, the same\n"
           "timestamps), so that what is drawn does not comb. A stream whose pixels are not the cameras' shape\n"
           "(its sample aspect ratio against fy/fx) is warned about, with the scene's \"pixel_aspect\" to set.\n"
           "\n"
           "  -i INPUT_VIDEO     the video the scene was marked on; its size must be the reconstruction's\n"
           "  -r RECON           the reconstruction file (sportpose fit -o)\n"
           "  -s SCENE           the scene file: also draw the marked key-points on key-frames\n"
           "  -o OUTPUT.mp4      the output; written beside itself and renamed at the end\n"
           "  --codec NAME       the video encoder (default libx264)\n"
           "  --preset NAME      the encoder preset (default veryfast)\n"
           "  --crf X            constant rate factor (default 20)\n"
           "  --threads N        decoder and encoder threads, 0 = automatic (default 0)\n"
           "  --grid-margin M    metres the grid reaches beyond the floor rectangle (default 5)\n"
           "  --no-draw          draw nothing: a plain transcode, to measure what the drawing costs\n"
           "  --quiet            no progress bar on stderr\n"
           "  --verbose          also show libav's own messages\n"
           "  --help             this text\n"
           "\n"
           "Exit codes: 0 done; 2 bad usage or bad input (one `error:` line on stderr, no output left);\n"
           "130 interrupted (Ctrl-C): the output is valid and holds the frames done so far.\n";
}

namespace {

double number(const std::string& option, const std::string& text)
{
    char* end = nullptr;
    const double value = std::strtod(text.c_str(), &end);
    if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(value))
        throw OverlayError(option + ": '" + text + "' is not a finite number");
    return value;
}

}  // namespace

OverlayOptions parseOverlayOptions(const std::vector<std::string>& words)
{
    OverlayOptions o;
    for (size_t i = 0; i < words.size(); ++i)
    {
        const std::string& w = words[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= words.size())
                throw OverlayError(w + ": expects a value");
            return words[++i];
        };
        if (w == "--help" || w == "-h")
            o.help = true;
        else if (w == "-i")
            o.input = value();
        else if (w == "-r")
            o.reconstruction = value();
        else if (w == "-s")
            o.scene = value();
        else if (w == "-o")
            o.output = value();
        else if (w == "--codec")
            o.codec = value();
        else if (w == "--preset")
            o.preset = value();
        else if (w == "--crf")
        {
            o.crf = number(w, value());
            if (o.crf < 0 || o.crf > 63)
                throw OverlayError("--crf: must be within [0, 63]");
        }
        else if (w == "--threads")
        {
            const double t = number(w, value());
            if (t < 0 || t > 64 || t != std::floor(t))
                throw OverlayError("--threads: must be a whole number within [0, 64]");
            o.threads = (int)t;
        }
        else if (w == "--grid-margin")
        {
            o.grid_margin = number(w, value());
            if (o.grid_margin < 0 || o.grid_margin > 1000)
                throw OverlayError("--grid-margin: must be within [0, 1000] metres");
        }
        else if (w == "--no-draw")
            o.draw = false;
        else if (w == "--quiet")
            o.quiet = true;
        else if (w == "--verbose")
            o.verbose = true;
        else
            throw OverlayError("unknown argument '" + w + "' (see sportpose_overlay --help)");
    }
    if (o.help)
        return o;
    if (o.input.empty())
        throw OverlayError("no input video given (-i; see sportpose_overlay --help)");
    if (o.reconstruction.empty())
        throw OverlayError("no reconstruction given (-r; see sportpose_overlay --help)");
    if (o.output.empty())
        throw OverlayError("no output given (-o; see sportpose_overlay --help)");
    return o;
}

}  // namespace sportpose_overlay
