// This file is part of sportpose. Catching what a codec library writes to stderr itself, around one call.
#include "stderr_capture.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>

namespace sportpose_overlay {

StderrCapture::StderrCapture()
{
    char name[] = "/tmp/sportpose_overlay_stderr_XXXXXX";
    capture_fd_ = ::mkstemp(name);
    if (capture_fd_ < 0)
        return;
    ::unlink(name);  // the file lives as long as the descriptor
    std::fflush(stderr);
    saved_fd_ = ::dup(STDERR_FILENO);
    if (saved_fd_ < 0 || ::dup2(capture_fd_, STDERR_FILENO) < 0)
    {
        if (saved_fd_ >= 0)
            ::close(saved_fd_);
        ::close(capture_fd_);
        saved_fd_ = capture_fd_ = -1;
    }
}

StderrCapture::~StderrCapture()
{
    const std::string text = take();
    if (!text.empty())
        std::fputs(text.c_str(), stderr);
}

std::string StderrCapture::take()
{
    if (saved_fd_ < 0)
        return std::string();
    std::fflush(stderr);
    ::dup2(saved_fd_, STDERR_FILENO);
    ::close(saved_fd_);
    saved_fd_ = -1;
    std::string text;
    if (::lseek(capture_fd_, 0, SEEK_SET) == 0)
    {
        char buffer[4096];
        ssize_t n;
        while ((n = ::read(capture_fd_, buffer, sizeof(buffer))) > 0 && text.size() < 65536)
            text.append(buffer, (size_t)n);
    }
    ::close(capture_fd_);
    capture_fd_ = -1;
    return text;
}

std::string lastLibraryMessage(const std::string& text)
{
    std::string line;
    size_t end = text.size();
    while (line.empty() && end > 0)
    {
        const size_t begin = text.rfind('\n', end - 1);
        const size_t from = begin == std::string::npos ? 0 : begin + 1;
        line = text.substr(from, end - from);
        end = begin == std::string::npos ? 0 : begin;
    }
    const size_t tag = line.find("]: ");
    if (tag != std::string::npos && !line.empty() && line.find('[') < tag)
        line = line.substr(tag + 3);
    return line;
}

}  // namespace sportpose_overlay
