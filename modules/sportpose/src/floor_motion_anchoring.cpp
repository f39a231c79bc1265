// This file is part of sportpose, a module in the style of OpenCV contrib.
// Tracked cameras: the floor's motion chained from the key-frames, the drift between two key-frames spread.
#include "precomp.hpp"

#include <map>

#include "floor_motion_camera.hpp"
#include "opencv2/sportpose/errors.hpp"
#include "opencv2/sportpose/floor_tracking.hpp"

namespace cv {
namespace sportpose {

namespace {

struct Reached
{
    PinholeCamera camera;
    int motion_frame = 0;  // the motion that reached it (from motion_frame - 1 to motion_frame)
};

class MotionChain
{
public:
    MotionChain(const std::vector<FloorMotion>& motions, int model) : motions_(motions), model_(model)
    {
    }

    int first() const { return motions_.front().frame - 1; }
    int last() const { return motions_.back().frame; }
    const FloorMotion& into(int frame) const { return motions_[(size_t)(frame - motions_.front().frame)]; }

    /* The cameras chained from @p start at frame @p from towards frame @p to (either way). At each step the
    motion's tracked points are put on the floor by the last camera, and the next camera on the model is fitted to
    where they are seen next: the model's few parameters (4 for a PTZ head) are better fixed by the points than the
    homography's 8, and where the floor has no points (far off, under the players) the model still holds. Stops
    before a motion that is not ok or a view that loses the floor. */
    std::vector<Reached> run(const PinholeCamera& start, int from, int to) const
    {
        const int step = to > from ? 1 : -1;
        std::vector<Reached> out;
        PinholeCamera c = start;
        std::map<int, Vec3d> floor_of;  // where this chain put each point followed on
        for (int g = from + step; g != to + step; g += step)
        {
            const FloorMotion& m = into(step > 0 ? g : g + 1);
            if (!m.ok)
                break;
            const std::vector<Point2f>& here = step > 0 ? m.previous_points : m.next_points;
            const std::vector<Point2f>& there = step > 0 ? m.next_points : m.previous_points;
            const bool followed = m.ids.size() == here.size();
            const Matx33d world_H_image = imageHWorldFloor(c).inv();
            std::vector<Vec3d> world;
            std::vector<Point2d> image;
            std::vector<std::pair<int, Vec3d>> born;
            for (size_t i = 0; i < here.size(); ++i)
            {
                const auto known = followed ? floor_of.find(m.ids[i]) : floor_of.end();
                if (known != floor_of.end())
                {
                    world.push_back(known->second);
                    image.push_back(there[i]);
                    continue;
                }
                const Vec3d X = world_H_image * Vec3d(here[i].x, here[i].y, 1.0);
                const Vec3d floor(X[0] / X[2], X[1] / X[2], 0.0);
                if (std::abs(X[2]) > 1e-12 && c.toCamera(floor)[2] > 0)
                {
                    world.push_back(floor);
                    image.push_back(there[i]);
                    if (followed)
                        born.emplace_back(m.ids[i], floor);
                }
            }
            try
            {
                c = fitCameraToFloorPoints(world, image, c, model_);
            }
            catch (const cv::Exception& e)
            {
                if (!isUnsolvableGeometry(e))
                    throw;
                break;
            }
            floor_of.insert(born.begin(), born.end());
            out.push_back(Reached{c, m.frame});
        }
        return out;
    }

private:
    const std::vector<FloorMotion>& motions_;
    int model_;
};

/* The fraction @p t of the way from camera @p a to camera @p b: the rotation by that fraction of the rotation
between them, the focal by that power of their ratio, the centre and principal point linearly. */
PinholeCamera between(const PinholeCamera& a, const PinholeCamera& b, double t)
{
    Vec3d omega;
    Rodrigues(b.R() * a.R().t(), omega);
    Matx33d turn;
    Rodrigues(Vec3d(t * omega), turn);
    PinholeCamera c = a;
    const Matx33d R = turn * a.R();
    const Vec3d centre = a.position() + t * (b.position() - a.position());
    Vec3d rvec;
    Rodrigues(R, rvec);
    c.rvec = rvec;
    c.tvec = -(R * centre);
    const double aspect = a.fy / a.fx;
    c.fx = a.fx * std::pow(b.fx / a.fx, t);
    c.fy = c.fx * aspect;
    c.cx = a.cx + t * (b.cx - a.cx);
    c.cy = a.cy + t * (b.cy - a.cy);
    return c;
}

// RMS distance between a motion's tracked points and their transfer from one frame to the next under two cameras.
double transferRms(const FloorMotion& m, const PinholeCamera& previous, const PinholeCamera& next)
{
    if (m.previous_points.empty())
        return std::numeric_limits<double>::quiet_NaN();
    const Matx33d H = imageHWorldFloor(next) * imageHWorldFloor(previous).inv();
    double sum = 0;
    for (size_t i = 0; i < m.previous_points.size(); ++i)
    {
        const Vec3d x = H * Vec3d(m.previous_points[i].x, m.previous_points[i].y, 1.0);
        const Point2d d(x[0] / x[2] - m.next_points[i].x, x[1] / x[2] - m.next_points[i].y);
        sum += d.dot(d);
    }
    return std::sqrt(sum / m.previous_points.size());
}

}  // namespace

std::vector<TrackedCamera> anchorFloorMotion(const KeyframeCameras& cameras, const std::vector<FloorMotion>& motions)
{
    CV_Assert(!cameras.cameras.empty());
    for (size_t i = 1; i < motions.size(); ++i)
        if (motions[i].frame != motions[0].frame + (int)i)
            CV_Error_(Error::StsBadArg, ("anchorFloorMotion: the motions must follow one another frame by frame; "
                                         "frame %d comes after %d", motions[i].frame, motions[i - 1].frame));
    if (motions.empty() || cameras.model == CAMERA_MODEL_STATIC)
        return {};
    const int model = cameras.model < 0 ? CAMERA_MODEL_FREE : cameras.model;
    const MotionChain chain(motions, model);
    std::map<int, PinholeCamera> anchors;
    for (const KeyframeCamera& k : cameras.cameras)
        if (k.frame >= chain.first() && k.frame <= chain.last())
            anchors[k.frame] = k.camera;
    if (anchors.empty())
        return {};

    std::map<int, Reached> reached;
    const auto keep = [&](const std::vector<Reached>& run, int from, int step, size_t count) {
        for (size_t i = 0; i < count; ++i)
            reached[from + step * (int)(i + 1)] = run[i];
    };
    // Before the first key-frame and after the last: one chain, nothing to close it on.
    const auto head = anchors.begin();
    const std::vector<Reached> before = chain.run(head->second, head->first, chain.first());
    keep(before, head->first, -1, before.size());
    const auto tail = std::prev(anchors.end());
    const std::vector<Reached> after = chain.run(tail->second, tail->first, chain.last());
    keep(after, tail->first, +1, after.size());
    for (auto a = anchors.begin(), b = std::next(a); b != anchors.end(); ++a, ++b)
    {
        const int gap = b->first - a->first;
        if (gap < 2)
            continue;
        const std::vector<Reached> forward = chain.run(a->second, a->first, b->first);
        const std::vector<Reached> backward = chain.run(b->second, b->first, a->first);
        if ((int)forward.size() == gap)
        {
            /* Both chains cross the gap: each frame takes the two, weighted by the inverse of their errors' spread,
            which grows with the distance from the chain's key-frame (t from the earlier one, 1 - t from the later).
            With the same error at every step this is the most likely path through both key-frames (a Brownian
            bridge): the earlier chain with its drift at the later key-frame spread in proportion to t. */
            for (int i = 0; i + 1 < gap; ++i)
            {
                const double t = double(i + 1) / gap;
                Reached r = forward[(size_t)i];
                r.camera = between(r.camera, backward[(size_t)(gap - 2 - i)].camera, t);
                reached[a->first + i + 1] = r;
            }
            continue;
        }
        // A motion in between could not be measured: each side keeps its own chain up to it.
        keep(forward, a->first, +1, forward.size());
        keep(backward, b->first, -1, std::min(backward.size(), (size_t)(gap - 1 - (int)forward.size())));
    }

    const auto cameraAt = [&](int frame) {
        const auto k = anchors.find(frame);
        if (k != anchors.end())
            return k->second;
        const auto r = reached.find(frame);
        return r != reached.end() ? r->second.camera : cameras.at(frame);
    };
    std::vector<TrackedCamera> out;
    for (const auto& kv : reached)
    {
        if (anchors.count(kv.first))
            continue;
        TrackedCamera t;
        t.frame = kv.first;
        t.camera = kv.second.camera;
        const FloorMotion& m = chain.into(kv.second.motion_frame);
        t.residual_px = transferRms(m, cameraAt(m.frame - 1), cameraAt(m.frame));
        out.push_back(t);
    }
    return out;
}

}  // namespace sportpose
}  // namespace cv
