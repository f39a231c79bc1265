// This file is part of sportpose. `sportpose eval-mocap`, part 2: the reconstruction scored against the capture.
#include <algorithm>
#include <cmath>
#include <map>

#include <opencv2/sportpose/body_model.hpp>
#include <opencv2/sportpose/evaluation.hpp>

#include "cli_common.hpp"
#include "eval_mocap.hpp"

namespace sportpose_cli {

using namespace cv;
using namespace cv::sportpose;
using nlohmann::json;

namespace {

// Running means of one set of frames (all, key-frames, in-between).
struct Sums
{
    int n = 0;
    double rr = 0, pa = 0, abs = 0, root = 0, root_depth = 0, root_lateral = 0, rr_depth = 0, rr_lateral = 0;
    double root_farther = 0;  // signed root_depth: > 0 when the fit is farther from the camera than the truth
    std::vector<double> joint = std::vector<double>(FEATURE_COUNT, 0.0);

    double mean(double s) const { return n ? 1000 * s / n : std::numeric_limits<double>::quiet_NaN(); }
};

json perJoint(const Sums& s)
{
    json j = json::object();
    for (int i = 0; i < FEATURE_COUNT; ++i)
        j[posingFeatureName(i)] = s.mean(s.joint[i]);
    return j;
}

json nullable(double v)
{
    return std::isfinite(v) ? json(v) : json();
}

// The angle (degrees) of the rigid rotation that best maps the reconstructed trunk onto the true one.
double trunkRotationDeg(const std::vector<Vec3d>& predicted, const std::vector<Vec3d>& truth)
{
    const int trunk[] = {FEATURE_PELVIS, FEATURE_HEAD, FEATURE_L_HIP, FEATURE_R_HIP, FEATURE_L_SHOULDER,
                         FEATURE_R_SHOULDER};
    std::vector<Vec3d> p, t;
    for (int i : trunk)
    {
        p.push_back(predicted[i]);
        t.push_back(truth[i]);
    }
    const SimilarityTransform T = procrustesAlign(p, t, false);
    const double c = std::max(-1.0, std::min(1.0, 0.5 * (trace(T.R) - 1)));
    return std::acos(c) * 180 / CV_PI;
}

// The trunk's forward direction: (l_hip - r_hip) x (shoulder midpoint - pelvis) points where
// the chest faces (facing +Y with Z up: (-X) x Z = +Y).
Vec3d trunkForward(const std::vector<Vec3d>& p)
{
    const Vec3d up = 0.5 * (p[FEATURE_L_SHOULDER] + p[FEATURE_R_SHOULDER]) - p[FEATURE_PELVIS];
    return normalize((p[FEATURE_L_HIP] - p[FEATURE_R_HIP]).cross(up));
}

/* The planar ambiguity of a trunk seen from afar (the two solutions IPPE gives): the trunk's forward direction keeps
its component along the line of sight and reverses the component across it. A key-frame counts as flipped when
those across components, both clearly there (> sin 15 deg), point more than 90 degrees apart. */
bool trunkPlanarFlip(const std::vector<Vec3d>& predicted, const std::vector<Vec3d>& truth, const Vec3d& sight)
{
    const Vec3d fp = trunkForward(predicted), ft = trunkForward(truth);
    const Vec3d lp = fp - fp.dot(sight) * sight, lt = ft - ft.dot(sight) * sight;
    const double min_lateral = std::sin(15 * CV_PI / 180);
    return norm(lp) > min_lateral && norm(lt) > min_lateral && lp.dot(lt) < 0;
}

const int kBones[][2] = {{FEATURE_L_HIP, FEATURE_L_KNEE},       {FEATURE_R_HIP, FEATURE_R_KNEE},
                         {FEATURE_L_KNEE, FEATURE_L_ANKLE},     {FEATURE_R_KNEE, FEATURE_R_ANKLE},
                         {FEATURE_L_SHOULDER, FEATURE_L_ELBOW}, {FEATURE_R_SHOULDER, FEATURE_R_ELBOW},
                         {FEATURE_L_ELBOW, FEATURE_L_WRIST},    {FEATURE_R_ELBOW, FEATURE_R_WRIST},
                         {FEATURE_L_HIP, FEATURE_R_HIP}};
const char* kBoneNames[] = {"l_thigh", "r_thigh", "l_shank", "r_shank", "l_upper_arm", "r_upper_arm",
                            "l_forearm", "r_forearm", "pelvis_width"};

/* The trunk's dimensions, which no bone of the score spans: a head error that is a wrong trunk height rather than
   a wrong trunk rotation shows here. */
const int kTrunkSpans = 3;
const char* kTrunkSpanNames[] = {"pelvis_to_head", "pelvis_to_shoulders", "shoulder_width"};
double trunkSpan(const std::vector<Vec3d>& p, int span)
{
    const Vec3d shoulders = 0.5 * (p[FEATURE_L_SHOULDER] + p[FEATURE_R_SHOULDER]);
    switch (span)
    {
    case 0: return norm(p[FEATURE_HEAD] - p[FEATURE_PELVIS]);
    case 1: return norm(shoulders - p[FEATURE_PELVIS]);
    default: return norm(p[FEATURE_L_SHOULDER] - p[FEATURE_R_SHOULDER]);
    }
}

}  // namespace

json scoreMocapReconstruction(const MocapScene& ms, const Reconstruction& recon)
{
    CV_Assert(!recon.players.empty());
    const ReconstructionPlayer& player = recon.players[0];
    std::map<int, const ReconstructionPlayerFrame*> by_frame;
    for (const ReconstructionPlayerFrame& f : player.frames)
        if (f.joints.size() == (size_t)FEATURE_COUNT)
            by_frame[f.frame] = &f;
    std::vector<bool> is_key(ms.truth.size(), false);
    for (int k : ms.keyframes)
        is_key[k] = true;

    const Vec3d C = ms.camera.position();
    Sums all, key, between;
    std::vector<double> trunk_deg;
    json keyframe_trunk = json::array(), keyframe_rr = json::array(), keyframe_root = json::array(),
         keyframe_root_farther = json::array();
    int trunk_flips = 0, planar_flips = 0, missing = 0;
    double bone_truth[9] = {0}, bone_fit[9] = {0};
    double trunk_truth[kTrunkSpans] = {0}, trunk_fit[kTrunkSpans] = {0};
    int bone_fit_n = 0;
    for (size_t f = 0; f < ms.truth.size(); ++f)
    {
        const std::vector<Vec3d>& t = ms.truth[f];
        for (int b = 0; b < 9; ++b)
            bone_truth[b] += norm(t[kBones[b][0]] - t[kBones[b][1]]) / ms.truth.size();
        for (int s = 0; s < kTrunkSpans; ++s)
            trunk_truth[s] += trunkSpan(t, s) / ms.truth.size();
        const auto it = by_frame.find((int)f);
        if (it == by_frame.end())
        {
            ++missing;
            continue;
        }
        const std::vector<Vec3d>& p = it->second->joints;
        Mat rr_err;
        const double rr = rootRelativeMpjpe(p, t, FEATURE_PELVIS, rr_err);
        const double pa = procrustesMpjpe(p, t);
        const double abs = mpjpe(p, t);
        // Split errors along the line of sight (depth) and across it (in the picture).
        const Vec3d sight = normalize(t[FEATURE_PELVIS] - C);
        const Vec3d root_err = p[FEATURE_PELVIS] - t[FEATURE_PELVIS];
        const double root_depth = std::abs(root_err.dot(sight));
        const double root_lateral = norm(root_err - root_err.dot(sight) * sight);
        double rr_depth = 0, rr_lateral = 0;
        for (int i = 0; i < FEATURE_COUNT; ++i)
        {
            const Vec3d e = (p[i] - p[FEATURE_PELVIS]) - (t[i] - t[FEATURE_PELVIS]);
            rr_depth += std::abs(e.dot(sight)) / FEATURE_COUNT;
            rr_lateral += norm(e - e.dot(sight) * sight) / FEATURE_COUNT;
        }
        for (Sums* s : {&all, is_key[f] ? &key : &between})
        {
            ++s->n;
            s->rr += rr;
            s->pa += pa;
            s->abs += abs;
            s->root += norm(root_err);
            s->root_depth += root_depth;
            s->root_farther += root_err.dot(sight);
            s->root_lateral += root_lateral;
            s->rr_depth += rr_depth;
            s->rr_lateral += rr_lateral;
            for (int i = 0; i < FEATURE_COUNT; ++i)
                s->joint[i] += rr_err.at<double>(i);
        }
        if (is_key[f])
        {
            trunk_deg.push_back(trunkRotationDeg(p, t));
            keyframe_trunk.push_back(trunk_deg.back());
            keyframe_rr.push_back(rr * 1000);
            keyframe_root.push_back(norm(root_err) * 1000);
            keyframe_root_farther.push_back(root_err.dot(sight) * 1000);
            if (trunk_deg.back() > 30)
                ++trunk_flips;
            if (trunkPlanarFlip(p, t, normalize(t[FEATURE_PELVIS] - C)))
                ++planar_flips;
            for (int b = 0; b < 9; ++b)
                bone_fit[b] += norm(p[kBones[b][0]] - p[kBones[b][1]]);
            for (int s = 0; s < kTrunkSpans; ++s)
                trunk_fit[s] += trunkSpan(p, s);
            ++bone_fit_n;
        }
    }

    json bones = json::object(), bone_lengths = json::object(), trunk_lengths = json::object();
    for (int s = 0; s < kTrunkSpans && bone_fit_n; ++s)
        trunk_lengths[kTrunkSpanNames[s]] = {trunk_fit[s] / bone_fit_n, trunk_truth[s]};
    double bone_err = 0;
    for (int b = 0; b < 9; ++b)
    {
        if (bone_fit_n)
            bone_lengths[kBoneNames[b]] = {bone_fit[b] / bone_fit_n, bone_truth[b]};
        const double e = bone_fit_n ? 100 * std::abs(bone_fit[b] / bone_fit_n - bone_truth[b]) / bone_truth[b]
                                    : std::numeric_limits<double>::quiet_NaN();
        bones[kBoneNames[b]] = nullable(e);
        bone_err += e / 9;
    }

    double focal = 0, focal_rel = 0, frame_rel = 0;
    int focal_n = 0, frame_n = 0;
    bool static_camera = true;
    for (const PinholeCamera& c : ms.cameras)
        static_camera = static_camera && c.fx == ms.camera.fx && c.rvec == ms.camera.rvec;
    for (const ReconstructionCamera& c : recon.cameras)
    {
        if (c.frame < 0 || c.frame >= (int)ms.cameras.size())
            continue;
        const double rel = std::abs(c.camera.fx / ms.cameras[c.frame].fx - 1);
        frame_rel += rel;
        ++frame_n;
        if (c.keyframe)
        {
            focal += c.camera.fx;
            focal_rel += rel;
            ++focal_n;
        }
    }
    focal = focal_n ? focal / focal_n : std::numeric_limits<double>::quiet_NaN();
    const double focal_true = ms.camera.fx;

    std::sort(trunk_deg.begin(), trunk_deg.end());
    double reproj = 0;
    int reproj_n = 0;
    for (const ReconstructionPlayerFrame& f : player.frames)
        if (f.keyframe && std::isfinite(f.reprojection_px))
        {
            reproj += f.reprojection_px;
            ++reproj_n;
        }

    json j;
    j["frames"] = (int)ms.truth.size();
    j["keyframes"] = (int)ms.keyframes.size();
    j["rr_mpjpe_mm"] = nullable(all.mean(all.rr));
    j["keyframe_rr_mpjpe_mm"] = nullable(key.mean(key.rr));
    j["pa_mpjpe_mm"] = nullable(all.mean(all.pa));
    j["mpjpe_mm"] = nullable(all.mean(all.abs));
    j["root_error_mm"] = nullable(all.mean(all.root));
    j["bone_length_error_pct"] = nullable(bone_err);
    // A static camera: the mean key-frame focal against the truth; a zooming one: each key-frame's against its own.
    j["focal_error_pct"] = nullable(static_camera ? 100 * std::abs(focal / focal_true - 1)
                                                  : (focal_n ? 100 * focal_rel / focal_n : NAN));
    j["focal_error_all_frames_pct"] = nullable(frame_n ? 100 * frame_rel / frame_n : NAN);
    // Diagnostics beyond the main fields: where the error comes from.
    j["keyframe_pa_mpjpe_mm"] = nullable(key.mean(key.pa));
    j["keyframe_mpjpe_mm"] = nullable(key.mean(key.abs));
    j["keyframe_root_error_mm"] = nullable(key.mean(key.root));
    j["inbetween_rr_mpjpe_mm"] = nullable(between.mean(between.rr));
    j["inbetween_pa_mpjpe_mm"] = nullable(between.mean(between.pa));
    j["rr_depth_mm"] = nullable(all.mean(all.rr_depth));
    j["rr_lateral_mm"] = nullable(all.mean(all.rr_lateral));
    j["root_depth_error_mm"] = nullable(all.mean(all.root_depth));
    j["root_lateral_error_mm"] = nullable(all.mean(all.root_lateral));
    j["root_farther_mm"] = nullable(all.mean(all.root_farther));
    j["per_joint_rr_mm"] = perJoint(all);
    j["keyframe_per_joint_rr_mm"] = perJoint(key);
    j["bone_error_pct"] = bones;
    j["bone_length_m"] = bone_lengths;  // [fitted (mean over the key-frames), true (mean over the frames)]
    j["trunk_length_m"] = trunk_lengths;  // the same for the trunk's spans
    j["trunk_rotation_error_deg_median"] =
        trunk_deg.empty() ? json() : json(trunk_deg[trunk_deg.size() / 2]);
    j["trunk_rotation_error_deg_max"] = trunk_deg.empty() ? json() : json(trunk_deg.back());
    j["trunk_flip_keyframes"] = trunk_flips;  // key-frames whose trunk is more than 30 degrees off
    j["trunk_planar_flip_keyframes"] = planar_flips;  // of those counted, the planar (IPPE) ambiguity taken wrongly
    // Each scored key-frame in frame order: where along the clip the errors are.
    j["keyframe_trunk_rotation_error_deg"] = keyframe_trunk;
    j["keyframe_rr_mm"] = keyframe_rr;
    j["keyframe_root_mm"] = keyframe_root;  // the pelvis's absolute error
    j["keyframe_root_farther_mm"] = keyframe_root_farther;  // its signed part along the line of sight (+: too far)
    j["reprojection_px_mean"] = reproj_n ? json(reproj / reproj_n) : json();
    j["failed_keyframes"] = player.failed_keyframes;
    j["unscored_frames"] = missing;
    j["focal_px"] = nullable(focal);
    j["focal_true_px"] = focal_true;
    j["stature_m"] = player.body.stature();
    j["stature_true_m"] = ms.stature;
    j["standing_height_true_m"] = ms.standing_height;
    return j;
}

}  // namespace sportpose_cli
