// This file is part of sportpose. Projection clipped to the near plane and the image.
#include "clipped_projection.hpp"

#include <algorithm>

namespace sportpose_overlay {

ClippedProjection::ClippedProjection(const cv::sportpose::PinholeCamera& camera, cv::Size image_size,
                                     double margin, double near)
    : camera_(camera), camera_R_world_(camera.R()), camera_t_world_(camera.tvec), near_(near), x0_(-0.5 - margin),
      y0_(-0.5 - margin), x1_(image_size.width - 0.5 + margin), y1_(image_size.height - 0.5 + margin)
{
}

cv::Point2d ClippedProjection::pixel(const cv::Vec3d& c) const
{
    return cv::Point2d(camera_.fx * c[0] / c[2] + camera_.cx, camera_.fy * c[1] / c[2] + camera_.cy);
}

double ClippedProjection::depth(const cv::Vec3d& world) const
{
    return (camera_R_world_ * world + camera_t_world_)[2];
}

double ClippedProjection::pixelsPerMetre(const cv::Vec3d& world) const
{
    const double z = depth(world);
    return z > near_ ? camera_.fx / z : 0.0;
}

bool ClippedProjection::point(const cv::Vec3d& world, cv::Point2d& image) const
{
    const cv::Vec3d c = camera_R_world_ * world + camera_t_world_;
    if (c[2] < near_)
        return false;
    image = pixel(c);
    return image.x >= x0_ && image.x <= x1_ && image.y >= y0_ && image.y <= y1_;
}

// Liang–Barsky: keeps the part of a -> b inside [x0, x1] x [y0, y1].
bool ClippedProjection::clip2d(cv::Point2d& a, cv::Point2d& b) const
{
    const double dx = b.x - a.x, dy = b.y - a.y;
    double t0 = 0, t1 = 1;
    const double p[4] = {-dx, dx, -dy, dy};
    const double q[4] = {a.x - x0_, x1_ - a.x, a.y - y0_, y1_ - a.y};
    for (int i = 0; i < 4; ++i)
    {
        if (p[i] == 0)
        {
            if (q[i] < 0)
                return false;
            continue;
        }
        const double t = q[i] / p[i];
        if (p[i] < 0)
            t0 = std::max(t0, t);
        else
            t1 = std::min(t1, t);
        if (t0 > t1)
            return false;
    }
    const cv::Point2d a0 = a;
    a = a0 + t0 * cv::Point2d(dx, dy);
    b = a0 + t1 * cv::Point2d(dx, dy);
    return true;
}

bool ClippedProjection::segment(const cv::Vec3d& a, const cv::Vec3d& b, cv::Point2d& image_a,
                                cv::Point2d& image_b) const
{
    cv::Vec3d ca = camera_R_world_ * a + camera_t_world_, cb = camera_R_world_ * b + camera_t_world_;
    if (ca[2] < near_ && cb[2] < near_)
        return false;
    // The part in front of the near plane.
    if (ca[2] < near_)
        ca = ca + (cb - ca) * ((near_ - ca[2]) / (cb[2] - ca[2]));
    else if (cb[2] < near_)
        cb = cb + (ca - cb) * ((near_ - cb[2]) / (ca[2] - cb[2]));
    image_a = pixel(ca);
    image_b = pixel(cb);
    return clip2d(image_a, image_b);
}

}  // namespace sportpose_overlay
