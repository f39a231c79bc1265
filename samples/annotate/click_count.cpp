// This file is part of sportpose. Clicks a scene's marks cost (see click_count.hpp).
#include "click_count.hpp"

#include <cmath>

#include <opencv2/sportpose/body_model.hpp>

#include "replay.hpp"
#include "session.hpp"

namespace sportpose_annotate {

using namespace cv::sportpose;
using Json = nlohmann::json;

namespace {

// The floor key-frames countClicks() marks again: every one with corners and nothing else but the first (whose
// corners and rectangle size are marked the same with or without proposals).
bool remarkedFloor(const Scene& scene, size_t k)
{
    const SceneFloorKeyframe& f = scene.floor_keyframes[k];
    return k > 0 && f.corners.size() == 4 && f.features.markCount() == 0;
}

}  // namespace

Scene startingScene(const Scene& target)
{
    Scene start = target;
    for (ScenePlayer& p : start.players)
        p.keyframes.clear();
    start.floor_keyframes.clear();
    for (size_t k = 0; k < target.floor_keyframes.size(); ++k)
        if (!remarkedFloor(target, k))
            start.floor_keyframes.push_back(target.floor_keyframes[k]);
    return start;
}

namespace {

class User
{
public:
    User(Session& session, ClickCount& count, Json* events) : s_(session), count_(count), events_(events) {}

