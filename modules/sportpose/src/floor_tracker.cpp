// This file is part of sportpose, a module in the style of OpenCV contrib.
// FloorTracker: the floor's motion from frame to frame (corners, pyramidal Lucas-Kanade both ways, RANSAC).
#include "precomp.hpp"

#include <fstream>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <opencv2/videoio.hpp>

#include "opencv2/sportpose/floor_tracking.hpp"
#include "opencv2/sportpose/interlacing.hpp"

namespace cv {
namespace sportpose {

void FloorTracker::Params::write(FileStorage& fs) const
{
    fs << "max_points" << max_points << "quality_level" << quality_level << "min_distance" << min_distance
       << "window_px" << window_px << "pyramid_levels" << pyramid_levels << "max_forward_backward_px"
       << max_forward_backward_px << "ransac_threshold_px" << ransac_threshold_px << "min_inliers" << min_inliers
       << "horizon_margin" << horizon_margin << "player_margin" << player_margin << "deinterlace" << (int)deinterlace;
}

void FloorTracker::Params::read(const FileNode& node)
{
    const auto get = [&](const char* name, auto& value) {
        if (!node[name].empty())
            node[name] >> value;
    };
    get("max_points", max_points);
    get("quality_level", quality_level);
    get("min_distance", min_distance);
    get("window_px", window_px);
    get("pyramid_levels", pyramid_levels);
    get("max_forward_backward_px", max_forward_backward_px);
    get("ransac_threshold_px", ransac_threshold_px);
    get("min_inliers", min_inliers);
    get("horizon_margin", horizon_margin);
    get("player_margin", player_margin);
    if (!node["deinterlace"].empty())
        deinterlace = (int)node["deinterlace"] != 0;
}

namespace {

void checkParams(const FloorTracker::Params& p)
{
    CV_CheckGE(p.max_points, 1, "FloorTracker::Params::max_points");
    CV_CheckLE(p.max_points, 100000, "FloorTracker::Params::max_points");
    CV_Check(p.quality_level, p.quality_level > 0 && p.quality_level < 1, "FloorTracker::Params::quality_level "
                                                                          "must lie in (0, 1)");
    CV_Check(p.min_distance, p.min_distance > 0 && p.min_distance < 1, "FloorTracker::Params::min_distance must lie "
                                                                       "in (0, 1) (a fraction of the image height)");
    CV_Check(p.window_px, p.window_px >= 5 && p.window_px % 2 == 1, "FloorTracker::Params::window_px must be odd "
                                                                    "and at least 5");
    CV_CheckGE(p.pyramid_levels, 0, "FloorTracker::Params::pyramid_levels");
    CV_CheckLE(p.pyramid_levels, 8, "FloorTracker::Params::pyramid_levels");
    CV_CheckGT(p.max_forward_backward_px, 0.0, "FloorTracker::Params::max_forward_backward_px");
    CV_CheckGT(p.ransac_threshold_px, 0.0, "FloorTracker::Params::ransac_threshold_px");
    CV_CheckGE(p.min_inliers, 8, "FloorTracker::Params::min_inliers");
    CV_Check(p.horizon_margin, p.horizon_margin >= 0 && p.horizon_margin < 1, "FloorTracker::Params::horizon_margin "
                                                                              "must lie in [0, 1)");
    CV_CheckGE(p.player_margin, 0.0, "FloorTracker::Params::player_margin");
}

Mat grey(InputArray image)
{
    const Mat m = image.getMat();
    CV_CheckDepth(m.depth(), m.depth() == CV_8U, "FloorTracker: images must be 8-bit");
    if (m.channels() == 1)
        return m;
    Mat g;
    cvtColor(m, g, m.channels() == 4 ? COLOR_BGRA2GRAY : COLOR_BGR2GRAY);
    return g;
}

class FloorTrackerImpl CV_FINAL : public FloorTracker
{
public:
    explicit FloorTrackerImpl(const Params& params) { setParams(params); }

    Params getParams() const CV_OVERRIDE { return params_; }

    void setParams(const Params& params) CV_OVERRIDE
    {
        checkParams(params);
        params_ = params;
    }

