// This file is part of sportpose, a module in the style of OpenCV contrib.
// The kinematic model as BVH (doc/bvh.md): the model's hierarchy, Y up, centimetres, Euler channels.
#include "precomp.hpp"

#include "opencv2/sportpose/bvh.hpp"
#include "opencv2/sportpose/interpolation.hpp"

namespace cv {
namespace sportpose {

namespace {

// BVH axes from world axes: bvh (x, y, z) = world (x, z, -y), a proper rotation (det +1). Every joint frame of
// the file is the model's frame seen in these axes, so a local rotation R becomes bvh_R_world R world_R_bvh.
const Matx33d bvh_R_world(1, 0, 0, 0, 0, 1, 0, -1, 0);
const double kCentimetresPerMetre = 100.0;

const int kRootOrder[3] = {BVH_Y_ROTATION, BVH_X_ROTATION, BVH_Z_ROTATION};
const int kJointOrder[3] = {BVH_Z_ROTATION, BVH_Y_ROTATION, BVH_X_ROTATION};

Matx33d matrixFromQuaternion(const Vec4d& q)
{
    Matx33d R;
    Rodrigues(rvecFromQuaternion(q), R);
    return R;
}

/* Intrinsic Euler angles (degrees) of R = R_i(a) R_j(b) R_k(c) for the Tait–Bryan axis order (i, j, k), the
product the reader forms from the channels. With s = +1 for a cyclic order (x y z, y z x, z x y), -1 otherwise:
R(i, k) = s sin b, and a, c come from the entries beside it scaled by cos b. When cos b vanishes only a ± c is
defined: c = 0 and a takes all of it. */
Vec3d eulerDegrees(const Matx33d& R, const int order[3])
{
    const int i = order[0] - BVH_X_ROTATION, j = order[1] - BVH_X_ROTATION, k = order[2] - BVH_X_ROTATION;
    const double s = ((j - i + 3) % 3 == 1) ? 1.0 : -1.0;
    const double sb = std::max(-1.0, std::min(1.0, s * R(i, k)));
    const double b = std::asin(sb);
    double a, c;
    if (std::hypot(R(j, k), R(k, k)) > 1e-12)
    {
        a = std::atan2(-s * R(j, k), R(k, k));
        c = std::atan2(-s * R(i, j), R(i, i));
    }
    else
    {
        c = 0;
        a = std::atan2(s * R(k, j), R(j, j));
    }
    const double to_degrees = 180.0 / CV_PI;
    return Vec3d(a, b, c) * to_degrees;
}

BvhJoint modelJoint(const BodyDimensions& body, int joint, int& first_channel)
{
    BvhJoint j;
    j.name = jointName(joint);
    j.parent = jointParent(joint);
    j.offset = kCentimetresPerMetre * (bvh_R_world * jointRestOffset(body, joint));
    const Vec3d end = endSiteOffset(body, joint);
    j.has_end_site = norm(end) > 0;
    if (j.has_end_site)
        j.end_site = kCentimetresPerMetre * (bvh_R_world * end);
    if (joint == JOINT_PELVIS)
        j.channels = {BVH_X_POSITION, BVH_Y_POSITION, BVH_Z_POSITION, kRootOrder[0], kRootOrder[1], kRootOrder[2]};
    else
        j.channels = {kJointOrder[0], kJointOrder[1], kJointOrder[2]};
    j.first_channel = first_channel;
    first_channel += (int)j.channels.size();
    return j;
}

}  // namespace

BvhClip bvhFromPoses(const BodyDimensions& body, const std::vector<BodyPose>& poses, double frame_time,
                     const String& name)
{
    CV_CheckGT(frame_time, 0.0, "bvhFromPoses: frame_time must be > 0 seconds");
    CV_Check(frame_time, std::isfinite(frame_time), "bvhFromPoses: frame_time must be finite");
    if (poses.empty())
        CV_Error(Error::StsBadArg, "bvhFromPoses: '" + name + "' has no poses (a BVH clip needs one frame at least)");
    // Joint order is the model's: a parent before its children, depth first, as BVH nests them.
    BvhClip clip;
    clip.name = name;
    clip.frame_time = frame_time;
    int channels = 0;
    for (int joint = 0; joint < JOINT_COUNT; ++joint)
        clip.joints.push_back(modelJoint(body, joint, channels));
    const Matx33d world_R_bvh = bvh_R_world.t();
    clip.motion.create((int)poses.size(), channels, CV_64F);
    for (size_t f = 0; f < poses.size(); ++f)
    {
        const BodyPose& pose = poses[f];
        if (!pose.rotations.empty() && pose.rotations.size() != (size_t)JOINT_COUNT)
            CV_Error_(Error::StsBadArg, ("bvhFromPoses: '%s' pose %d has %d rotations, not %d or none", name.c_str(),
                                         (int)f, (int)pose.rotations.size(), (int)JOINT_COUNT));
        double* row = clip.motion.ptr<double>((int)f);
        const Vec3d root = kCentimetresPerMetre * (bvh_R_world * pose.root_position);
        for (int c = 0; c < 3; ++c)
            row[c] = root[c];
        for (int joint = 0; joint < JOINT_COUNT; ++joint)
        {
            const Vec4d q = pose.rotation(joint);
            if (!(std::isfinite(q[0]) && std::isfinite(q[1]) && std::isfinite(q[2]) && std::isfinite(q[3])) ||
                !(norm(q) > 0))
                CV_Error_(Error::StsBadArg, ("bvhFromPoses: '%s' pose %d: the rotation of %s is not a finite, "
                                             "non-zero quaternion", name.c_str(), (int)f, jointName(joint).c_str()));
            const Matx33d R = bvh_R_world * matrixFromQuaternion(q * (1.0 / norm(q))) * world_R_bvh;
            const BvhJoint& j = clip.joints[joint];
            const Vec3d angles = eulerDegrees(R, joint == JOINT_PELVIS ? kRootOrder : kJointOrder);
            const int first = j.first_channel + (joint == JOINT_PELVIS ? 3 : 0);
            for (int c = 0; c < 3; ++c)
                row[first + c] = angles[c];
        }
        if (!checkRange(clip.motion.row((int)f)))
            CV_Error_(Error::StsBadArg, ("bvhFromPoses: '%s' pose %d is not finite", name.c_str(), (int)f));
    }
    return clip;
}

BvhClip bvhFromPlayer(const ReconstructionPlayer& player, double fps)
{
    CV_CheckGT(fps, 0.0, "bvhFromPlayer: fps must be > 0");
    if (player.frames.empty())
        CV_Error(Error::StsBadArg, "bvhFromPlayer: player '" + player.id + "' has no frames (nothing was solved)");
    std::vector<BodyPose> poses;
    poses.reserve(player.frames.size());
    for (const ReconstructionPlayerFrame& f : player.frames)
        poses.push_back(f.pose);
    return bvhFromPoses(player.body, poses, 1.0 / fps, player.id);
}

}  // namespace sportpose
}  // namespace cv
