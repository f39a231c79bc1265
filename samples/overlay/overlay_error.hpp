// This file is part of sportpose. The overlay sample's error type and libav error text.
#ifndef SPORTPOSE_OVERLAY_ERROR_HPP
#define SPORTPOSE_OVERLAY_ERROR_HPP

#include <stdexcept>
#include <string>

namespace sportpose_overlay {

//! Exit codes: as the `sportpose` tool (README.md, "The command line"); an interrupted run still leaves a valid,
//! shorter file.
enum ExitCode
{
    EXIT_OK = 0,
    EXIT_BAD_INPUT = 2,
    EXIT_INTERRUPTED = 130  //!< 128 + SIGINT, the shell's convention
};

//! Bad usage or bad input; main() prints `error: <what>` (one line) and exits with EXIT_BAD_INPUT.
struct OverlayError : std::runtime_error
{
    explicit OverlayError(const std::string& message) : std::runtime_error(message) {}
};

//! The text of a libav error code (av_strerror).
std::string avErrorText(int errnum);

}  // namespace sportpose_overlay

#endif
