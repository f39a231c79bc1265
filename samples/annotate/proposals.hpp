// This file is part of sportpose. Proposals: on a frame a player is not marked on, the marks of its nearest marked
// key-frame carried there by optical flow, drawn apart from marks for the user to accept or correct.
#ifndef SPORTPOSE_ANNOTATE_PROPOSALS_HPP
#define SPORTPOSE_ANNOTATE_PROPOSALS_HPP

#include <functional>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/sportpose/floor_tracking.hpp>
#include <opencv2/sportpose/reconstruction.hpp>
#include <opencv2/sportpose/scene.hpp>

namespace sportpose_annotate {

//! What a proposal holds for one key-point.
enum ProposalState
{
    PROPOSAL_NONE = 0,  //!< not marked on the key-frame it comes from: nothing to propose
    PROPOSAL_TRACKED,   //!< carried by optical flow
    PROPOSAL_FITTED,    //!< lost by the tracker, placed where the fit projects it
    PROPOSAL_LOST       //!< lost by the tracker and no fit there: left unmarked, flagged (`point` is where it was lost)
};

//! The proposal for one player at one frame.
struct Proposal
{
    int player = -1;  //!< index into Scene::players
    int frame = 0;
    int from = 0;     //!< the marked key-frame it was carried from
    std::vector<cv::Point2d> points = std::vector<cv::Point2d>(cv::sportpose::FEATURE_COUNT);
    std::vector<int> state = std::vector<int>(cv::sportpose::FEATURE_COUNT, PROPOSAL_NONE);
    //! Key-points it places (tracked or fitted).
    int placedCount() const;
};

/** The proposal for the floor marks at one frame: every image point of the nearest floor key-frame (corners, points,
points along lines and circles) carried there by the floor's tracked motion. */
struct FloorProposal
{
    int frame = 0;
    int from = -1;                               //!< the floor key-frame it was carried from; -1: nothing proposed
    cv::sportpose::SceneFloorKeyframe marks;     //!< those marks as they are seen at `frame` (its `frame` set so)
    std::string why_not;                         //!< when nothing is proposed although a floor key-frame exists
    bool valid() const { return from >= 0; }
};

/** @brief Computes and caches the proposals of a frame.

A player gets one on a frame where it has no key-frame, from its nearest key-frame that the user marked (not a
proposed one: a proposal is not carried further), by cv::sportpose::propagateSkeleton through every frame between.
Where the tracker loses a point and the fit has the player on that frame, the fit's projection is proposed. Within
15 frames of the source key-frame a proposal is carried in one run from it (the limbs are matched against the
key-frame's own texture); farther, a carried run is kept per (player, source key-frame, its marks), so that
stepping on frame by frame tracks one more frame each time instead of the whole run again.
*/
class Proposer
{
public:
    //! @p frames gives frame @p i of the clip as a grey image (empty when it cannot be decoded).
    using FrameSourceFn = std::function<cv::Mat(int)>;
    explicit Proposer(FrameSourceFn frames = FrameSourceFn()) : frames_(std::move(frames)) {}
    bool enabled() const { return bool(frames_) && enabled_; }
    void setEnabled(bool on) { enabled_ = on; }

    //! The proposals at @p frame for the players of @p scene; @p fit (may be null) fills the points it lost.
    std::vector<Proposal> propose(const cv::sportpose::Scene& scene, int frame,
                                  const cv::sportpose::Reconstruction* fit);

    /** The floor proposal at @p frame: the marks of the floor key-frame nearest it carried by the homographies
    cv::sportpose::FloorTracker measures frame by frame in between, within cv::sportpose::floorTrackingMask() (below
    the horizon of the scene's cameras, the players' and balls' marks masked). Nothing where the frame is a floor
    key-frame, the cameras cannot be solved, or the floor is lost on the way; a point carried far
    outside the image (where the scene reader refuses it) is left out, and a corner so carried leaves out all
    four. A motion once measured is kept: the frames do not change. */
    FloorProposal proposeFloor(const cv::sportpose::Scene& scene, int frame);

private:
    // The floor's motion from frame - 1 to @p frame, measured within cv::sportpose::floorTrackingMask().
    const cv::sportpose::FloorMotion& floorMotion(const cv::sportpose::Scene& scene,
                                                  const cv::sportpose::KeyframeCameras& cameras, int frame);

    struct Run
    {
        std::vector<cv::Point2f> points;  // the source marks, in `features` order
        std::vector<int> features;
        std::map<int, std::pair<std::vector<cv::Point2f>, std::vector<uchar>>> at;  // frame -> carried, status
    };
    const Run& carry(const cv::sportpose::ScenePlayerKeyframe& source, const std::string& id, int frame);
    cv::Mat grey(int frame);

    FrameSourceFn frames_;
    bool enabled_ = true;
    std::map<std::tuple<std::string, int, std::string>, Run> runs_;
    std::map<int, cv::Mat> grey_;  // a few decoded frames
    std::map<int, cv::sportpose::FloorMotion> floor_motions_;
    cv::Ptr<cv::sportpose::FloorTracker> floor_tracker_;  // frame -> the floor's motion from frame - 1
};

}  // namespace sportpose_annotate

#endif
