// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "precomp.hpp"

namespace cv {
namespace sportpose {

Matx33d PinholeCamera::K() const
{
    return Matx33d(fx, 0, cx, 0, fy, cy, 0, 0, 1);
}

Matx33d PinholeCamera::R() const
{
    Matx33d camera_R_world;
    Rodrigues(rvec, camera_R_world);
    return camera_R_world;
}

Vec3d PinholeCamera::position() const
{
    return -(R().t() * tvec);
}

Vec3d PinholeCamera::toCamera(const Vec3d& world_point) const
{
    return R() * world_point + tvec;
}

Point2d PinholeCamera::project(const Vec3d& world_point) const
{
    const Vec3d p = toCamera(world_point);
    return Point2d(fx * p[0] / p[2] + cx, fy * p[1] / p[2] + cy);
}

Vec3d PinholeCamera::rayDirection(const Point2d& image_point) const
{
    const Vec3d ray_in_camera((image_point.x - cx) / fx, (image_point.y - cy) / fy, 1.0);
    return normalize(R().t() * ray_in_camera);
}

Vec3d PinholeCamera::floorPoint(const Point2d& image_point) const
{
    const Vec3d centre = position();
    const Vec3d d = rayDirection(image_point);
    // centre_z + s d_z = 0 with s > 0: the ray must descend from a camera above the floor.
    if (!(centre[2] > 0) || !(d[2] < -1e-12))
        CV_Error_(ERROR_UNSOLVABLE_GEOMETRY,
                  ("image point (%g, %g) is on or above the horizon: its ray never meets the floor", image_point.x,
                   image_point.y));
    return centre + (-centre[2] / d[2]) * d;
}

void PinholeCamera::write(FileStorage& fs) const
{
    fs << "fx" << fx << "fy" << fy << "cx" << cx << "cy" << cy << "rvec" << rvec << "tvec" << tvec;
}

static double readFinite(const FileNode& node, const char* key)
{
    const FileNode n = node[key];
    if (n.empty() || !n.isReal())
    {
        if (!n.empty() && n.isInt())
            return (double)(int)n;
        CV_Error_(Error::StsBadArg, ("camera: field '%s' is missing or not a number", key));
    }
    const double value = (double)n;
    if (!std::isfinite(value))
        CV_Error_(Error::StsBadArg, ("camera: field '%s' is not finite", key));
    return value;
}

static Vec3d readVec3(const FileNode& node, const char* key)
{
    const FileNode n = node[key];
    if (n.empty() || !n.isSeq() || n.size() != 3)
        CV_Error_(Error::StsBadArg, ("camera: field '%s' must be a sequence of 3 numbers", key));
    Vec3d v;
    for (int i = 0; i < 3; ++i)
    {
        if (!n[i].isReal() && !n[i].isInt())
            CV_Error_(Error::StsBadArg, ("camera: field '%s' must hold numbers", key));
        v[i] = (double)n[i];
        if (!std::isfinite(v[i]))
            CV_Error_(Error::StsBadArg, ("camera: field '%s' is not finite", key));
    }
    return v;
}

void PinholeCamera::read(const FileNode& node)
{
    CV_Assert(node.isMap());
    fx = readFinite(node, "fx");
    fy = readFinite(node, "fy");
    cx = readFinite(node, "cx");
    cy = readFinite(node, "cy");
    rvec = readVec3(node, "rvec");
    tvec = readVec3(node, "tvec");
    if (fx <= 0 || fy <= 0)
        CV_Error_(Error::StsOutOfRange, ("camera: focal lengths must be positive, got fx=%g fy=%g", fx, fy));
}

void write(FileStorage& fs, const String& name, const PinholeCamera& camera)
{
    fs << name << "{";
    camera.write(fs);
    fs << "}";
}

void read(const FileNode& node, PinholeCamera& camera, const PinholeCamera& default_value)
{
    if (node.empty())
        camera = default_value;
    else
        camera.read(node);
}

}  // namespace sportpose
}  // namespace cv
