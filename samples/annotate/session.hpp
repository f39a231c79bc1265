// This file is part of sportpose. One annotation session: the document, the editor, the live fit, the 3D view
// and the saving, tied together the same way for the window and for a replay.
#ifndef SPORTPOSE_ANNOTATE_SESSION_HPP
#define SPORTPOSE_ANNOTATE_SESSION_HPP

#include <string>

#include <opencv2/core.hpp>

#include "document.hpp"
#include "editor.hpp"
#include "live_fit.hpp"
#include "orbit_view.hpp"
#include "proposals.hpp"
#include "saving.hpp"

namespace sportpose_annotate {

//! Where a session saves.
struct SessionPaths
{
    std::string scene;     //!< the scene file written by a save
    std::string recon;     //!< the reconstruction file written by a save (empty: none)
    std::string autosave;  //!< the scene file written by the autosave (empty: none)
};

class Session
{
public:
    /** @param frames the clip's frames in grey for the proposals (none without: a session with no video) */
    Session(const cv::sportpose::Scene& scene, int frame_count, const SessionPaths& paths,
            double autosave_seconds = 60, LiveFit::FullFit full_fit = LiveFit::FULL_ON_SAVE,
            Proposer::FrameSourceFn frames = Proposer::FrameSourceFn());
    Session(const Session&) = delete;
    Session& operator=(const Session&) = delete;

    /** After every event: solves again when the scene changed, saves when asked, autosaves when due.
    @param now_seconds the clock of the autosave (monotonic seconds; a replay passes its own clock) */
    void update(double now_seconds);
    //! Saves now (what key w does); the message also goes to stderr. False when a file could not be written.
    bool save();

    Document& document() { return document_; }
    Editor& editor() { return editor_; }
    const Editor& editor() const { return editor_; }
    OrbitView& orbit() { return orbit_; }
    const FitResult& fit() const { return fit_.result(); }
    LiveFit& liveFit() { return fit_; }
    //! The proposals of the current frame (see Proposer), brought up to date by update().
    const std::vector<Proposal>& proposals() const { return proposals_; }
    //! The floor proposal of the current frame, brought up to date by update() while the editor wants one.
    const FloorProposal& floorProposal() const { return floor_proposal_; }
    Proposer& proposer() { return proposer_; }
    //! The last error for the screen (a failed save, an unreadable frame); empty when none.
    const std::string& error() const { return error_; }
    void setError(const std::string& message) { error_ = message; }
    const SessionPaths& paths() const { return paths_; }
    int autosaves() const { return autosaves_; }
    //! The clock of replayed events (seconds): the replay's stand-in for the wall clock of the autosave.
    double& replayClock() { return replay_clock_; }

private:
    Document document_;
    Editor editor_;
    LiveFit fit_;
    Proposer proposer_;
    std::vector<Proposal> proposals_;
    long proposed_revision_ = -1;
    int proposed_frame_ = -1, proposed_solves_ = -1;
    FloorProposal floor_proposal_;
    long floor_revision_ = -1;  // the revision floor_proposal_ was made for; -1: none made
    OrbitView orbit_;
    Autosaver autosaver_;
    SessionPaths paths_;
    long fitted_revision_ = -1;
    int fitted_frame_ = -1;
    std::string error_;
    int autosaves_ = 0;
    double replay_clock_ = 0;
};

}  // namespace sportpose_annotate

#endif
