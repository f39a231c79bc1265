// This file is part of sportpose. Catching what a codec library writes to stderr itself, around one call.
#ifndef SPORTPOSE_OVERLAY_STDERR_CAPTURE_HPP
#define SPORTPOSE_OVERLAY_STDERR_CAPTURE_HPP

#include <string>

namespace sportpose_overlay {

/** @brief Redirects file descriptor 2 into a temporary file from construction to take() (or destruction).

Some encoders print to stderr without going through av_log: libx264 writes "x264 [error]: invalid preset 'x'"
itself before avcodec_open2 fails, which would make a second line beside the tool's one `error:` line. The text
caught is either put into that error message or, when the call went well, written back to stderr as it was.
When the redirection cannot be set up, nothing is redirected and take() returns "".
*/
class StderrCapture
{
public:
    StderrCapture();
    ~StderrCapture();
    StderrCapture(const StderrCapture&) = delete;
    StderrCapture& operator=(const StderrCapture&) = delete;

    //! Restores stderr and returns what was written to it meanwhile.
    std::string take();

private:
    int saved_fd_ = -1;
    int capture_fd_ = -1;
};

//! The last non-empty line of @p text with an "x264 [error]: "-style prefix removed, "" when there is none.
std::string lastLibraryMessage(const std::string& text);

}  // namespace sportpose_overlay

#endif
