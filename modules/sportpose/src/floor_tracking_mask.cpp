// This file is part of sportpose, a module in the style of OpenCV contrib.
// Where the floor of a frame may be tracked: below the horizon, away from the players and balls.
#include "precomp.hpp"

#include <opencv2/imgproc.hpp>

#include "opencv2/sportpose/floor_tracking.hpp"

namespace cv {
namespace sportpose {

namespace {

// The bounding box of points (cv::Rect's union drops a box of zero size, which a single point is).
Rect2d boundingBox(const std::vector<Point2d>& points)
{
    if (points.empty())
        return Rect2d();
    Point2d lo = points[0], hi = points[0];
    for (const Point2d& p : points)
    {
        lo = Point2d(std::min(lo.x, p.x), std::min(lo.y, p.y));
        hi = Point2d(std::max(hi.x, p.x), std::max(hi.y, p.y));
    }
    return Rect2d(lo, hi);
}

// The bounding box of what is marked at one key-frame of a player.
Rect2d markedBox(const ScenePlayerKeyframe& k)
{
    std::vector<Point2d> marked;
    for (size_t i = 0; i < k.keypoints.size(); ++i)
        if (i < k.marked.size() && k.marked[i])
            marked.push_back(k.keypoints[i]);
    return boundingBox(marked);
}

Rect2d blend(const Rect2d& a, const Rect2d& b, double t)
{
    return Rect2d(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y), a.width + t * (b.width - a.width),
                  a.height + t * (b.height - a.height));
}

/* A track's box at @p frame: the marks of the key-frames on either side interpolated, the end ones held. The
key-frames are the (frame, box) pairs with a box; none gives an empty box. */
Rect2d boxAt(const std::vector<std::pair<int, Rect2d>>& keys, int frame)
{
    if (keys.empty())
        return Rect2d();
    const auto after = std::lower_bound(keys.begin(), keys.end(), frame,
                                        [](const std::pair<int, Rect2d>& k, int f) { return k.first < f; });
    if (after == keys.begin())
        return after->second;
    if (after == keys.end())
        return keys.back().second;
    const auto before = after - 1;
    return blend(before->second, after->second, double(frame - before->first) / (after->first - before->first));
}

void maskOut(Mat& mask, Rect2d box, double margin)
{
    // A lone point (a ball, one mark) still hides a body: at least a twentieth of the image height each side.
    const double grow = std::max(margin * box.height, 0.05 * mask.rows);
    box = Rect2d(box.x - grow, box.y - grow, box.width + 2 * grow, box.height + 2 * grow);
    const Rect r = Rect(Point((int)std::floor(box.x), (int)std::floor(box.y)),
                        Point((int)std::ceil(box.x + box.width) + 1, (int)std::ceil(box.y + box.height) + 1)) &
                   Rect(0, 0, mask.cols, mask.rows);
    if (r.area() > 0)
        mask(r).setTo(0);
}

}  // namespace

Mat floorTrackingMask(const Scene& scene, const KeyframeCameras& cameras, int frame, const FloorTracker::Params& params)
{
    CV_CheckGT(scene.image_size.area(), 0, "floorTrackingMask: the scene has no image size");
    Mat mask(scene.image_size, CV_8U, Scalar(0));
    // Below the horizon by the margin, row by row: a u + b v + c > margin on a half-plane of each row.
    const Vec3d l = horizonLine(cameras.at(frame));
    const double margin = params.horizon_margin * scene.image_size.height;
    for (int v = 0; v < mask.rows; ++v)
    {
        const double rest = l[1] * v + l[2] - margin;  // a u + rest > 0
        int lo = 0, hi = mask.cols;                    // the columns [lo, hi) that qualify
        if (std::abs(l[0]) < 1e-12)
            hi = rest > 0 ? mask.cols : 0;
        else if (l[0] > 0)
            lo = (int)std::max(0.0, std::min((double)mask.cols, std::floor(-rest / l[0]) + 1));
        else
            hi = (int)std::max(0.0, std::min((double)mask.cols, std::ceil(-rest / l[0])));
        if (hi > lo)
            mask.row(v).colRange(lo, hi).setTo(255);
    }
    for (const ScenePlayer& p : scene.players)
    {
        std::vector<std::pair<int, Rect2d>> keys;
        for (const ScenePlayerKeyframe& k : p.keyframes)
            if (k.markedCount() > 0)
                keys.emplace_back(k.frame, markedBox(k));
        if (!keys.empty())
            maskOut(mask, boxAt(keys, frame), params.player_margin);
    }
    for (const SceneBall& b : scene.balls)
    {
        std::vector<std::pair<int, Rect2d>> keys;
        for (const SceneBallKeyframe& k : b.keyframes)
            keys.emplace_back(k.frame, boundingBox({k.image, k.has_ground ? k.ground : k.image}));
        if (!keys.empty())
            maskOut(mask, boxAt(keys, frame), params.player_margin);
    }
    return mask;
}

}  // namespace sportpose
}  // namespace cv
