// This file is part of sportpose. The orbit 3D view (see orbit_view.hpp).
#include "orbit_view.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/calib3d.hpp>
#include <opencv2/highgui.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/sportpose/body_model.hpp>

#include "frame_view.hpp"

namespace sportpose_annotate {

using namespace cv::sportpose;

void OrbitView::handleMouse(int event, int x, int y, int flags)
{
    const cv::Point p(x, y);
    switch (event)
    {
    case cv::EVENT_LBUTTONDOWN:
        dragging_ = true;
        drag_kind_ = (flags & cv::EVENT_FLAG_SHIFTKEY) ? 3 : 1;
        break;
    case cv::EVENT_RBUTTONDOWN:
        dragging_ = true;
        drag_kind_ = 2;
        break;
    case cv::EVENT_MBUTTONDOWN:
        dragging_ = true;
        drag_kind_ = 3;
        break;
    case cv::EVENT_LBUTTONUP:
    case cv::EVENT_RBUTTONUP:
    case cv::EVENT_MBUTTONUP:
        dragging_ = false;
        break;
    case cv::EVENT_MOUSEWHEEL:
        distance_ *= cv::getMouseWheelDelta(flags) > 0 ? 0.9 : 1.0 / 0.9;
        break;
    case cv::EVENT_MOUSEMOVE:
        if (dragging_)
        {
            const cv::Point d = p - last_;
            if (drag_kind_ == 1)
            {
                azimuth_ -= d.x * 0.01;
                elevation_ = std::max(2 * CV_PI / 180, std::min(89 * CV_PI / 180, elevation_ + d.y * 0.01));
            }
            else if (drag_kind_ == 2)
                distance_ = std::max(0.5, distance_ * std::exp(d.y * 0.01));
            else
            {
                // Pan along the floor, in the directions the view's right and forward have on the floor.
                const double k = distance_ / size_.width;
                const cv::Vec3d right(-std::sin(azimuth_), std::cos(azimuth_), 0);
                const cv::Vec3d towards(-std::cos(azimuth_), -std::sin(azimuth_), 0);
                target_ += -d.x * k * right + d.y * k * towards;
            }
        }
        break;
    default:
        break;
    }
    last_ = p;
}

PinholeCamera OrbitView::camera() const
{
    const cv::Vec3d eye = target_ + distance_ * cv::Vec3d(std::cos(elevation_) * std::cos(azimuth_),
                                                          std::cos(elevation_) * std::sin(azimuth_),
                                                          std::sin(elevation_));
    const cv::Vec3d forward = cv::normalize(target_ - eye);
    const cv::Vec3d right = cv::normalize(forward.cross(cv::Vec3d(0, 0, 1)));
    const cv::Vec3d down = forward.cross(right);
    const cv::Matx33d camera_R_world(right[0], right[1], right[2], down[0], down[1], down[2], forward[0], forward[1],
                                     forward[2]);
    PinholeCamera c;
    c.fx = c.fy = 0.9 * size_.width;
    c.cx = (size_.width - 1) / 2.0;
    c.cy = (size_.height - 1) / 2.0;
    cv::Rodrigues(camera_R_world, c.rvec);
    c.tvec = -(camera_R_world * eye);
    return c;
}

void OrbitView::place(const Reconstruction& r, int frame)
{
    // Look at the floor rectangle when there is one, else at the players of this frame.
    std::vector<cv::Vec3d> points = r.world_corners;
    if (points.empty())
        for (const ReconstructionPlayer& p : r.players)
            for (const ReconstructionPlayerFrame& f : p.frames)
                if (f.frame == frame && !f.joints.empty())
                    points.push_back(f.joints[FEATURE_PELVIS]);
    if (points.empty())
        return;
    cv::Vec3d centre(0, 0, 0);
    for (const cv::Vec3d& p : points)
        centre += p * (1.0 / points.size());
    double radius = 3;
    for (const cv::Vec3d& p : points)
        radius = std::max(radius, cv::norm(p - centre));
    target_ = cv::Vec3d(centre[0], centre[1], 0);
    distance_ = 2.2 * radius;
    placed_ = true;
}

namespace {
// A segment clipped to the part in front of the view (z > near), projected; false when nothing is left.
bool projectSegment(const PinholeCamera& camera, cv::Vec3d a, cv::Vec3d b, cv::Point& pa, cv::Point& pb)
{
    const double near = 0.05;
    const cv::Vec3d ca = camera.toCamera(a), cb = camera.toCamera(b);
    if (ca[2] < near && cb[2] < near)
        return false;
    if (ca[2] < near || cb[2] < near)
    {
        const double t = (near - ca[2]) / (cb[2] - ca[2]);
        const cv::Vec3d m = a + t * (b - a);
        (ca[2] < near ? a : b) = m;
    }
    const cv::Point2d qa = camera.project(a), qb = camera.project(b);
    const double lim = 1e5;  // keeps cv::line's integer arithmetic away from overflow
    if (std::abs(qa.x) > lim || std::abs(qa.y) > lim || std::abs(qb.x) > lim || std::abs(qb.y) > lim)
        return false;
    pa = cv::Point(cvRound(qa.x), cvRound(qa.y));
    pb = cv::Point(cvRound(qb.x), cvRound(qb.y));
    return true;
}
}  // namespace

cv::Mat OrbitView::render(const Reconstruction& r, bool ok, int frame)
{
    if (!placed_ && ok)
        place(r, frame);
    cv::Mat img(size_, CV_8UC3, cv::Scalar(40, 32, 28));
    const PinholeCamera view = camera();
    auto seg = [&](const cv::Vec3d& a, const cv::Vec3d& b, const cv::Scalar& colour, int thickness) {
        cv::Point pa, pb;
        if (projectSegment(view, a, b, pa, pb))
            cv::line(img, pa, pb, colour, thickness, cv::LINE_AA);
    };
    // Floor grid, 1 m, around the target; the world axes at the origin (X red, Y green, Z blue).
    const int half = static_cast<int>(std::ceil(std::max(10.0, distance_)));
    const double cx = std::round(target_[0]), cy = std::round(target_[1]);
    for (int i = -half; i <= half; ++i)
    {
        const cv::Scalar c = i % 5 == 0 ? cv::Scalar(90, 90, 90) : cv::Scalar(60, 60, 60);
        seg({cx + i, cy - half, 0}, {cx + i, cy + half, 0}, c, 1);
        seg({cx - half, cy + i, 0}, {cx + half, cy + i, 0}, c, 1);
    }
    seg({0, 0, 0}, {1, 0, 0}, cv::Scalar(0, 0, 255), 2);
    seg({0, 0, 0}, {0, 1, 0}, cv::Scalar(0, 255, 0), 2);
    seg({0, 0, 0}, {0, 0, 1}, cv::Scalar(255, 0, 0), 2);
    if (ok)
    {
        for (size_t i = 0; i < r.world_corners.size(); ++i)
            seg(r.world_corners[i], r.world_corners[(i + 1) % r.world_corners.size()], cv::Scalar(255, 255, 0), 2);
        // The video camera at this frame: its centre and a small frustum, so the viewing rays can be imagined.
        for (const ReconstructionCamera& rc : r.cameras)
        {
            if (rc.frame != frame)
                continue;
            const cv::Vec3d centre = rc.camera.position();
            const cv::Matx33d world_R_camera = rc.camera.R().t();
            const double w = rc.camera.cx / rc.camera.fx, h = rc.camera.cy / rc.camera.fy, s = 1.5;
            const cv::Vec3d corners[4] = {world_R_camera * cv::Vec3d(-w, -h, 1) * s, world_R_camera * cv::Vec3d(w, -h, 1) * s,
                                          world_R_camera * cv::Vec3d(w, h, 1) * s, world_R_camera * cv::Vec3d(-w, h, 1) * s};
            for (int k = 0; k < 4; ++k)
            {
                seg(centre, centre + corners[k], cv::Scalar(200, 200, 255), 1);
                seg(centre + corners[k], centre + corners[(k + 1) % 4], cv::Scalar(200, 200, 255), 1);
            }
        }
        for (size_t p = 0; p < r.players.size(); ++p)
            for (const ReconstructionPlayerFrame& f : r.players[p].frames)
            {
                if (f.frame != frame || f.joints.size() != FEATURE_COUNT)
                    continue;
                const cv::Scalar colour = trackColour(static_cast<int>(p));
                for (const auto& bone : skeletonBones())
                    seg(f.joints[bone.first], f.joints[bone.second], colour, 2);
                // Shadow on the floor: the horizontal placement at a glance.
                for (const auto& bone : skeletonBones())
                {
                    const cv::Vec3d a = f.joints[bone.first], b = f.joints[bone.second];
                    seg({a[0], a[1], 0}, {b[0], b[1], 0}, cv::Scalar(20, 20, 20), 1);
                }
                cv::Point pa, pb;
                if (projectSegment(view, f.joints[FEATURE_HEAD], f.joints[FEATURE_HEAD], pa, pb))
                    cv::putText(img, r.players[p].id + (f.keyframe ? " (key)" : ""), pa + cv::Point(6, -6),
                                cv::FONT_HERSHEY_SIMPLEX, 0.45, colour, 1, cv::LINE_AA);
            }
        for (const ReconstructionBall& ball : r.balls)
            for (const ReconstructionBallFrame& f : ball.frames)
                if (f.frame == frame)
                {
                    cv::Point pa, pb;
                    if (projectSegment(view, f.position, f.position, pa, pb))
                        cv::circle(img, pa, 4, cv::Scalar(0, 140, 255), cv::FILLED, cv::LINE_AA);
                    seg(f.position, {f.position[0], f.position[1], 0}, cv::Scalar(0, 100, 180), 1);
                }
    }
    cv::putText(img, ok ? cv::format("frame %d   left drag: orbit  right drag/wheel: zoom  shift+drag: pan", frame)
                        : std::string("no fit yet"),
                cv::Point(8, size_.height - 10), cv::FONT_HERSHEY_SIMPLEX, 0.42, cv::Scalar(200, 200, 200), 1,
                cv::LINE_AA);
    return img;
}

}  // namespace sportpose_annotate
