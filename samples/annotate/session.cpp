// This file is part of sportpose. One annotation session (see session.hpp).
#include "session.hpp"

#include <iostream>
#include <stdexcept>

#include "scene_writer.hpp"

namespace sportpose_annotate {

Session::Session(const cv::sportpose::Scene& scene, int frame_count, const SessionPaths& paths,
                 double autosave_seconds, LiveFit::FullFit full_fit, Proposer::FrameSourceFn frames)
    : document_(scene), editor_(document_, frame_count, scene.image_size), fit_(full_fit),
      proposer_(std::move(frames)), autosaver_(autosave_seconds), paths_(paths)
{
    editor_.setProposals(&proposals_);
    editor_.setFloorProposal(&floor_proposal_);
}

void Session::update(double now_seconds)
{
    // A changed scene or frame is solved again; while a background solve runs, its result is picked up here.
    if (document_.revision() != fitted_revision_ || editor_.frame() != fitted_frame_ || fit_.busy())
    {
        fit_.update(document_.scene(), editor_.frame());
        fitted_revision_ = document_.revision();
        fitted_frame_ = editor_.frame();
    }
    // The proposals of this frame: again when the marks, the frame or the fit (whose projection fills what the
    // tracker lost) changed.
    if (document_.revision() != proposed_revision_ || editor_.frame() != proposed_frame_ ||
        fit_.result().solves != proposed_solves_)
    {
        const FitResult& fit = fit_.result();
        proposals_ = proposer_.propose(document_.scene(), editor_.frame(), fit.ok ? &fit.reconstruction : nullptr);
        proposed_revision_ = document_.revision();
        proposed_frame_ = editor_.frame();
        proposed_solves_ = fit.solves;
    }
    // The floor's, only while the user is about to mark the floor (tracking the floor costs a few milliseconds a
    // frame, and a fixed camera's floor needs no second key-frame).
    if (editor_.wantsFloorProposal())
    {
        if (document_.revision() != floor_revision_ || editor_.frame() != floor_proposal_.frame)
        {
            floor_proposal_ = proposer_.proposeFloor(document_.scene(), editor_.frame());
            floor_revision_ = document_.revision();
        }
    }
    else
        floor_revision_ = -1;
    if (editor_.takeSaveRequest())
        save();
    if (!paths_.autosave.empty() && autosaver_.due(now_seconds, document_.revision()))
    {
        try
        {
            writeTextAtomically(paths_.autosave, formatScene(document_.scene()));
            ++autosaves_;
            editor_.setStatus("autosaved to " + paths_.autosave);
        }
        catch (const std::exception& e)
        {
            error_ = std::string("autosave failed: ") + e.what();
            std::cerr << "error: " << error_ << std::endl;
        }
    }
}

bool Session::save()
{
    // The reconstruction saved must be the fit of what is saved.
    const FitResult& full = fit_.full(document_.scene());
    try
    {
        const std::string message = saveAnnotation(document_.scene(), full, paths_.scene, paths_.recon);
        document_.markSaved();
        editor_.setStatus(message);
        error_.clear();
        std::cerr << message << std::endl;
        return true;
    }
    catch (const std::exception& e)
    {
        error_ = std::string("save failed: ") + e.what();
        std::cerr << "error: " << error_ << std::endl;
        return false;
    }
}

}  // namespace sportpose_annotate
