// This file is part of sportpose, a module in the style of OpenCV contrib.
// Frames between key-frames (paper section 2): one track at a time, built from the pieces of interpolation.hpp.
#include "precomp.hpp"

#include "opencv2/sportpose/interpolation.hpp"
#include "opencv2/sportpose/keyframe_interpolator.hpp"
#include "opencv2/sportpose/skeleton.hpp"

#include <limits>

namespace cv {
namespace sportpose {

namespace {

// Where a frame falls among the key-frames of a track: on key `index` (exact), held at key `index` (before the
// first or after the last), or in the segment (index, index + 1) at fraction `t` in (0, 1).
struct Place
{
    enum Kind { EXACT, HELD, BETWEEN } kind = EXACT;
    int index = 0;
    double t = 0;
};

Place locate(const std::vector<int>& frames, int frame)
{
    Place p;
    const int n = (int)frames.size();
    const auto it = std::lower_bound(frames.begin(), frames.end(), frame);
    if (it != frames.end() && *it == frame)
    {
        p.kind = Place::EXACT;
        p.index = (int)(it - frames.begin());
    }
    else if (it == frames.begin() || it == frames.end())
    {
        p.kind = Place::HELD;
        p.index = it == frames.begin() ? 0 : n - 1;
    }
    else
    {
        p.kind = Place::BETWEEN;
        p.index = (int)(it - frames.begin()) - 1;
        p.t = double(frame - frames[p.index]) / double(frames[p.index + 1] - frames[p.index]);
    }
    return p;
}

template <typename Frame>
std::vector<int> keyFrames(const std::vector<Frame>& keyframes, const char* what)
{
    std::vector<int> frames;
    for (const Frame& k : keyframes)
    {
        if (!frames.empty() && k.frame <= frames.back())
            CV_Error_(Error::StsBadArg, ("KeyframeInterpolator: %s key-frames must have strictly increasing frames, "
                                         "got %d after %d", what, k.frame, frames.back()));
        frames.push_back(k.frame);
    }
    return frames;
}

void checkRange(const Vec2i& range)
{
    if (range[0] > range[1])
        CV_Error_(Error::StsBadArg, ("KeyframeInterpolator: frame_range [%d, %d] is empty", range[0], range[1]));
}

// Non-uniform Catmull–Rom through key positions, segment (i, i + 1); a missing neighbour is the key itself with a
// zero-length knot interval, as catmullRom() wants.
template <typename Get>
Vec3d smoothPosition(const std::vector<int>& frames, int i, double t, Get position)
{
    const int n = (int)frames.size();
    const int a = std::max(i - 1, 0), d = std::min(i + 2, n - 1);
    const double t1 = frames[i], t2 = frames[i + 1];
    const double t0 = a < i ? frames[a] : t1, t3 = d > i + 1 ? frames[d] : t2;
    return catmullRom(position(a), position(i), position(i + 1), position(d), t0, t1, t2, t3, t1 + t * (t2 - t1));
}

// Squad between key rotations i and i + 1 with control points weighted by the key-frame spacing (C1 in time).
template <typename Get>
Vec4d smoothRotation(const std::vector<int>& frames, int i, double t, Get rotation)
{
    const int n = (int)frames.size();
    const double dt = frames[i + 1] - frames[i];
    const double dt_before = i > 0 ? double(frames[i] - frames[i - 1]) : dt;
    const double dt_after = i + 2 < n ? double(frames[i + 2] - frames[i + 1]) : dt;
    const Vec4d q0 = rotation(i), q1 = rotation(i + 1);
    Vec4d unused, a0, a1;
    squadControlPoints(i > 0 ? rotation(i - 1) : q0, q0, q1, dt_before, dt, unused, a0);
    squadControlPoints(q0, q1, i + 2 < n ? rotation(i + 2) : q1, dt, dt_after, a1, unused);
    return squad(q0, q1, a0, a1, t);
}

PinholeCamera smoothCamera(const std::vector<ReconstructionCamera>& keys, const std::vector<int>& frames, int i,
                           double t)
{
    const PinholeCamera& a = keys[i].camera;
    const PinholeCamera& b = keys[i + 1].camera;
    PinholeCamera c;
    c.fx = a.fx + t * (b.fx - a.fx);
    c.fy = a.fy + t * (b.fy - a.fy);
    c.cx = a.cx + t * (b.cx - a.cx);
    c.cy = a.cy + t * (b.cy - a.cy);
    // The centre, not tvec, moves on the curve: tvec mixes the centre with the turning rotation.
    const Vec3d centre = smoothPosition(frames, i, t, [&](int k) { return keys[k].camera.position(); });
    c.rvec = rvecFromQuaternion(smoothRotation(frames, i, t, [&](int k) { return quaternionFromRvec(keys[k].camera.rvec); }));
    c.tvec = -(c.R() * centre);
    return c;
}

// Rotations of a key pose, JOINT_COUNT of them (an empty list is the rest pose).
std::vector<Vec4d> fullRotations(const BodyPose& pose)
{
    std::vector<Vec4d> q(JOINT_COUNT);
    for (int j = 0; j < JOINT_COUNT; ++j)
        q[j] = pose.rotation(j);
    return q;
}

// True when the posing feature is a marked floor contact of the key-frame.
bool isContact(const ReconstructionPlayerFrame& key, int feature)
{
    return (int)key.contacts.size() > feature && key.contacts[feature] != 0;
}

// Foot locking: the ankles that are contacts at both ends of the segment keep to the straight line between their
// key positions; the IK puts the body around them, every other feature where the interpolated pose has it.
BodyPose lockFeet(const ConstrainedIKSkeleton& skeleton, const ReconstructionPlayerFrame& a,
                  const ReconstructionPlayerFrame& b, double t, const BodyPose& pose)
{
    static const int kLegs[2][2] = {{FEATURE_L_KNEE, FEATURE_L_ANKLE}, {FEATURE_R_KNEE, FEATURE_R_ANKLE}};
    std::vector<Vec3d> targets;
    // Only the hips and the locked legs are targets: the rest of the body is missing from the solve and so keeps
    // the interpolated pose exactly, and the hips (already where the targets are) hold the trunk still.
    std::vector<uchar> present(FEATURE_COUNT, 0);
    for (const auto& leg : kLegs)
    {
        const int knee = leg[0], ankle = leg[1];
        if (!isContact(a, ankle) || !isContact(b, ankle))
            continue;
        if (targets.empty())
            targets = posingFeatures(skeleton.getBody(), pose);
        targets[ankle] = a.joints[ankle] + t * (b.joints[ankle] - a.joints[ankle]);
        present[knee] = present[ankle] = 1;
    }
    if (targets.empty())
        return pose;
    present[FEATURE_L_HIP] = present[FEATURE_R_HIP] = 1;
    return skeleton.solve(targets, present, pose);
}

class KeyframeInterpolatorImpl CV_FINAL : public KeyframeInterpolator
{
public:
    explicit KeyframeInterpolatorImpl(const Params& params) { setParams(params); }

