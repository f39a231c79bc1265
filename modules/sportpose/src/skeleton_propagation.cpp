// This file is part of sportpose, a module in the style of OpenCV contrib.
// propagateSkeleton(): the joints of a skeleton carried frame by frame, the trunk as one rigid body, each limb
// segment turned about its parent joint until its own texture matches.
#include "precomp.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "opencv2/sportpose/keypoint_propagation.hpp"

#include "limb_turn_search.hpp"
#include "point_tracking.hpp"

namespace cv {
namespace sportpose {

using namespace detail;

namespace {

std::vector<Vec2i> checkedBones(InputArray bones_, int n)
{
    std::vector<Vec2i> bones;
    const Mat bones_mat = bones_.getMat();
    if (!bones_mat.empty())
    {
        const int nb = bones_mat.checkVector(2, CV_32S);
        if (nb < 0)
            CV_Error(Error::StsBadArg, "propagateSkeleton: bones must be a vector of Vec2i");
        bones_mat.reshape(2, nb).copyTo(bones);
    }
    for (const Vec2i& b : bones)
        if (b[0] < 0 || b[1] < 0 || b[0] >= n || b[1] >= n || b[0] == b[1])
            CV_Error_(Error::StsOutOfRange, ("propagateSkeleton: bone (%d, %d) does not join two of the %d points",
                                             b[0], b[1], n));
    return bones;
}

/* The limb segments, parents first: a bone (a, b) whose joint b is the second joint of no other bone and the first
of at most one (it ends a chain), and whose joint a is in another bone too (the chain hangs from something). Every
other joint in a bone belongs to the trunk; a joint in no bone is tracked alone. */
struct SkeletonLayout
{
    std::vector<int> limbs;      // indices into the bones
    std::vector<bool> limb_end;  // per joint: the far joint of a limb segment
    std::vector<bool> trunk;     // per joint: in a bone, not a limb segment's far joint
};

SkeletonLayout skeletonLayout(const std::vector<Vec2i>& bones, int n)
{
    std::vector<int> first_of(n, 0), second_of(n, 0), degree(n, 0);
    for (const Vec2i& b : bones)
        first_of[b[0]]++, second_of[b[1]]++, degree[b[0]]++, degree[b[1]]++;
    std::vector<int> pending;
    for (size_t b = 0; b < bones.size(); ++b)
        if (second_of[bones[b][1]] == 1 && first_of[bones[b][1]] <= 1 && degree[bones[b][0]] >= 2)
            pending.push_back((int)b);
    SkeletonLayout layout;
    layout.limb_end.assign(n, false);
    // Parents first: a segment is taken once no pending segment ends at its parent joint.
    while (!pending.empty())
    {
        bool taken = false;
        for (size_t c = 0; c < pending.size(); ++c)
        {
            bool parent_pending = false;
            for (int o : pending)
                parent_pending = parent_pending || bones[o][1] == bones[pending[c]][0];
            if (parent_pending)
                continue;
            layout.limbs.push_back(pending[c]);
            layout.limb_end[bones[pending[c]][1]] = true;
            pending.erase(pending.begin() + c);
            taken = true;
            break;
        }
        if (!taken)
            break;  // a cycle of segments: left to the trunk's placement
    }
    layout.trunk.assign(n, false);
    for (int i = 0; i < n; ++i)
        layout.trunk[i] = degree[i] > 0 && !layout.limb_end[i];
    return layout;
}

// Where each joint is, whether it is still carried, its largest disagreement so far, and its motion over the last
// frame: where the tracker starts looking on the next (a swinging limb moves tens of pixels a frame, about as
// much as on the frame before).
struct CarryState
{
    std::vector<Point2f> at;
    std::vector<uchar> live;
    std::vector<float> errors;
    std::vector<Point2f> velocity;
};

/* The points tracked from one frame to the next: the live joints, `samples_per_bone` samples along every bone
whose joints are live, and a grid over the trunk (the convex hull of its live joints, shrunk by a sixth so that it
stays inside the body). */
struct FrameTracks
{
    std::vector<Point2f> from, guess;
    std::vector<int> joint_at, samples_at;
    size_t trunk_at = 0;
    std::vector<Point2f> trunk_hull;  // the convex hull of the trunk's live joints; empty without a trunk
    TrackStep step;
};

void addTrunkGrid(const CarryState& s, const SkeletonLayout& layout, FrameTracks& t)
{
    std::vector<Point2f> joints;
    Point2f mean_velocity(0, 0);
    for (size_t i = 0; i < s.at.size(); ++i)
        if (s.live[i] && layout.trunk[i])
            joints.push_back(s.at[i]), mean_velocity += s.velocity[i];
    if (joints.size() < 3)
        return;
    mean_velocity *= 1.f / joints.size();
    std::vector<Point2f> hull;
    convexHull(joints, hull);
    Point2f centre(0, 0);
    for (const Point2f& h : hull)
        centre += h * (1.f / hull.size());
    t.trunk_hull = hull;
    for (Point2f& h : hull)
        h = centre + (h - centre) * 0.85f;
    const Rect2f box = boundingRect(hull);
    // About six points across the hull's narrower side, no closer than the tracker's smallest useful spacing.
    const float spacing = std::max(3.f, std::min(box.width, box.height) / 6);
    for (float y = box.y; y <= box.y + box.height; y += spacing)
        for (float x = box.x; x <= box.x + box.width; x += spacing)
            if (pointPolygonTest(hull, Point2f(x, y), false) >= 0)
            {
                t.from.emplace_back(x, y);
                t.guess.push_back(t.from.back() + mean_velocity);
            }
}

FrameTracks trackFrame(const std::vector<Mat>& previous, const std::vector<Mat>& next, const CarryState& s,
                       const std::vector<Vec2i>& bones, const SkeletonLayout& layout, const Size& size,
                       const KeypointPropagationParams& params)
{
    const int n = (int)s.at.size(), k = params.samples_per_bone;
    FrameTracks t;
    t.joint_at.assign(n, -1);
    for (int i = 0; i < n; ++i)
        if (s.live[i])
        {
            t.joint_at[i] = (int)t.from.size();
            t.from.push_back(s.at[i]);
            t.guess.push_back(s.at[i] + s.velocity[i]);
        }
    t.samples_at.assign(bones.size(), -1);
    for (size_t b = 0; b < bones.size(); ++b)
        if (s.live[bones[b][0]] && s.live[bones[b][1]])
        {
            t.samples_at[b] = (int)t.from.size();
            for (int j = 1; j <= k; ++j)
            {
                const float w = (float)j / (float)(k + 1);
                t.from.push_back(s.at[bones[b][0]] + (s.at[bones[b][1]] - s.at[bones[b][0]]) * w);
                t.guess.push_back(t.from.back() + s.velocity[bones[b][0]] * (1 - w) + s.velocity[bones[b][1]] * w);
            }
        }
    t.trunk_at = t.from.size();
    addTrunkGrid(s, layout, t);
    t.step = trackStep(previous, next, t.from, size, params, &t.guess);
    return t;
}

// Each bone's rotation, scale and shift from its tracked points (least median of squares), and where it puts its
// two joints; a bone whose points disagree with it by more than `max_bone_residual_px` places nothing.
std::vector<std::vector<Point2f>> boneVotes(const FrameTracks& t, const std::vector<Vec2i>& bones, int n,
                                            const KeypointPropagationParams& params)
{
    std::vector<std::vector<Point2f>> placed(n);
    for (size_t b = 0; b < bones.size(); ++b)
    {
        if (t.samples_at[b] < 0)
            continue;
        std::vector<Point2f> src, dst;
        auto add = [&](int at) {
            if (at >= 0 && t.step.ok[at])
            {
                src.push_back(t.from[at]);
                dst.push_back(t.step.to[at]);
            }
        };
        add(t.joint_at[bones[b][0]]);
        add(t.joint_at[bones[b][1]]);
        for (int s = 0; s < params.samples_per_bone; ++s)
            add(t.samples_at[b] + s);
        if (src.size() < 3)
            continue;  // two points always fit: no evidence that the bone moved rigidly
        const Mat M = estimateAffinePartial2D(src, dst, noArray(), LMEDS);
        if (M.empty())
            continue;
        std::vector<Point2f> moved;
        transform(src, moved, M);
        std::vector<double> residuals;
        for (size_t i = 0; i < src.size(); ++i)
            residuals.push_back(norm(moved[i] - dst[i]));
        std::nth_element(residuals.begin(), residuals.begin() + residuals.size() / 2, residuals.end());
        if (residuals[residuals.size() / 2] > params.max_bone_residual_px)
            continue;
        std::vector<Point2f> ends = {t.from[t.joint_at[bones[b][0]]], t.from[t.joint_at[bones[b][1]]]}, ends_moved;
        transform(ends, ends_moved, M);
        placed[bones[b][0]].push_back(ends_moved[0]);
        placed[bones[b][1]].push_back(ends_moved[1]);
    }
    return placed;
}

// The trunk's rotation, scale and shift from its grid (RANSAC within `trunk_inlier_px`: a limb passing in front
// moves otherwise); empty when fewer than half the grid's points agree on one.
Mat trunkMotion(const FrameTracks& t, const KeypointPropagationParams& params)
{
    const size_t grid = t.from.size() - t.trunk_at;
    if (grid < 6)
        return Mat();
    std::vector<Point2f> src, dst;
    for (size_t i = t.trunk_at; i < t.from.size(); ++i)
        if (t.step.ok[i])
            src.push_back(t.from[i]), dst.push_back(t.step.to[i]);
    if (src.size() < 6)
        return Mat();
    std::vector<uchar> inliers;
    Mat M = estimateAffinePartial2D(src, dst, inliers, RANSAC, params.trunk_inlier_px);
    if (M.empty() || (size_t)countNonZero(inliers) * 2 < grid)
        return Mat();
    return M;
}

Point2f moved(const Mat& M, const Point2f& p)
{
    return Point2f((float)(M.at<double>(0, 0) * p.x + M.at<double>(0, 1) * p.y + M.at<double>(0, 2)),
                   (float)(M.at<double>(1, 0) * p.x + M.at<double>(1, 1) * p.y + M.at<double>(1, 2)));
}

/* Every live joint placed on the next frame: a trunk joint by the trunk's motion where it was measured; otherwise
where its own track and the bones that carry it agree (their median; its own track counts only within
`max_forward_backward_px` of its bones' mean, else it slid onto the background). A joint nothing places is
dropped. */
void placeJoints(const FrameTracks& t, const std::vector<std::vector<Point2f>>& votes, const Mat& trunk,
                 const SkeletonLayout& layout, const Size& size, const KeypointPropagationParams& params,
                 CarryState& s)
{
    for (size_t i = 0; i < s.at.size(); ++i)
    {
        if (!s.live[i])
            continue;
        const int at = t.joint_at[i];
        Point2f to;
        if (!trunk.empty() && layout.trunk[i])
            to = moved(trunk, s.at[i]);
        else
        {
            std::vector<Point2f> v = votes[i];
            if (!v.empty() && t.step.ok[at])
            {
                Point2f mean(0, 0);
                for (const Point2f& p : v)
                    mean += p * (1.f / v.size());
                const float gap = (float)norm(t.step.to[at] - mean);
                s.errors[i] = std::max(s.errors[i], gap);
                if (gap <= params.max_forward_backward_px)
                    v.push_back(t.step.to[at]);
            }
            else if (t.step.ok[at])
                v.push_back(t.step.to[at]);
            if (v.empty())
            {
                s.live[i] = 0;
                continue;
            }
            std::vector<float> xs, ys;
            for (const Point2f& p : v)
                xs.push_back(p.x), ys.push_back(p.y);
            std::nth_element(xs.begin(), xs.begin() + xs.size() / 2, xs.end());
            std::nth_element(ys.begin(), ys.begin() + ys.size() / 2, ys.end());
            to = Point2f(xs[xs.size() / 2], ys[ys.size() / 2]);
        }
        if (!insideImage(to, size))
        {
            s.live[i] = 0;
            continue;
        }
        s.velocity[i] = to - s.at[i];
        s.at[i] = to;
    }
}

/* Each limb segment, parents first, turned about where its parent joint now is until its strip matches the strip
on the frame before and on the first frame (which keeps it from drifting); its far joint goes to the segment's
end. The far joint is dropped where the best match is not clearly better than a wrong turn (the best cost above
`max_limb_cost_ratio` of the median cost of the turns searched: the segment is hidden, or has no texture of its
own). A segment too short for a strip, or whose parent was lost, keeps its far joint's own placement. */
struct LimbTemplates
{
    std::vector<LimbStrip> first;  // per bone: its strip on the first frame
    std::vector<int> turned;       // per bone: the frames on which it was turned
    std::vector<int> with_trunk;   // per bone: those on which it lay over the trunk and moved with it
    std::vector<int> on_its_own;   // per bone: those on which it moved otherwise than the trunk
};

// A limb segment whose far joint goes within this of where the trunk's motion puts it moved with the trunk,
// pixels (about the precision of either placement).
constexpr double kWithTrunkPx = 1.0;

void turnLimbs(const LimbSearchFrame& previous, const LimbSearchFrame& next, const CarryState& before,
               const FrameTracks& t, const std::vector<Vec2i>& bones, const SkeletonLayout& layout,
               LimbTemplates& kept, const Mat& trunk, std::vector<double>& turn_rate, const Size& size,
               const KeypointPropagationParams& params, CarryState& s)
{
    for (int b : layout.limbs)
    {
        const int a = bones[b][0], c = bones[b][1];
        if (!before.live[a] || !before.live[c] || !s.live[a])
            continue;
        const LimbStrip strip = limbStrip(previous, before.at[a], before.at[c], params.limb_strip_half_width);
        if (!strip.valid())
            continue;
        std::vector<const LimbStrip*> templates = {&strip};
        if (kept.first[b].valid())
            templates.push_back(&kept.first[b]);
        const LimbTurn found =
            searchLimbTurn(templates, next, s.at[a], strip.direction + turn_rate[b], strip.length);
        if (!(found.cost <= params.max_limb_cost_ratio * found.typical) || !insideImage(found.child, size))
        {
            s.live[c] = 0;
            continue;
        }
        kept.turned[b]++;
        if (!trunk.empty())
        {
            const bool over_trunk = !t.trunk_hull.empty() &&
                                    pointPolygonTest(t.trunk_hull, (before.at[a] + before.at[c]) * 0.5f, false) >= 0;
            if (norm(found.child - moved(trunk, before.at[c])) >= kWithTrunkPx)
                kept.on_its_own[b]++;
            else if (over_trunk)
                kept.with_trunk[b]++;
        }
        const int own = t.joint_at[c];
        if (own >= 0 && t.step.ok[own])
            s.errors[c] = std::max(s.errors[c], (float)norm(t.step.to[own] - found.child));
        turn_rate[b] = found.direction - strip.direction;
        s.velocity[c] = found.child - before.at[c];
        s.at[c] = found.child;
        s.live[c] = 1;  // the segment carries it where its own track and votes lost it
    }
}

/* A limb segment that lay over the trunk and moved with it on every frame of a run of three or more, while some
other segment moved on its own, cannot be told from the trunk behind it (an arm on the far side of the body): its
far joint is dropped, and the joints hanging from it, which were turned about it. A body whose limbs all move with
the trunk (standing still) keeps them, and so does a shorter run (a swinging limb is still for a frame or two at
the end of its swing). */
void dropLimbsHiddenByTheTrunk(const std::vector<Vec2i>& bones, const SkeletonLayout& layout,
                               const LimbTemplates& kept, int frames, CarryState& s)
{
    if (frames < 3)
        return;
    bool some_limb_moved = false;
    for (int b : layout.limbs)
        some_limb_moved = some_limb_moved || kept.on_its_own[b] > 0;
    if (!some_limb_moved)
        return;
    std::vector<bool> hidden(s.at.size(), false);
    for (int b : layout.limbs)  // parents first
    {
        const int a = bones[b][0], c = bones[b][1];
        hidden[c] = hidden[a] || (kept.turned[b] == frames && kept.with_trunk[b] == frames);
        if (hidden[c])
            s.live[c] = 0;
    }
}

/* Where the limb search may read on the frame after `s`: around the live joints where they were and where their
motion takes them, as far again as the longest limb segment reaches (it turns about its parent joint), with 16
pixels for what the motion gets wrong. */
Rect limbSearchRegion(const CarryState& s, const std::vector<Vec2i>& bones, const SkeletonLayout& layout)
{
    std::vector<Point2f> seen;
    for (size_t i = 0; i < s.at.size(); ++i)
        if (s.live[i])
            seen.push_back(s.at[i]), seen.push_back(s.at[i] + s.velocity[i]);
    if (seen.empty())
        return Rect();
    double reach = 0;
    for (int b : layout.limbs)
        reach = std::max(reach, norm(s.at[bones[b][1]] - s.at[bones[b][0]]));
    const int margin = (int)std::ceil(reach) + 16;
    const Rect box = boundingRect(seen);
    return Rect(box.tl() - Point(margin, margin), box.size() + Size(2 * margin, 2 * margin));
}

}  // namespace

void propagateSkeleton(InputArrayOfArrays frames_, InputArray points_, InputArray bones_, OutputArray carried_,
                       OutputArray status_, OutputArray errors_, const KeypointPropagationParams& params)
{
    const PropagationInputs in = checkedPropagationInputs(frames_, points_, params, "propagateSkeleton");
    const int n = (int)in.points.size();
    const std::vector<Vec2i> bones = checkedBones(bones_, n);
    const SkeletonLayout layout = skeletonLayout(bones, n);
    const Size size = in.frames[0].size();
    CarryState s{in.points, std::vector<uchar>(n, 1), std::vector<float>(n, 0.f),
                 std::vector<Point2f>(n, Point2f(0, 0))};
    for (int i = 0; i < n; ++i)
        if (!insideImage(in.points[i], size))
            s.live[i] = 0;
    const Mat first = greyFrame(in.frames[0]);
    std::vector<Mat> previous = trackerPyramid(first, params);
    LimbSearchFrame previous_grey = limbSearchFrame(first, limbSearchRegion(s, bones, layout));
    LimbTemplates kept;
    kept.first.resize(bones.size());
    kept.turned.assign(bones.size(), 0);
    kept.with_trunk.assign(bones.size(), 0);
    kept.on_its_own.assign(bones.size(), 0);
    for (int b : layout.limbs)
        if (s.live[bones[b][0]] && s.live[bones[b][1]])
            kept.first[b] = limbStrip(previous_grey, in.points[bones[b][0]], in.points[bones[b][1]],
                                      params.limb_strip_half_width);
    std::vector<double> turn_rate(bones.size(), 0.0);
    for (size_t f = 1; f < in.frames.size(); ++f)
    {
        const Mat grey = greyFrame(in.frames[f]);
        std::vector<Mat> next = trackerPyramid(grey, params);
        LimbSearchFrame next_grey = limbSearchFrame(grey, limbSearchRegion(s, bones, layout));
        const CarryState before = s;
        const FrameTracks tracks = trackFrame(previous, next, s, bones, layout, size, params);
        const std::vector<std::vector<Point2f>> votes = boneVotes(tracks, bones, n, params);
        const Mat trunk = trunkMotion(tracks, params);
        placeJoints(tracks, votes, trunk, layout, size, params, s);
        turnLimbs(previous_grey, next_grey, before, tracks, bones, layout, kept, trunk, turn_rate, size, params, s);
        previous.swap(next);
        previous_grey = std::move(next_grey);
    }
    dropLimbsHiddenByTheTrunk(bones, layout, kept, (int)in.frames.size() - 1, s);
    for (int i = 0; i < n; ++i)
        if (!s.live[i])
            s.errors[i] = -1.f;
    writePropagationOutputs(s.at, s.live, s.errors, carried_, status_, errors_);
}

}  // namespace sportpose
}  // namespace cv