    FloorMotion track(InputArray previous, InputArray next, InputArray floor_mask) const CV_OVERRIDE
    {
        const Mat a = grey(previous), b = grey(next);
        CV_CheckEQ(a.size(), b.size(), "FloorTracker::track: the two images must have the same size");
        Mat mask;
        if (!floor_mask.empty())
        {
            mask = floor_mask.getMat();
            CV_CheckEQ(mask.size(), a.size(), "FloorTracker::track: the floor mask must have the images' size");
            CV_CheckType(mask.type(), mask.type() == CV_8UC1, "FloorTracker::track: the floor mask must be 8-bit, "
                                                              "one channel");
        }
        std::vector<Point2f> start;
        std::vector<int> ids;
        int next_id = 0;
        addCorners(a, mask, start, ids, next_id);
        FloorMotion m = trackPoints(a, b, start, ids);
        m.ids.clear();
        return m;
    }

    std::vector<FloorMotion> trackVideo(const String& video, const Scene& scene, const KeyframeCameras& cameras,
                                        Vec2i frames) const CV_OVERRIDE
    {
        CV_Check(frames[0], frames[0] >= 0 && frames[1] >= frames[0], "FloorTracker::trackVideo: the frames must be "
                                                                      "first <= last, from 0");
        // A file that is not there is said so before any back-end is asked (their probes talk on stderr); FFmpeg
        // first, which reads what broadcast footage comes in, then whatever else OpenCV has.
        if (!std::ifstream(video).good())
            CV_Error(Error::StsBadArg, "video: " + video + ": no such file, or it cannot be read");
        VideoCapture capture;
        if (!capture.open(video, CAP_FFMPEG) && !capture.open(video, CAP_ANY))
            CV_Error(Error::StsBadArg, "video: " + video + ": not a video OpenCV can read");
        std::vector<FloorMotion> out;
        Mat previous, current;
        std::vector<Point2f> carried;  // the last motion's inliers, in the previous frame
        std::vector<int> carried_ids;
        int next_id = 0;
        bool fields = false;  // from the first frame that looks interlaced on
        for (int frame = 0; frame <= frames[1]; ++frame)
        {
            // Frames before the span are only demuxed and decoded, not converted.
            const bool ok = frame < frames[0] ? capture.grab() : capture.read(current);
            if (!ok || (frame >= frames[0] && current.empty()))
                CV_Error_(Error::StsBadArg, ("video: %s: ends after %d frames; the scene needs frames up to %d",
                                             video.c_str(), frame, frames[1]));
            if (frame < frames[0])
                continue;
            if (current.size() != scene.image_size)
                CV_Error_(Error::StsBadArg, ("video: %s: its frames are %dx%d, the scene's image_size is %dx%d",
                                             video.c_str(), current.cols, current.rows, scene.image_size.width,
                                             scene.image_size.height));
            Mat g = grey(current).clone();
            fields = fields || (params_.deinterlace && g.rows >= 3 && looksInterlaced(g));
            if (fields)
                keepTopField(g, g);
            if (frame > frames[0])
            {
                const Mat mask = floorTrackingMask(scene, cameras, frame - 1, params_);
                // Points followed on stay while they are on the floor region (a player may cross them).
                std::vector<Point2f> start;
                std::vector<int> ids;
                for (size_t i = 0; i < carried.size(); ++i)
                {
                    const Point p(cvRound(carried[i].x), cvRound(carried[i].y));
                    if (Rect(0, 0, mask.cols, mask.rows).contains(p) && mask.at<uchar>(p))
                    {
                        start.push_back(carried[i]);
                        ids.push_back(carried_ids[i]);
                    }
                }
                addCorners(previous, mask, start, ids, next_id);
                FloorMotion m = trackPoints(previous, g, start, ids);
                m.frame = frame;
                carried = m.next_points;
                carried_ids = m.ids;
                out.push_back(m);
            }
            previous = g;
        }
        return out;
    }

private:
    /* New corners of @p image inside @p mask, away from the points already there by the least distance, until
    there are Params::max_points; each gets a new id. */
    void addCorners(const Mat& image, const Mat& mask, std::vector<Point2f>& points, std::vector<int>& ids,
                    int& next_id) const
    {
        const int wanted = params_.max_points - (int)points.size();
        if (wanted <= 0)
            return;
        const double spacing = std::max(1.0, params_.min_distance * image.rows);
        Mat free = mask.empty() ? Mat(image.size(), CV_8U, Scalar(255)) : mask.clone();
        for (const Point2f& p : points)
            circle(free, Point(cvRound(p.x), cvRound(p.y)), (int)std::ceil(spacing), Scalar(0), FILLED);
        std::vector<Point2f> corners;
        goodFeaturesToTrack(image, corners, wanted, params_.quality_level, spacing, free);
        for (const Point2f& c : corners)
        {
            points.push_back(c);
            ids.push_back(next_id++);
        }
    }

