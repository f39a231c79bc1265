// This file is part of sportpose. Saving the annotation: the scene and its reconstruction (doc/formats.md),
// each written atomically, and the once-a-minute autosave.
#ifndef SPORTPOSE_ANNOTATE_SAVING_HPP
#define SPORTPOSE_ANNOTATE_SAVING_HPP

#include <string>

#include <opencv2/sportpose/scene.hpp>

#include "live_fit.hpp"

namespace sportpose_annotate {

/** @brief Writes @p text to a temporary file beside @p path and renames it onto @p path, so that a crash or a
full disk never leaves a half-written file. Throws std::runtime_error naming the file on failure. */
void writeTextAtomically(const std::string& path, const std::string& text);

//! The reconstruction file that goes with a scene file: `x.json` -> `x.recon.json`.
std::string reconstructionPathFor(const std::string& scene_path);
//! The autosave file of a scene file: `x.json` -> `x.autosave.json`.
std::string autosavePathFor(const std::string& scene_path);

/** @brief Saves the scene to @p scene_path and, when @p fit holds a solve, the reconstruction to
@p recon_path (an empty path: none). Returns a one-line message for the status bar and stderr; throws
std::runtime_error when a file cannot be written. */
std::string saveAnnotation(const cv::sportpose::Scene& scene, const FitResult& fit, const std::string& scene_path,
                           const std::string& recon_path);

/** @brief Decides when to autosave: @p interval_seconds after the first unsaved change (0: never). The clock is
passed in, so the replay and the tests drive it without waiting. */
class Autosaver
{
public:
    explicit Autosaver(double interval_seconds = 60) : interval_(interval_seconds) {}
    //! True when an autosave is due at @p now_seconds for a document at @p revision (then it counts as done).
    bool due(double now_seconds, long revision);
    double interval() const { return interval_; }

private:
    double interval_;
    long saved_revision_ = 0;
    double since_ = -1;  // time of the first change not autosaved yet; < 0: none
};

}  // namespace sportpose_annotate

#endif
