// This file is part of sportpose. Proposals carried by optical flow (see proposals.hpp).
#include "proposals.hpp"

#include <algorithm>

#include <cstdlib>
#include <sstream>

#include <opencv2/sportpose/body_model.hpp>
#include <opencv2/sportpose/keypoint_propagation.hpp>

#include "document.hpp"

namespace sportpose_annotate {

using namespace cv::sportpose;

namespace {
const size_t kGreyFrames = 64;  // decoded frames kept: a run of key-frames 15 frames apart, a few times over
const size_t kRuns = 256;       // carried runs kept
// Frames from its key-frame within which a proposal is carried in one run from the key-frame, so that the key-frame's
// own texture is what the limbs are matched against and a limb hidden behind the trunk is seen so over the whole
// run (propagateSkeleton); farther, a run goes on from the frame reached nearest (about 1.5 ms a frame a player).
const int kWholeRunFrames = 15;
// Frames the floor is carried over at most: each costs a floor tracking (~10 ms at 640 x 480), and a step that
// would stall the window for seconds is not worth a proposal.
const int kMaxFloorFrames = 150;

// The marks of a key-frame as text: a run is valid while they are the same.
std::string marksKey(const ScenePlayerKeyframe& k)
{
    std::ostringstream o;
    o.precision(17);
    for (int f = 0; f < FEATURE_COUNT; ++f)
        if (k.marked[f])
            o << f << ':' << k.keypoints[f].x << ',' << k.keypoints[f].y << ';';
    return o.str();
}

// The user's key-frame of `player` nearest `frame` (the earlier on a tie), -1 when there is none.
int nearestMarked(const ScenePlayer& player, int frame)
{
    int best = -1;
    for (size_t k = 0; k < player.keyframes.size(); ++k)
        if (!player.keyframes[k].proposed && player.keyframes[k].markedCount() > 0 &&
            (best < 0 || std::abs(player.keyframes[k].frame - frame) < std::abs(player.keyframes[best].frame - frame)))
            best = (int)k;
    return best;
}

std::vector<cv::Point2d> fittedAt(const Reconstruction* r, const std::string& id, int frame)
{
    if (!r)
        return {};
    const ReconstructionCamera* camera = nullptr;
    for (const ReconstructionCamera& c : r->cameras)
        if (c.frame == frame)
            camera = &c;
    if (!camera)
        return {};
    for (const ReconstructionPlayer& p : r->players)
        if (p.id == id)
            for (const ReconstructionPlayerFrame& f : p.frames)
                if (f.frame == frame && f.joints.size() == FEATURE_COUNT)
                {
                    std::vector<cv::Point2d> out;
                    for (const cv::Vec3d& j : f.joints)
                    {
                        if (camera->camera.toCamera(j)[2] <= 1e-3)
                            return {};
                        out.push_back(camera->camera.project(j));
                    }
                    return out;
                }
    return {};
}

// The floor key-frame nearest `frame` that has any marks (the earlier on a tie), -1 when there is none.
int nearestFloorKeyframe(const Scene& scene, int frame)
{
    int best = -1;
    for (size_t k = 0; k < scene.floor_keyframes.size(); ++k)
    {
        const SceneFloorKeyframe& floor = scene.floor_keyframes[k];
        if (floor.corners.size() + floor.features.markCount() > 0 &&
            (best < 0 ||
             std::abs(scene.floor_keyframes[k].frame - frame) < std::abs(scene.floor_keyframes[best].frame - frame)))
            best = (int)k;
    }
    return best;
}
}  // namespace

int Proposal::placedCount() const
{
    int n = 0;
    for (int s : state)
        n += s == PROPOSAL_TRACKED || s == PROPOSAL_FITTED;
    return n;
}

cv::Mat Proposer::grey(int frame)
{
    auto it = grey_.find(frame);
    if (it != grey_.end())
        return it->second;
    if (grey_.size() >= kGreyFrames)
        grey_.erase(std::abs(grey_.begin()->first - frame) > std::abs(grey_.rbegin()->first - frame)
                        ? grey_.begin()
                        : std::prev(grey_.end()));
    cv::Mat g = frames_(frame);
    grey_[frame] = g;
    return g;
}

const Proposer::Run& Proposer::carry(const ScenePlayerKeyframe& source, const std::string& id, int frame)
{
    const auto key = std::make_tuple(id, source.frame, marksKey(source));
    auto it = runs_.find(key);
    if (it == runs_.end())
    {
        if (runs_.size() >= kRuns)
            runs_.clear();
        Run run;
        for (int f = 0; f < FEATURE_COUNT; ++f)
            if (source.marked[f])
            {
                run.features.push_back(f);
                run.points.emplace_back((float)source.keypoints[f].x, (float)source.keypoints[f].y);
            }
        run.at[source.frame] = {run.points, std::vector<uchar>(run.points.size(), 1)};
        it = runs_.emplace(key, run).first;
    }
    Run& run = it->second;
    // Go on from the frame reached nearest to the target on the way from the source (near the source, from the
    // source itself).
    const int step = frame >= source.frame ? 1 : -1;
    int reached = source.frame;
    if (run.at.count(frame) || std::abs(frame - source.frame) > kWholeRunFrames)
        for (int f = source.frame; f != frame + step; f += step)
            if (run.at.count(f))
                reached = f;
    std::vector<int> index_of(FEATURE_COUNT, -1);
    for (size_t i = 0; i < run.features.size(); ++i)
        index_of[run.features[i]] = (int)i;
    std::vector<cv::Vec2i> bones;
    for (const cv::Vec2i& b : posingFeatureBones())
        if (index_of[b[0]] >= 0 && index_of[b[1]] >= 0)
            bones.emplace_back(index_of[b[0]], index_of[b[1]]);
    if (reached == frame)
        return run;
    // One run from there: the tracker's guess of each point's motion holds from frame to frame within a run.
    std::vector<cv::Mat> frames;
    bool decoded = true;
    for (int f = reached;; f += step)
    {
        frames.push_back(grey(f));
        decoded = decoded && !frames.back().empty() && frames.back().size() == frames.front().size();
        if (f == frame)
            break;
    }
    const auto& [points, status] = run.at[reached];
    std::vector<int> live, live_index(points.size(), -1);
    std::vector<cv::Point2f> from;
    for (size_t i = 0; i < points.size(); ++i)
        if (status[i])
        {
            live_index[i] = (int)live.size();
            live.push_back((int)i);
            from.push_back(points[i]);
        }
    std::vector<cv::Vec2i> live_bones;
    for (const cv::Vec2i& bone : bones)
        if (live_index[bone[0]] >= 0 && live_index[bone[1]] >= 0)
            live_bones.emplace_back(live_index[bone[0]], live_index[bone[1]]);
    std::vector<cv::Point2f> carried = points, to;
    std::vector<uchar> next_status(points.size(), 0), ok;
    if (decoded && !from.empty())
    {
        propagateSkeleton(frames, from, live_bones, to, ok);
        for (size_t l = 0; l < live.size(); ++l)
        {
            carried[live[l]] = to[l];
            next_status[live[l]] = ok[l];
        }
    }
    run.at[frame] = {carried, next_status};
    return run;
}

std::vector<Proposal> Proposer::propose(const Scene& scene, int frame, const Reconstruction* fit)
{
    std::vector<Proposal> out;
    if (!enabled())
        return out;
    for (size_t p = 0; p < scene.players.size(); ++p)
    {
        const ScenePlayer& player = scene.players[p];
        bool marked_here = false;
        for (const ScenePlayerKeyframe& k : player.keyframes)
            marked_here = marked_here || k.frame == frame;
        const int source = nearestMarked(player, frame);
        if (marked_here || source < 0)
            continue;
        const Run& run = carry(player.keyframes[source], player.id, frame);
        const auto& [points, status] = run.at.at(frame);
        const std::vector<cv::Point2d> fitted = fittedAt(fit, player.id, frame);
        Proposal proposal;
        proposal.player = (int)p;
        proposal.frame = frame;
        proposal.from = player.keyframes[source].frame;
        for (size_t i = 0; i < run.features.size(); ++i)
        {
            const int f = run.features[i];
            proposal.points[f] = cv::Point2d(points[i].x, points[i].y);
            if (status[i])
                proposal.state[f] = PROPOSAL_TRACKED;
            else if (!fitted.empty() &&
                     cv::Rect2d(0, 0, scene.image_size.width, scene.image_size.height).contains(fitted[f]))
            {
                proposal.points[f] = fitted[f];
                proposal.state[f] = PROPOSAL_FITTED;
            }
            else
                proposal.state[f] = PROPOSAL_LOST;
        }
        out.push_back(proposal);
    }
    return out;
}

const FloorMotion& Proposer::floorMotion(const Scene& scene, const KeyframeCameras& cameras, int frame)
{
    auto it = floor_motions_.find(frame);
    if (it != floor_motions_.end())
        return it->second;
    FloorMotion motion;
    motion.frame = frame;
    const cv::Mat previous = grey(frame - 1), next = grey(frame);
    if (!previous.empty() && !next.empty() && previous.size() == next.size() && previous.size() == scene.image_size)
    {
        if (!floor_tracker_)
            floor_tracker_ = FloorTracker::create();
        motion = floor_tracker_->track(previous, next, floorTrackingMask(scene, cameras, frame - 1));
        motion.frame = frame;
    }
    return floor_motions_[frame] = motion;
}

FloorProposal Proposer::proposeFloor(const Scene& scene, int frame)
{
    FloorProposal proposal;
    proposal.frame = frame;
    if (!enabled() || floorKeyframeIndex(scene, frame) >= 0)
        return proposal;
    const int k = nearestFloorKeyframe(scene, frame);
    if (k < 0)
        return proposal;
    const SceneFloorKeyframe& source = scene.floor_keyframes[k];
    if (std::abs(frame - source.frame) > kMaxFloorFrames)
    {
        proposal.why_not = cv::format("the nearest floor key-frame (%d) is more than %d frames away", source.frame,
                                      kMaxFloorFrames);
        return proposal;
    }
    // The cameras place the horizon of the floor to track (what sportpose fit tracks the floor within).
    KeyframeCameras cameras;
    try
    {
        cameras = solveKeyframeCameras(scene);
    }
    catch (const cv::Exception& e)
    {
        proposal.why_not = "the floor's cameras cannot be solved yet (" + e.err + ")";
        return proposal;
    }
    // next_H_source, chained one frame at a time (a backward run through the inverses).
    cv::Matx33d H = cv::Matx33d::eye();
    const int step = frame > source.frame ? 1 : -1;
    for (int f = source.frame + step; f != frame + step; f += step)
    {
        const FloorMotion& m = floorMotion(scene, cameras, step > 0 ? f : f + 1);
        if (!m.ok)
        {
            proposal.why_not = cv::format("the floor was lost between frames %d and %d", step > 0 ? f - 1 : f,
                                          step > 0 ? f : f + 1);
            return proposal;
        }
        H = (step > 0 ? m.next_H_previous : m.next_H_previous.inv()) * H;
    }
    // Every mark carried; one the reader would refuse (far outside the image, or beyond the horizon) is dropped.
    const double W = scene.image_size.width, Hh = scene.image_size.height;
    auto carry = [&](cv::Point2d& q) {
        const cv::Vec3d x = H * cv::Vec3d(q.x, q.y, 1.0);
        if (!(x[2] > 1e-12))
            return false;
        q = cv::Point2d(x[0] / x[2], x[1] / x[2]);
        return q.x >= -2 * W && q.x <= 3 * W && q.y >= -2 * Hh && q.y <= 3 * Hh;
    };
    SceneFloorKeyframe marks = source;
    marks.frame = frame;
    bool corners_ok = true;
    for (cv::Point2d& c : marks.corners)
        corners_ok = carry(c) && corners_ok;
    if (!corners_ok)
        marks.corners.clear();
    auto keep = [&](auto& items, auto carried) {
        items.erase(std::remove_if(items.begin(), items.end(), [&](auto& item) { return !carried(item); }),
                    items.end());
    };
    keep(marks.features.points, [&](FloorPointFeature& p) { return carry(p.image); });
    auto along = [&](auto& item) {
        keep(item.image, [&](cv::Point2d& q) { return carry(q); });
        return !item.image.empty();
    };
    keep(marks.features.lines, along);
    keep(marks.features.circles, along);
    if (marks.corners.size() + marks.features.markCount() == 0)
    {
        proposal.why_not = "the floor's marks are carried out of the image";
        return proposal;
    }
    proposal.from = source.frame;
    proposal.marks = marks;
    return proposal;
}

}  // namespace sportpose_annotate
