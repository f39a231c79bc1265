// This file is part of sportpose. Tracks of detections and their players (see detection_tracks.hpp).
#include "detection_tracks.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

#include "cli_common.hpp"

namespace sportpose_cli {

using namespace cv::sportpose;

namespace {

const double kInf = std::numeric_limits<double>::infinity();
// How far, in sizes of the person, a detection may be from what it is matched with: people side by side are
// about one size apart (a size is the diagonal of the box around the points, more than the stature).
const double kGate = 0.5;
const int kMinCommon = 3;  // points two sets must share to be compared

struct Points
{
    std::vector<cv::Point2d> p;
    std::vector<bool> found;
};

Points pointsOf(const Detection& d)
{
    return {std::vector<cv::Point2d>(d.points.begin(), d.points.end()),
            std::vector<bool>(d.found.begin(), d.found.end())};
}

Points pointsOf(const ScenePlayerKeyframe& k)
{
    Points out{k.keypoints, std::vector<bool>(FEATURE_COUNT)};
    for (int f = 0; f < FEATURE_COUNT; ++f)
        out.found[f] = k.marked[f] != 0;
    return out;
}

// The diagonal of the box around the points (at least 10 px: a lone point has no size).
double sizeOf(const Points& a)
{
    double x0 = kInf, y0 = kInf, x1 = -kInf, y1 = -kInf;
    for (int f = 0; f < FEATURE_COUNT; ++f)
        if (a.found[f])
        {
            x0 = std::min(x0, a.p[f].x), x1 = std::max(x1, a.p[f].x);
            y0 = std::min(y0, a.p[f].y), y1 = std::max(y1, a.p[f].y);
        }
    return x0 > x1 ? 10.0 : std::max(10.0, std::hypot(x1 - x0, y1 - y0));
}

// The median distance of the points both sets have, over the size of `reference`; infinite with too few.
double distance(const Points& a, const Points& reference)
{
    std::vector<double> d;
    for (int f = 0; f < FEATURE_COUNT; ++f)
        if (a.found[f] && reference.found[f])
            d.push_back(cv::norm(a.p[f] - reference.p[f]));
    if ((int)d.size() < kMinCommon)
        return kInf;
    std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
    return d[d.size() / 2] / sizeOf(reference);
}

std::vector<DetectionTrack> linkTracks(std::vector<const Detection*> detections)
{
    std::stable_sort(detections.begin(), detections.end(),
                     [](const Detection* a, const Detection* b) { return a->frame < b->frame; });
    std::vector<DetectionTrack> tracks;
    for (size_t begin = 0; begin < detections.size();)
    {
        size_t end = begin;
        while (end < detections.size() && detections[end]->frame == detections[begin]->frame)
            ++end;
        const long long frame = detections[begin]->frame;
        std::vector<std::tuple<double, size_t, size_t>> pairs;  // cost, track, detection
        for (size_t t = 0; t < tracks.size(); ++t)
        {
            const Detection* last = tracks[t].detections.back();
            if (frame - last->frame > kMaxGap)
                continue;
            for (size_t d = begin; d < end; ++d)
            {
                const double cost = distance(pointsOf(*detections[d]), pointsOf(*last));
                if (cost < kGate)
                    pairs.emplace_back(cost, t, d);
            }
        }
        std::sort(pairs.begin(), pairs.end());
        std::vector<bool> track_taken(tracks.size(), false), detection_taken(end - begin, false);
        for (const auto& pr : pairs)
        {
            const size_t t = std::get<1>(pr), d = std::get<2>(pr);
            if (track_taken[t] || detection_taken[d - begin])
                continue;
            track_taken[t] = detection_taken[d - begin] = true;
            tracks[t].detections.push_back(detections[d]);
        }
        for (size_t d = begin; d < end; ++d)
            if (!detection_taken[d - begin])
                tracks.push_back({"", {detections[d]}});
        begin = end;
    }
    return tracks;
}

}  // namespace

std::vector<DetectionTrack> detectionTracks(const std::vector<Detection>& detections)
{
    std::map<std::string, DetectionTrack> by_id;
    std::vector<const Detection*> unnamed;
    for (const Detection& d : detections)
    {
        if (d.foundCount() == 0)
            continue;
        if (d.track.empty())
        {
            unnamed.push_back(&d);
            continue;
        }
        DetectionTrack& t = by_id[d.track];
        t.id = d.track;
        t.detections.push_back(&d);
    }
    std::vector<DetectionTrack> tracks;
    for (auto& item : by_id)
    {
        DetectionTrack& t = item.second;
        std::stable_sort(t.detections.begin(), t.detections.end(),
                         [](const Detection* a, const Detection* b) { return a->frame < b->frame; });
        for (size_t i = 1; i < t.detections.size(); ++i)
            if (t.detections[i]->frame == t.detections[i - 1]->frame)
                throw CliError(t.detections[i]->where + ": track " + t.id + " is also found at " +
                               t.detections[i - 1]->where + " on the same frame " +
                               std::to_string(t.detections[i]->frame));
        tracks.push_back(t);
    }
    for (DetectionTrack& t : linkTracks(unnamed))
        tracks.push_back(t);
    return tracks;
}

namespace {

// How near a track comes to a player's marks (kInf when they never meet within kMaxGap frames).
double trackCost(const DetectionTrack& track, const ScenePlayer& player)
{
    // The user's own marks first; a player marked only by tools is compared with those.
    bool any_confirmed = false;
    for (const ScenePlayerKeyframe& k : player.keyframes)
        any_confirmed = any_confirmed || !k.proposed;
    // The nearest frames in time decide: a person far from where it was marked a second ago may still be it.
    std::pair<long long, double> best(kMaxGap + 1, kInf);  // gap, cost
    for (const ScenePlayerKeyframe& k : player.keyframes)
    {
        if (any_confirmed && k.proposed)
            continue;
        for (const Detection* d : track.detections)
        {
            const long long gap = std::llabs(d->frame - k.frame);
            if (gap > kMaxGap)
                continue;
            const double cost = distance(pointsOf(*d), pointsOf(k));
            if (std::isfinite(cost))
                best = std::min(best, std::make_pair(gap, cost));
        }
    }
    return best.second;
}

bool overlaps(const DetectionTrack& a, const DetectionTrack& b)
{
    return !(a.detections.back()->frame < b.detections.front()->frame ||
             b.detections.back()->frame < a.detections.front()->frame);
}

}  // namespace

std::map<size_t, std::vector<size_t>> assignTracks(const std::vector<DetectionTrack>& tracks, const Scene& scene,
                                                   const std::vector<size_t>& players)
{
    std::map<size_t, std::vector<size_t>> out;
    std::vector<std::tuple<double, size_t, size_t>> pairs;  // cost, track, player
    for (size_t p : players)
    {
        if (p >= scene.players.size())
        {
            if (tracks.size() == 1)
                out[p].push_back(0);
            continue;
        }
        for (size_t t = 0; t < tracks.size(); ++t)
        {
            const double cost = trackCost(tracks[t], scene.players[p]);
            if (cost < kGate)
                pairs.emplace_back(cost, t, p);
        }
    }
    std::sort(pairs.begin(), pairs.end());
    std::vector<bool> taken(tracks.size(), false);
    for (const auto& pr : pairs)
    {
        const size_t t = std::get<1>(pr), p = std::get<2>(pr);
        if (taken[t])
            continue;
        bool clash = false;
        for (size_t other : out[p])
            clash = clash || overlaps(tracks[t], tracks[other]);
        if (clash)
            continue;
        taken[t] = true;
        out[p].push_back(t);
    }
    return out;
}

}  // namespace sportpose_cli
