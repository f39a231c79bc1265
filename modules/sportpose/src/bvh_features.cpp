// This file is part of sportpose, a module in the style of OpenCV contrib.
// The 14 posing features from the BVH skeletons of the project's motion capture, recognised by joint names.
#include "precomp.hpp"

#include "opencv2/sportpose/bvh.hpp"

namespace cv {
namespace sportpose {

namespace {

struct SkeletonProfile
{
    const char* skeleton;
    // head, l_hip, r_hip, l_knee, r_knee, l_ankle, r_ankle, l_shoulder, r_shoulder, l_elbow, r_elbow, l_wrist,
    // r_wrist: the PosingFeature order without the pelvis.
    const char* names[FEATURE_COUNT - 1];
};

// Order matters: "cmu-131" must be tried before "cmu", because there "LeftShoulder" is the gleno-humeral joint
// while in the other CMU skeletons it is the clavicle.
const SkeletonProfile kProfiles[] = {
    {"cmu-131", {"Head", "LeftHip", "RightHip", "LeftKnee", "RightKnee", "LeftAnkle", "RightAnkle", "LeftShoulder",
                 "RightShoulder", "LeftElbow", "RightElbow", "LeftWrist", "RightWrist"}},
    {"cmu", {"Head", "LeftUpLeg", "RightUpLeg", "LeftLeg", "RightLeg", "LeftFoot", "RightFoot", "LeftArm",
             "RightArm", "LeftForeArm", "RightForeArm", "LeftHand", "RightHand"}},
    {"daz", {"head", "lThigh", "rThigh", "lShin", "rShin", "lFoot", "rFoot", "lShldr", "rShldr", "lForeArm",
             "rForeArm", "lHand", "rHand"}},
    {"sportpose", {"head", "l_hip", "r_hip", "l_knee", "r_knee", "l_ankle", "r_ankle", "l_shoulder", "r_shoulder",
                   "l_elbow", "r_elbow", "l_wrist", "r_wrist"}},
    {"bandai", {"Head", "UpperLeg_L", "UpperLeg_R", "LowerLeg_L", "LowerLeg_R", "Foot_L", "Foot_R", "UpperArm_L",
                "UpperArm_R", "LowerArm_L", "LowerArm_R", "Hand_L", "Hand_R"}},
};

// Metres per unit of the units a BVH file may be in; the leg length picks one.
double detectUnit(const BvhClip& clip, const BvhFeatureMap& map)
{
    double leg = 0;  // mean of both legs, rest OFFSET lengths hip->knee + knee->ankle, file units
    const int knees[2] = {FEATURE_L_KNEE, FEATURE_R_KNEE}, ankles[2] = {FEATURE_L_ANKLE, FEATURE_R_ANKLE};
    for (int s = 0; s < 2; ++s)
        leg += 0.5 * (norm(clip.joints[map.joints[knees[s]]].offset) +
                      norm(clip.joints[map.joints[ankles[s]]].offset));
    if (!(leg > 0))
        CV_Error(cv::Error::StsBadArg,
                 format("BVH %s: zero leg length in the rest pose, cannot detect the unit", clip.name.c_str()));
    static const double units[] = {1.0, 0.05644, 0.0254, 0.01, 0.001};
    const double adult_leg = 0.85;  // hip to ankle, metres
    double best = units[0], best_err = std::numeric_limits<double>::infinity();
    for (double u : units)
    {
        const double err = std::abs(std::log(leg * u / adult_leg));
        if (err < best_err) { best_err = err; best = u; }
    }
    return best;
}

}  // namespace

BvhFeatureMap bvhFeatureMap(const BvhClip& clip, double unit)
{
    CV_CheckGE(unit, 0.0, "BVH unit (metres per BVH unit) must be > 0, or 0 to detect it");
    for (const SkeletonProfile& p : kProfiles)
    {
        BvhFeatureMap map;
        map.skeleton = p.skeleton;
        map.joints.assign(FEATURE_COUNT, -1);
        bool all = true;
        for (int f = 1; f < FEATURE_COUNT && all; ++f)
        {
            map.joints[f] = clip.findJoint(p.names[f - 1]);
            all = map.joints[f] >= 0;
        }
        if (!all)
            continue;
        const BvhJoint& head = clip.joints[map.joints[FEATURE_HEAD]];
        map.head_uses_end_site = head.has_end_site && norm(head.end_site) > 0;
        // Our own files put the head feature at the head joint's End Site and are always in centimetres.
        const bool ours = std::string(p.skeleton) == "sportpose";
        map.head_end_site_weight = ours ? 1.0 : 0.5;
        map.unit = unit > 0 ? unit : (ours ? 0.01 : detectUnit(clip, map));
        return map;
    }
    CV_Error(cv::Error::StsBadArg,
             format("BVH %s: unknown skeleton (expected the joint names of CMU, CMU 131, CMU martial arts "
                    "Bandai-Namco or sportpose files)", clip.name.c_str()));
}

std::vector<Vec3d> bvhPosingFeatures(const BvhClip& clip, int frame, const BvhFeatureMap& map)
{
    CV_CheckEQ((int)map.joints.size(), (int)FEATURE_COUNT, "BvhFeatureMap must have FEATURE_COUNT joints");
    CV_CheckGT(map.unit, 0.0, "BvhFeatureMap unit must be > 0");
    for (int f = 1; f < FEATURE_COUNT; ++f)
        CV_Assert(map.joints[f] >= 0 && map.joints[f] < (int)clip.joints.size());
    const std::vector<Vec3d> joints = bvhJointPositions(clip, frame);
    std::vector<Vec3d> features(FEATURE_COUNT);
    for (int f = 1; f < FEATURE_COUNT; ++f)
        features[f] = bvhToWorld(joints[map.joints[f]], map.unit);
    if (map.head_uses_end_site)
    {
        const std::vector<Vec3d> ends = bvhEndSitePositions(clip, frame);
        const int h = map.joints[FEATURE_HEAD];
        const double w = map.head_end_site_weight;
        features[FEATURE_HEAD] = bvhToWorld((1 - w) * joints[h] + w * ends[h], map.unit);
    }
    features[FEATURE_PELVIS] = 0.5 * (features[FEATURE_L_HIP] + features[FEATURE_R_HIP]);
    return features;
}

std::vector<std::vector<Vec3d> > bvhClipFeatures(const BvhClip& clip, double unit)
{
    const BvhFeatureMap map = bvhFeatureMap(clip, unit);
    std::vector<std::vector<Vec3d> > out(clip.frameCount());
    for (int f = 0; f < clip.frameCount(); ++f)
        out[f] = bvhPosingFeatures(clip, f, map);
    return out;
}

}  // namespace sportpose
}  // namespace cv
