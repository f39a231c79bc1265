// This file is part of sportpose. The overlay's progress bar on stderr: frames, fps, ETA.
#ifndef SPORTPOSE_OVERLAY_PROGRESS_BAR_HPP
#define SPORTPOSE_OVERLAY_PROGRESS_BAR_HPP

#include <chrono>
#include <string>

namespace sportpose_overlay {

/** @brief Frames done out of a (possibly estimated) total, the speed and the time left, on one stderr line.

On a terminal the line is redrawn in place a few times a second; otherwise (a log file) one line is written
every few seconds, so a log stays readable. Disabled, it prints nothing at all.
*/
class ProgressBar
{
public:
    //! @param total_frames the expected number of frames, <= 0 when unknown (no bar, no ETA)
    //! @param enabled false for --quiet
    ProgressBar(long total_frames, bool enabled);
    //! Reports that `frames` frames are done; cheap when nothing is to be drawn.
    void update(long frames);
    //! Draws the final state and ends the line.
    void finish(long frames);
    //! Ends the line (if one is open) so that a message can follow on its own line.
    void breakLine();

private:
    std::string line(long frames, double seconds) const;
    void draw(long frames, double seconds);

    long total_;
    bool enabled_;
    bool terminal_;
    bool open_line_ = false;
    std::chrono::steady_clock::time_point start_;
    double next_draw_ = 0;  //!< seconds since start
};

}  // namespace sportpose_overlay

#endif
