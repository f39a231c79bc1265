// This file is part of sportpose. Test helper: synthetic players (body, feasible pose) filmed by a broadcast
// camera, and what a user would mark on them (key-points, depth hints, contacts).
#ifndef SPORTPOSE_TEST_SYNTHETIC_PLAYERS_HPP
#define SPORTPOSE_TEST_SYNTHETIC_PLAYERS_HPP

#include <random>
#include <vector>

#include <opencv2/sportpose/keyframe_cameras.hpp>
#include <opencv2/sportpose/player_fitter.hpp>
#include <opencv2/sportpose/scene.hpp>
#include <opencv2/sportpose/skeleton.hpp>

#include "fit/fit_tuning.hpp"
#include "synthetic_views.hpp"

namespace sportpose_test {

//! One synthetic player: its body, its true pose at every key-frame, the camera that films it, and what a user marked.
struct SyntheticPlayer
{
    cv::sportpose::BodyDimensions body;
    std::vector<cv::sportpose::BodyPose> poses;
    cv::sportpose::KeyframeCameras cameras;
    cv::sportpose::ScenePlayer player;
};

inline cv::Vec4d axisAngleQuaternion(const cv::Vec3d& axis, double angle)
{
    const cv::Vec3d a = cv::normalize(axis) * std::sin(angle / 2);
    return cv::Vec4d(std::cos(angle / 2), a[0], a[1], a[2]);
}

//! The Hamilton product a * b of quaternions [w, x, y, z].
inline cv::Vec4d quaternionProduct(const cv::Vec4d& a, const cv::Vec4d& b)
{
    return cv::Vec4d(a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
                     a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
                     a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
                     a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]);
}

//! Moves a pose up or down until the lowest point of the body touches the floor.
inline void standOnFloor(const cv::sportpose::BodyDimensions& body, cv::sportpose::BodyPose& pose)
{
    double lowest = 1e9;
    for (const cv::Vec3d& p : cv::sportpose::forwardKinematics(body, pose).floor_points)
        lowest = std::min(lowest, p[2]);
    pose.root_position[2] -= lowest;
}

//! Draws a feasible local rotation for every limb joint (within `fraction` of its range); the spine, neck and
//! clavicles stay at rest so that the trunk is the rigid body the trunk fitter models.
inline cv::sportpose::BodyPose rigidTrunkPose(const cv::sportpose::BodyDimensions& body,
                                              const cv::sportpose::JointLimits& limits, std::mt19937& rng,
                                              double fraction, double max_tilt)
{
    using namespace cv::sportpose;
    std::uniform_real_distribution<double> u(0.0, 1.0);
    BodyPose pose = BodyPose::rest(body);
    // Wrists and ankles stay at rest too: no posing feature observes the hand or the foot, so the solver keeps
    // them as they start, and a foot turned otherwise could meet the floor differently.
    const int limb_joints[] = {JOINT_L_SHOULDER, JOINT_L_ELBOW, JOINT_R_SHOULDER, JOINT_R_ELBOW,
                               JOINT_L_HIP, JOINT_L_KNEE, JOINT_R_HIP, JOINT_R_KNEE};
    for (int j : limb_joints)
    {
        const JointLimit& l = limits.joints[j];
        if (l.type == JointLimit::HINGE)
        {
            const double lo = l.twist[0] + 0.05, hi = l.twist[1];
            pose.setRotation(j, l.compose(cv::Vec3d(0, 0, lo + fraction * (hi - lo) * u(rng))));
            continue;
        }
        const double phi = 2 * CV_PI * u(rng), r = fraction * std::sqrt(u(rng));
        const double c = std::cos(phi), s = std::sin(phi);
        const double a1 = c >= 0 ? l.swing1[1] : -l.swing1[0];
        const double a2 = s >= 0 ? l.swing2[1] : -l.swing2[0];
        const double mid = 0.5 * (l.twist[0] + l.twist[1]), half = 0.5 * (l.twist[1] - l.twist[0]);
        pose.setRotation(j, l.compose(cv::Vec3d(r * a1 * c, r * a2 * s, mid + fraction * half * (2 * u(rng) - 1))));
    }
    const cv::Vec4d heading = axisAngleQuaternion(cv::Vec3d(0, 0, 1), 2 * CV_PI * u(rng));
    const cv::Vec4d tilt = axisAngleQuaternion(cv::Vec3d(u(rng) - 0.5, u(rng) - 0.5, 0) + cv::Vec3d(1e-3, 0, 0),
                                               max_tilt * u(rng));
    pose.setRootOrientation(quaternionProduct(heading, tilt));
    pose.root_position = cv::Vec3d(20 * (u(rng) - 0.5), 20 * (u(rng) - 0.5), 0);
    standOnFloor(body, pose);
    return pose;
}

