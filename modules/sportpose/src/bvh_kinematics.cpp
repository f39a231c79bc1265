// This file is part of sportpose, a module in the style of OpenCV contrib.
// BVH forward kinematics: translation (OFFSET or position channels), then rotations in channel order.
#include "precomp.hpp"

#include "opencv2/sportpose/bvh.hpp"

namespace cv {
namespace sportpose {

namespace {

Matx33d axisRotation(int axis, double degrees)
{
    const double a = degrees * CV_PI / 180.0, c = std::cos(a), s = std::sin(a);
    switch (axis)
    {
    case 0: return Matx33d(1, 0, 0, 0, c, -s, 0, s, c);
    case 1: return Matx33d(c, 0, s, 0, 1, 0, -s, 0, c);
    default: return Matx33d(c, -s, 0, s, c, 0, 0, 0, 1);
    }
}

void checkFrame(const BvhClip& clip, int frame)
{
    CV_CheckGE(frame, 0, "BVH frame index must be >= 0");
    CV_CheckLT(frame, clip.frameCount(), "BVH frame index beyond the clip's frames");
    CV_CheckEQ(clip.motion.cols, clip.channelCount(), "BVH motion columns must match the channels");
    CV_CheckType(clip.motion.type(), CV_64FC1, "BVH motion must be CV_64F");
}

}  // namespace

std::vector<Matx44d> bvhJointTransforms(const BvhClip& clip, int frame)
{
    checkFrame(clip, frame);
    const double* row = clip.motion.ptr<double>(frame);
    std::vector<Matx44d> world_T_joint(clip.joints.size());
    for (size_t i = 0; i < clip.joints.size(); ++i)
    {
        const BvhJoint& j = clip.joints[i];
        CV_Assert(j.parent < (int)i && j.parent >= -1);  // a parent comes before its children
        // Position channels replace the OFFSET component by component; they do not add to it.
        Vec3d parent_t_joint = j.offset;
        Matx33d parent_R_joint = Matx33d::eye();
        for (size_t c = 0; c < j.channels.size(); ++c)
        {
            const double value = row[j.first_channel + (int)c];
            const int kind = j.channels[c];
            if (kind <= BVH_Z_POSITION)
                parent_t_joint[kind] = value;
            else  // intrinsic rotations: each channel turns about the axis of the frame the previous ones made
                parent_R_joint = parent_R_joint * axisRotation(kind - BVH_X_ROTATION, value);
        }
        Matx44d parent_T_joint = Matx44d::eye();
        for (int r = 0; r < 3; ++r)
        {
            for (int c = 0; c < 3; ++c)
                parent_T_joint(r, c) = parent_R_joint(r, c);
            parent_T_joint(r, 3) = parent_t_joint[r];
        }
        world_T_joint[i] = j.parent < 0 ? parent_T_joint : world_T_joint[j.parent] * parent_T_joint;
    }
    return world_T_joint;
}

std::vector<Vec3d> bvhJointPositions(const BvhClip& clip, int frame)
{
    const std::vector<Matx44d> T = bvhJointTransforms(clip, frame);
    std::vector<Vec3d> p(T.size());
    for (size_t i = 0; i < T.size(); ++i)
        p[i] = Vec3d(T[i](0, 3), T[i](1, 3), T[i](2, 3));
    return p;
}

std::vector<Vec3d> bvhEndSitePositions(const BvhClip& clip, int frame)
{
    const std::vector<Matx44d> T = bvhJointTransforms(clip, frame);
    std::vector<Vec3d> p(T.size());
    for (size_t i = 0; i < T.size(); ++i)
    {
        const Vec3d e = clip.joints[i].has_end_site ? clip.joints[i].end_site : Vec3d();
        const Vec4d w = T[i] * Vec4d(e[0], e[1], e[2], 1.0);
        p[i] = Vec3d(w[0], w[1], w[2]);
    }
    return p;
}

Vec3d bvhToWorld(const Vec3d& bvh_point, double unit)
{
    // BVH is Y up; the world is Z up: x stays, world y = -bvh z, world z = bvh y (right-handed both ways).
    return Vec3d(bvh_point[0], -bvh_point[2], bvh_point[1]) * unit;
}

}  // namespace sportpose
}  // namespace cv