    void event(const Json& e)
    {
        if (events_)
            events_->push_back(e);
        replayEvents(s_, Json::array({e}).dump(), "click count");
    }
    void key(const std::string& name)
    {
        ++count_.keys;
        event({{"key", name}});
    }
    void click(const cv::Point2d& p)
    {
        ++count_.clicks;
        event({{"mouse", "click"}, {"x", std::lround(p.x)}, {"y", std::lround(p.y)}});
    }
    void drag(const cv::Point2d& from, const cv::Point2d& to)
    {
        ++count_.drags;
        event({{"mouse", "drag"}, {"x", std::lround(from.x)}, {"y", std::lround(from.y)},
               {"to", {std::lround(to.x), std::lround(to.y)}}, {"steps", 2}});
    }
    void frame(int f) { event({{"frame", f}}); }
    void current(int player)
    {
        for (size_t i = 0; s_.editor().currentPlayer() != player && i <= s_.document().scene().players.size(); ++i)
            key("Tab");
    }
    // The hint and contact keys of a selected point: h cycles none -> +1 -> -1 -> same depth.
    void hintsAndContact(const ScenePlayerKeyframe& k, int f)
    {
        const int presses = k.depth_hints[f] > 0 ? 1 : k.depth_hints[f] < 0 ? 2 : k.isSameDepth(f) ? 3 : 0;
        for (int i = 0; i < presses; ++i)
            key("h");
        if (k.contacts[f])
            key("c");
    }
    bool needsSelection(const ScenePlayerKeyframe& k, int f) const
    {
        return k.depth_hints[f] != 0 || k.isSameDepth(f) || k.contacts[f];
    }
    Session& session() { return s_; }

private:
    Session& s_;
    ClickCount& count_;
    Json* events_;
};

// A floor key-frame's corners: accepted where the floor's corners alone are proposed (and the corners that are off
// dragged), else clicked.
void markFloor(User& u, const SceneFloorKeyframe& k, double tolerance, ClickCount& count)
{
    ++count.floor_keyframes;
    u.frame(k.frame);
    u.key("f");
    const FloorProposal proposal = u.session().floorProposal();
    // A proposal that carries lines or points here as well is not taken: the annotator cannot remove them one by one.
    if (proposal.valid() && proposal.frame == k.frame && proposal.marks.corners.size() == 4 &&
        proposal.marks.features.markCount() == 0)
    {
        u.key("Return");
        for (int i = 0; i < 4; ++i)
        {
            if (cv::norm(proposal.marks.corners[i] - k.corners[i]) > tolerance)
            {
                u.drag(proposal.marks.corners[i], k.corners[i]);
                ++count.floor_drags;
            }
            else
                ++count.accepted;
        }
        return;
    }
    for (const cv::Point2d& c : k.corners)
    {
        u.click(c);
        ++count.floor_clicks;
    }
}

void markFromNothing(User& u, const ScenePlayerKeyframe& k)
{
    u.key("p");
    for (int f = 0; f < FEATURE_COUNT && u.session().editor().mode() == MODE_PLAYER; ++f)
    {
        if (!k.marked[f])
        {
            u.key("s");
            continue;
        }
        u.click(k.keypoints[f]);
        u.hintsAndContact(k, f);
    }
}

void markFromProposal(User& u, const ScenePlayerKeyframe& k, const Proposal& proposal, double tolerance,
                      ClickCount& count)
{
    for (int f = 0; f < FEATURE_COUNT; ++f)
    {
        const bool placed = proposal.state[f] == PROPOSAL_TRACKED || proposal.state[f] == PROPOSAL_FITTED;
        if (!placed || !k.marked[f])
            continue;
        if (cv::norm(proposal.points[f] - k.keypoints[f]) > tolerance)
            u.drag(proposal.points[f], k.keypoints[f]);
        else
            ++count.accepted;
    }
    u.key("Return");
    // The lost points, asked for one after the other.
    while (u.session().editor().mode() == MODE_PLAYER)
    {
        const int f = u.session().editor().cursor();
        if (k.marked[f])
            u.click(k.keypoints[f]);
        else
            u.key("s");
    }
    const Scene& scene = u.session().document().scene();
    const int ki = playerKeyframeIndex(scene, proposal.player, k.frame);
    for (int f = 0; f < FEATURE_COUNT && ki >= 0; ++f)
    {
        const ScenePlayerKeyframe& now = scene.players[proposal.player].keyframes[ki];
        if (now.marked[f] && !k.marked[f])
        {
            u.click(now.keypoints[f]);  // proposed where the user sees nothing: select and remove it
            u.key("x");
        }
        else if (k.marked[f] && u.needsSelection(k, f))
        {
            u.click(now.keypoints[f]);
            u.hintsAndContact(k, f);
        }
    }
}

}  // namespace

ClickCount countClicks(const Scene& target, int frame_count, Proposer::FrameSourceFn frames, double tolerance_px,
                       Json* events)
{
    ClickCount count;
    Session session(startingScene(target), frame_count, SessionPaths(), 0, LiveFit::FULL_ON_SAVE,
                    std::move(frames));
    User user(session, count, events);
    for (size_t k = 0; k < target.floor_keyframes.size(); ++k)
        if (remarkedFloor(target, k))
            markFloor(user, target.floor_keyframes[k], tolerance_px, count);
    for (size_t p = 0; p < target.players.size(); ++p)
        for (const ScenePlayerKeyframe& k : target.players[p].keyframes)
        {
            ++count.keyframes;
            user.frame(k.frame);
            user.current((int)p);
            const Proposal* proposal = nullptr;
            for (const Proposal& candidate : session.proposals())
                if (candidate.player == (int)p && candidate.frame == k.frame)
                    proposal = &candidate;
            if (proposal)
            {
                const Proposal copy = *proposal;  // the session's list changes with the first event
                markFromProposal(user, k, copy, tolerance_px, count);
            }
            else
                markFromNothing(user, k);
        }
    // How far what was marked is from the scene.
    const Scene& made = session.document().scene();
    for (size_t k = 0; k < target.floor_keyframes.size(); ++k)
    {
        if (!remarkedFloor(target, k))
            continue;
        const SceneFloorKeyframe& want = target.floor_keyframes[k];
        const int m = floorKeyframeIndex(made, want.frame);
        if (m < 0 || made.floor_keyframes[m].corners.size() != 4 || made.floor_keyframes[m].features.markCount() != 0)
        {
            count.mismatches += 4;
            continue;
        }
        for (int i = 0; i < 4; ++i)
            count.max_px = std::max(count.max_px, cv::norm(made.floor_keyframes[m].corners[i] - want.corners[i]));
    }
    for (size_t p = 0; p < target.players.size(); ++p)
        for (const ScenePlayerKeyframe& k : target.players[p].keyframes)
        {
            const int ki = playerKeyframeIndex(made, (int)p, k.frame);
            if (ki < 0)
            {
                count.mismatches += k.markedCount();
                continue;
            }
            const ScenePlayerKeyframe& m = made.players[p].keyframes[ki];
            for (int f = 0; f < FEATURE_COUNT; ++f)
            {
                if (m.marked[f] != k.marked[f] || m.depth_hints[f] != k.depth_hints[f] ||
                    m.contacts[f] != k.contacts[f] || m.isSameDepth(f) != k.isSameDepth(f) || m.proposed)
                    ++count.mismatches;
                else if (k.marked[f])
                    count.max_px = std::max(count.max_px, cv::norm(m.keypoints[f] - k.keypoints[f]));
            }
        }
    return count;
}

}  // namespace sportpose_annotate