    // The points followed into the next image both ways, and the homography that most of them agree on.
    FloorMotion trackPoints(const Mat& a, const Mat& b, const std::vector<Point2f>& start,
                            const std::vector<int>& start_ids) const
    {
        FloorMotion m;
        if ((int)start.size() < params_.min_inliers)
            return m;
        std::vector<Point2f> ahead, back;
        std::vector<uchar> ok_ahead, ok_back;
        std::vector<float> err;
        const Size window(params_.window_px, params_.window_px);
        const TermCriteria stop(TermCriteria::COUNT | TermCriteria::EPS, 30, 0.01);
        calcOpticalFlowPyrLK(a, b, start, ahead, ok_ahead, err, window, params_.pyramid_levels, stop);
        calcOpticalFlowPyrLK(b, a, ahead, back, ok_back, err, window, params_.pyramid_levels, stop);
        std::vector<Point2f> from, to;
        std::vector<int> ids;
        const Rect2f inside(0.f, 0.f, (float)a.cols - 1, (float)a.rows - 1);
        for (size_t i = 0; i < start.size(); ++i)
            if (ok_ahead[i] && ok_back[i] && inside.contains(ahead[i]) &&
                norm(back[i] - start[i]) <= params_.max_forward_backward_px)
            {
                from.push_back(start[i]);
                to.push_back(ahead[i]);
                ids.push_back(start_ids[i]);
            }
        m.tracked = (int)from.size();
        if (m.tracked < params_.min_inliers)
            return m;
        std::vector<uchar> inlier;
        const Mat H = findHomography(from, to, RANSAC, params_.ransac_threshold_px, inlier, 2000, 0.999);
        if (H.empty())
            return m;
        m.next_H_previous = Matx33d(H);
        double sum = 0;
        for (size_t i = 0; i < from.size(); ++i)
        {
            if (!inlier[i])
                continue;
            m.previous_points.push_back(from[i]);
            m.next_points.push_back(to[i]);
            m.ids.push_back(ids[i]);
            const Vec3d x = m.next_H_previous * Vec3d(from[i].x, from[i].y, 1.0);
            const Point2d d(x[0] / x[2] - to[i].x, x[1] / x[2] - to[i].y);
            sum += d.dot(d);
        }
        m.inliers = (int)m.previous_points.size();
        m.rms_px = m.inliers ? std::sqrt(sum / m.inliers) : 0.0;
        m.ok = m.inliers >= params_.min_inliers;
        return m;
    }

private:
    Params params_;
};

}  // namespace

Ptr<FloorTracker> FloorTracker::create(const FloorTracker::Params& params)
{
    return makePtr<FloorTrackerImpl>(params);
}

KeyframeCameras trackFloor(const String& video, const Scene& scene, const KeyframeCameras& cameras,
                           const FloorTracker::Params& params)
{
    CV_Assert(!cameras.cameras.empty());
    if (cameras.model == CAMERA_MODEL_STATIC)
        return cameras;
    // The scene's frames, widened to the nearest key-frame camera beyond either end so both ends are anchored.
    Vec2i span = scene.frame_range;
    int before = -1, after = -1;
    for (const KeyframeCamera& k : cameras.cameras)
    {
        if (k.frame <= span[0])
            before = k.frame;
        if (k.frame >= span[1] && after < 0)
            after = k.frame;
    }
    if (before >= 0)
        span[0] = before;
    if (after >= 0)
        span[1] = after;
    KeyframeCameras out = cameras;
    out.tracked.clear();
    if (span[1] <= span[0])
        return out;
    const std::vector<FloorMotion> motions = FloorTracker::create(params)->trackVideo(video, scene, cameras, span);
    out.tracked = anchorFloorMotion(cameras, motions);
    return out;
}

}  // namespace sportpose
}  // namespace cv
