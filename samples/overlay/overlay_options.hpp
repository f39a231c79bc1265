// This file is part of sportpose. The command line of sportpose_overlay (doc/overlay.md).
#ifndef SPORTPOSE_OVERLAY_OPTIONS_HPP
#define SPORTPOSE_OVERLAY_OPTIONS_HPP

#include <string>
#include <vector>

namespace sportpose_overlay {

//! What the command line asks for.
struct OverlayOptions
{
    std::string input;               //!< -i: the video to draw on
    std::string reconstruction;      //!< -r: the reconstruction (doc/formats.md)
    std::string scene;               //!< -s: the scene (doc/formats.md), optional: draws the marks on key-frames
    std::string output;              //!< -o: the MP4 to write
    std::string codec = "libx264";   //!< --codec: the video encoder
    std::string preset = "veryfast"; //!< --preset: the encoder preset
    double crf = 20;                 //!< --crf: constant rate factor
    int threads = 0;                 //!< --threads: codec threads, 0 = as many as libav chooses
    double grid_margin = 5;          //!< --grid-margin: metres the floor grid reaches beyond the rectangle
    bool draw = true;                //!< --no-draw: pass every frame through (measures the codecs alone)
    bool quiet = false;              //!< --quiet: no progress bar
    bool verbose = false;            //!< --verbose: libav's own warnings on stderr
    bool help = false;               //!< --help
};

//! The --help text.
std::string overlayUsage();

//! Parses the words after the program name; throws OverlayError naming the option on bad usage.
OverlayOptions parseOverlayOptions(const std::vector<std::string>& words);

}  // namespace sportpose_overlay

#endif