//! A camera 12-35 degrees above the horizon looking at the player, who is `height_px` tall in a 1920x1080 image.
inline cv::sportpose::PinholeCamera cameraOnPlayer(const cv::Vec3d& target, double stature, double height_px,
                                                   std::mt19937& rng)
{
    const double elevation = uniform(rng, 12, 35) * CV_PI / 180, azimuth = uniform(rng, -CV_PI, CV_PI);
    const double distance = uniform(rng, 20, 70);
    const cv::Vec3d position = target + distance * cv::Vec3d(std::cos(elevation) * std::cos(azimuth),
                                                             std::cos(elevation) * std::sin(azimuth),
                                                             std::sin(elevation));
    return lookAtCamera(height_px * distance / stature, cv::Point2d(959.5, 539.5), position, target);
}

//! What a user marks: every key-point (plus noise), depth hints where the joint is more than `hint_min_m` nearer
//! or farther than its parent (along the joint's line of sight, as the solver reads a hint), contacts where an ankle is
//! within `contact_m` of its sole height.
inline cv::sportpose::ScenePlayerKeyframe markPlayer(const cv::sportpose::BodyDimensions& body,
                                                     const cv::sportpose::BodyPose& pose,
                                                     const cv::sportpose::PinholeCamera& camera, int frame,
                                                     double noise_px, double hint_min_m, double contact_m,
                                                     std::mt19937& rng)
{
    using namespace cv::sportpose;
    std::normal_distribution<double> noise(0, noise_px > 0 ? noise_px : 1);
    ScenePlayerKeyframe k;
    k.frame = frame;
    const std::vector<cv::Vec3d> features = posingFeatures(body, pose);
    for (int f = 0; f < FEATURE_COUNT; ++f)
    {
        k.keypoints[f] = camera.project(features[f]);
        if (noise_px > 0)
            k.keypoints[f] += cv::Point2d(noise(rng), noise(rng));
        k.marked[f] = 1;
        const int parent = depthHintParent(f);
        if (parent >= 0)
        {
            // Along the joint's line of sight: before (+1) or beyond (-1) the point closest to the parent.
            const cv::Vec3d eye = camera.position(), d = cv::normalize(features[f] - eye);
            const double ahead = d.dot(features[parent] - eye) - d.dot(features[f] - eye);
            if (std::abs(ahead) > hint_min_m)
                k.depth_hints[f] = ahead > 0 ? 1 : -1;
        }
    }
    for (int f : {FEATURE_L_ANKLE, FEATURE_R_ANKLE})
        if (std::abs(features[f][2] - body.ankle_height) < contact_m)
            k.contacts[f] = 1;
    return k;
}

//! What a user who answers "nearer, farther or the same depth?" adds to markPlayer()'s marks: every joint that may
//! carry a hint and got none (within its `hint_min_m` of its parent's depth) is marked at its parent's depth.
inline void markSameDepth(cv::sportpose::ScenePlayerKeyframe& k)
{
    using namespace cv::sportpose;
    k.same_depth.assign(FEATURE_COUNT, 0);
    for (int f = 0; f < FEATURE_COUNT; ++f)
        k.same_depth[f] = depthHintParent(f) >= 0 && k.marked[f] && k.depth_hints[f] == 0;
}

/** Every setting of the player fit in one struct: the public Params and the fit's tuning (fit/fit_tuning.hpp). No
learned pose prior unless a test sets one (use_pose_prior and pose_prior): the synthetic players' limbs are drawn at
random within the joint limits, not from the motion capture the shipped prior learned, and the tests of a prior
train their own. */
struct FitterSettings : cv::sportpose::PlayerFitter::Params, cv::sportpose::detail::FitTuning
{
    FitterSettings() { use_pose_prior = false; }
};

//! The fitter of @p settings.
inline cv::Ptr<cv::sportpose::PlayerFitter> createFitter(const FitterSettings& settings = FitterSettings(),
                                                         const cv::sportpose::JointLimits& limits =
                                                             cv::sportpose::JointLimits())
{
    return cv::sportpose::detail::createPlayerFitter(settings, settings, limits);
}

//! The fitter's options for marks that are exact: the priors on the pose that bias them (the trunk upright, the
//! hips' and shoulders' rotation near neutral) off, and no floor contacts guessed for a player marked without any
//! (the synthetic players stand on their lowest point, toe or heel, not on their soles).
inline FitterSettings exactMarksParams()
{
    FitterSettings p;
    p.upright_sigma_deg = 0;
    p.hip_rotation_sigma_deg = 0;
    p.shoulder_rotation_sigma_deg = 0;
    p.infer_contacts = false;
    return p;
}

}  // namespace sportpose_test

#endif