    Params getParams() const CV_OVERRIDE { return params_; }

    void setParams(const Params& params) CV_OVERRIDE
    {
        CV_Check(params.mode, params.mode == INTERPOLATION_LINEAR || params.mode == INTERPOLATION_SMOOTH,
                     "KeyframeInterpolator: Params::mode must be INTERPOLATION_LINEAR or INTERPOLATION_SMOOTH");
        params_ = params;
    }

    std::vector<ReconstructionCamera> interpolateCameras(const std::vector<ReconstructionCamera>& keyframes,
                                                         const Vec2i& frame_range) const CV_OVERRIDE
    {
        checkRange(frame_range);
        const std::vector<int> frames = keyFrames(keyframes, "camera");
        std::vector<ReconstructionCamera> out;
        if (frames.empty())
            return out;
        for (int frame = frame_range[0]; frame <= frame_range[1]; ++frame)
        {
            const Place p = locate(frames, frame);
            ReconstructionCamera c;
            c.frame = frame;
            c.keyframe = p.kind == Place::EXACT;
            if (p.kind != Place::BETWEEN)
                c.camera = keyframes[p.index].camera;
            else if (params_.mode == INTERPOLATION_LINEAR)
                c.camera = interpolateCamera(keyframes[p.index].camera, keyframes[p.index + 1].camera, p.t);
            else
                c.camera = smoothCamera(keyframes, frames, p.index, p.t);
            out.push_back(c);
        }
        return out;
    }

