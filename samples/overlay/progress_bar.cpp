// This file is part of sportpose. The overlay's progress bar.
#include "progress_bar.hpp"

#include <unistd.h>

#include <cstdio>

namespace sportpose_overlay {

namespace {

std::string clock(double seconds)
{
    const long s = (long)(seconds + 0.5);
    char text[32];
    if (s >= 3600)
        std::snprintf(text, sizeof(text), "%ld:%02ld:%02ld", s / 3600, s / 60 % 60, s % 60);
    else
        std::snprintf(text, sizeof(text), "%ld:%02ld", s / 60, s % 60);
    return text;
}

}  // namespace

ProgressBar::ProgressBar(long total_frames, bool enabled)
    : total_(total_frames), enabled_(enabled), terminal_(::isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now())
{
    next_draw_ = terminal_ ? 0.0 : 5.0;  // a log gets its first line after a while, not at frame 1
}

std::string ProgressBar::line(long frames, double seconds) const
{
    const double fps = seconds > 0 ? frames / seconds : 0;
    std::string out;
    char text[160];
    if (total_ > 0)
    {
        const int width = 30;
        const double done = frames >= total_ ? 1.0 : (double)frames / total_;
        const int filled = (int)(done * width);
        out = "[" + std::string(filled, '#') + std::string(width - filled, '.') + "] ";
        std::snprintf(text, sizeof(text), "%ld/%ld frames  %5.1f fps  ETA %s", frames, total_, fps,
                      fps > 0 && frames < total_ ? clock((total_ - frames) / fps).c_str() : "-");
    }
    else
        std::snprintf(text, sizeof(text), "%ld frames  %5.1f fps  %s", frames, fps, clock(seconds).c_str());
    return out + text;
}

void ProgressBar::draw(long frames, double seconds)
{
    if (terminal_)
    {
        std::fprintf(stderr, "\r%s\033[K", line(frames, seconds).c_str());
        open_line_ = true;
    }
    else
        std::fprintf(stderr, "%s\n", line(frames, seconds).c_str());
    std::fflush(stderr);
}

void ProgressBar::update(long frames)
{
    if (!enabled_)
        return;
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    if (seconds < next_draw_)
        return;
    next_draw_ = seconds + (terminal_ ? 0.25 : 5.0);
    draw(frames, seconds);
}

void ProgressBar::finish(long frames)
{
    if (!enabled_)
        return;
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const long total = total_;
    total_ = frames;  // the real count, which the estimate may have missed
    draw(frames, seconds);
    total_ = total;
    breakLine();
}

void ProgressBar::breakLine()
{
    if (open_line_)
        std::fprintf(stderr, "\n");
    open_line_ = false;
}

}  // namespace sportpose_overlay