    std::vector<ReconstructionPlayerFrame> interpolatePlayer(const std::vector<ReconstructionPlayerFrame>& keyframes,
                                                             const BodyDimensions& body,
                                                             const Vec2i& frame_range) const CV_OVERRIDE
    {
        checkRange(frame_range);
        const std::vector<int> frames = keyFrames(keyframes, "player");
        std::vector<ReconstructionPlayerFrame> out;
        if (frames.empty())
            return out;
        std::vector<std::vector<Vec4d>> rotations;
        for (const ReconstructionPlayerFrame& k : keyframes)
            rotations.push_back(fullRotations(k.pose));
        Ptr<ConstrainedIKSkeleton> skeleton;
        if (params_.apply_constraints || params_.foot_locking)
            skeleton = ConstrainedIKSkeleton::create(body);
        for (int frame = frame_range[0]; frame <= frame_range[1]; ++frame)
        {
            const Place p = locate(frames, frame);
            ReconstructionPlayerFrame f;
            if (p.kind != Place::BETWEEN)
            {
                // A key-frame's own solve is the value: reproduced exactly, and held beyond the track's ends.
                f = keyframes[p.index];
                f.frame = frame;
                f.keyframe = p.kind == Place::EXACT;
                if (!f.keyframe)
                    f.reprojection_px = std::numeric_limits<double>::quiet_NaN();
                out.push_back(f);
                continue;
            }
            const int i = p.index;
            BodyPose pose;
            if (params_.mode == INTERPOLATION_LINEAR)
                pose = interpolatePose(keyframes[i].pose, keyframes[i + 1].pose, p.t);
            else
            {
                pose.root_position =
                    smoothPosition(frames, i, p.t, [&](int k) { return keyframes[k].pose.root_position; });
                pose.rotations.resize(JOINT_COUNT);
                for (int j = 0; j < JOINT_COUNT; ++j)
                    pose.rotations[j] = smoothRotation(frames, i, p.t, [&](int k) { return rotations[k][j]; });
            }
            if (params_.apply_constraints)
                pose = skeleton->enforceConstraints(pose);
            if (params_.foot_locking)
                pose = lockFeet(*skeleton, keyframes[i], keyframes[i + 1], p.t, pose);
            f.frame = frame;
            f.keyframe = false;
            f.pose = pose;
            f.joints = posingFeatures(body, pose);
            f.reprojection_px = std::numeric_limits<double>::quiet_NaN();
            out.push_back(f);
        }
        return out;
    }

    std::vector<ReconstructionBallFrame> interpolateBall(const std::vector<ReconstructionBallFrame>& keyframes,
                                                         const Vec2i& frame_range) const CV_OVERRIDE
    {
        checkRange(frame_range);
        const std::vector<int> frames = keyFrames(keyframes, "ball");
        std::vector<ReconstructionBallFrame> out;
        if (frames.empty())
            return out;
        for (int frame = frame_range[0]; frame <= frame_range[1]; ++frame)
        {
            const Place p = locate(frames, frame);
            ReconstructionBallFrame b;
            b.frame = frame;
            b.keyframe = p.kind == Place::EXACT;
            if (p.kind != Place::BETWEEN)
                b.position = keyframes[p.index].position;
            else if (params_.mode == INTERPOLATION_LINEAR)
                b.position = keyframes[p.index].position +
                             p.t * (keyframes[p.index + 1].position - keyframes[p.index].position);
            else
                b.position = smoothPosition(frames, p.index, p.t, [&](int k) { return keyframes[k].position; });
            out.push_back(b);
        }
        return out;
    }

private:
    Params params_;
};

}  // namespace

Ptr<KeyframeInterpolator> KeyframeInterpolator::create(const KeyframeInterpolator::Params& params)
{
    return makePtr<KeyframeInterpolatorImpl>(params);
}

}  // namespace sportpose
}  // namespace cv
