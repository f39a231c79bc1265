// This file is part of sportpose, a module in the style of OpenCV contrib.
// The multibody fit of one player (paper section 3.3): trunk, limbs on their rays, constrained IK, and the body
// dimensions by LM over all key-frames.
#include "precomp.hpp"
#include "contact_stance.hpp"
#include "limb_rays.hpp"
#include "limb_placement_path.hpp"
#include "limb_sides.hpp"
#include "player_guesses.hpp"
#include "player_limbs.hpp"
#include "player_marks.hpp"
#include "body_parameters.hpp"
#include "ray_bundle.hpp"
#include "trunk_spikes.hpp"
#include "whole_body_refinement.hpp"

#include <array>
#include <functional>
#include <utility>

#include "opencv2/sportpose/interpolation.hpp"
#include "opencv2/sportpose/player_fitter.hpp"
#include "opencv2/sportpose/skeleton.hpp"
#include "opencv2/sportpose/trunk_fitter.hpp"

namespace cv {
namespace sportpose {

namespace {

// metres: how far a key-frame refined alone after the whole-body refinement (a trunk spike's repair, the choice of
// limb sides) may move its root from where that refinement put it. Alone, nothing but its size holds a key-frame
// without a contact along its line of sight. The root's motion prior (5 m/s^2 at key-frames 0.2 s apart) holds a
// key-frame's root within about 0.1 m of its neighbours' line in the middle of a sequence and 0.2 m at an end.
const double kAloneRootSigma = 0.2;

// The camera of each of the player's key-frames: the nearest camera key-frame's.
std::vector<PinholeCamera> keyframeCamerasOf(const ScenePlayer& player, const KeyframeCameras& cameras)
{
    std::vector<PinholeCamera> out;
    for (const ScenePlayerKeyframe& kf : player.keyframes)
        out.push_back(cameras.nearest(kf.frame));
    return out;
}

// A key-frame that could not be solved: why, and nothing half-solved left in it.
void markFailed(const cv::Exception& e, PlayerKeyframeFit& out)
{
    out.ok = false;
    out.failure = e.err;
    out.pose = BodyPose();
    out.features.clear();
}

// The residual of every marked key-point and their mean, for a solved key-frame (out.features set).
void scoreReprojection(const ScenePlayerKeyframe& kf, const PinholeCamera& camera, PlayerKeyframeFit& out)
{
    double sum = 0;
    int n = 0;
    for (int f = 0; f < FEATURE_COUNT; ++f)
    {
        if (!kf.marked[f])
            continue;
        if (!(camera.toCamera(out.features[f])[2] > 0))
            CV_Error_(ERROR_UNSOLVABLE_GEOMETRY, ("key-point %s ends up behind the camera", posingFeatureName(f).c_str()));
        out.residuals_px[f] = norm(camera.project(out.features[f]) - kf.keypoints[f]);
        sum += out.residuals_px[f];
        ++n;
    }
    out.reprojection_px = n ? sum / n : 0.0;
    out.ok = std::isfinite(out.reprojection_px);
    if (!out.ok)
        out.failure = "the fit is not finite";
}

// The pose with each foot level (its heading that of the shank): no feature sees a foot.
BodyPose levelFeet(const BodyDimensions& body, const BodyPose& pose)
{
    const BodyKinematics kin = forwardKinematics(body, pose);
    BodyPose level = pose;
    for (int side = 0; side < 2; ++side)
    {
        const int knee = side ? JOINT_R_KNEE : JOINT_L_KNEE, ankle = side ? JOINT_R_ANKLE : JOINT_L_ANKLE;
        Matx33d world_R_knee;
        Rodrigues(rvecFromQuaternion(kin.orientations[knee]), world_R_knee);
        Vec4d knee_R_ankle;
        if (detail::levelFootRotation(world_R_knee, knee_R_ankle))
            level.setRotation(ankle, knee_R_ankle);
    }
    return level;
}

// Which ray-sphere root each limb joint took (0 nearer, 1 farther), and the trunk's branch: fixed while the body
// dimensions are fitted, so that the residual is a smooth function of them.
struct KeyframeChoices
{
    std::array<int, FEATURE_COUNT> root{};
    TrunkFit trunk;                 // after the contacts' depth correction
    std::vector<Vec3d> targets;     // the IK targets: trunk features, limb joints on their rays
    std::vector<uchar> present;
    // Per limb (kPlacedLimbs order), every placement of its joints that was considered, with its limit cost.
    std::array<std::vector<detail::LimbPlacement>, 4> placements;
};

// The stature a body fit holds, how firmly (relative), and the spread of the trunk's proportions. With the stature
// known, the trunk's size is seen at the depth that the contacts and the stature pin, and a real trunk can be
// 20 % off the table (doc/multibody_fit.md: CMU 13's shoulders); with it unknown, the trunk's size is what sets
// the scale, and its proportions are held as firmly as the limbs'.
struct StaturePrior
{
    double stature, sigma, trunk_sigma;
    bool given;  //!< the player's own stature (or a known body), not the typical one
};

class PlayerFitterImpl CV_FINAL : public PlayerFitter
{
public:
    PlayerFitterImpl(const Params& p, const JointLimits& limits) : limits_(limits), trunk_(TrunkEPnPFitter::create())
    {
        setParams(p);
    }

    Params getParams() const CV_OVERRIDE { return params_; }
    void setParams(const Params& p) CV_OVERRIDE
    {
        CV_CheckGT(p.point_sigma_px, 0.0, "PlayerFitter: point_sigma_px must be positive");
        CV_CheckGT(p.stature_prior, 0.0, "PlayerFitter: stature_prior must be positive");
        CV_CheckGT(p.stature_sigma, 0.0, "PlayerFitter: stature_sigma must be positive");
        CV_CheckGT(p.given_stature_sigma, 0.0, "PlayerFitter: given_stature_sigma must be positive");
        CV_CheckGT(p.proportion_sigma, 0.0, "PlayerFitter: proportion_sigma must be positive");
        CV_CheckGT(p.given_stature_trunk_sigma, 0.0, "PlayerFitter: given_stature_trunk_sigma must be positive");
        CV_CheckGT(p.trunk_sigma, 0.0, "PlayerFitter: trunk_sigma must be positive");
        CV_CheckGT(p.width_sigma, 0.0, "PlayerFitter: width_sigma must be positive");
        CV_CheckGE(p.max_body_iterations, 0, "PlayerFitter: max_body_iterations must be non-negative");
        CV_CheckGE(p.hint_margin, 0.0, "PlayerFitter: hint_margin must be non-negative");
        CV_CheckGE(p.same_depth_tolerance, 0.0, "PlayerFitter: same_depth_tolerance must be non-negative");
        CV_CheckGE(p.root_smoothness, 0.0, "PlayerFitter: root_smoothness must be in [0, 1e6]");
        CV_CheckLE(p.root_smoothness, 1e6, "PlayerFitter: root_smoothness must be in [0, 1e6]");
        CV_CheckGE(p.pose_prior_weight, 0.0, "PlayerFitter: pose_prior_weight must be in [0, 1e6]");
        CV_CheckLE(p.pose_prior_weight, 1e6, "PlayerFitter: pose_prior_weight must be in [0, 1e6]");
        CV_CheckGE(p.pose_prior_hint_margin, 0.0, "PlayerFitter: pose_prior_hint_margin must be non-negative");
        CV_CheckGE(p.pose_prior_refinement_weight, 0.0, "PlayerFitter: pose_prior_refinement_weight must be in [0, 1e6]");
        CV_CheckLE(p.pose_prior_refinement_weight, 1e6, "PlayerFitter: pose_prior_refinement_weight must be in [0, 1e6]");
        if (!p.pose_prior.empty() && !p.pose_prior->isTrained())
            CV_Error(Error::StsBadArg, "PlayerFitter: pose_prior is not trained");
        CV_CheckGE(p.upright_sigma_deg, 0.0, "PlayerFitter: upright_sigma_deg must be in [0, 90)");
        CV_CheckLT(p.upright_sigma_deg, 90.0, "PlayerFitter: upright_sigma_deg must be in [0, 90)");
        CV_CheckGE(p.hip_rotation_sigma_deg, 0.0, "PlayerFitter: hip_rotation_sigma_deg must be in [0, 90)");
        CV_CheckLT(p.hip_rotation_sigma_deg, 90.0, "PlayerFitter: hip_rotation_sigma_deg must be in [0, 90)");
        CV_CheckGE(p.shoulder_rotation_sigma_deg, 0.0, "PlayerFitter: shoulder_rotation_sigma_deg must be in [0, 90)");
        CV_CheckLT(p.shoulder_rotation_sigma_deg, 90.0, "PlayerFitter: shoulder_rotation_sigma_deg must be in [0, 90)");
        CV_CheckGE(p.root_acceleration_sigma, 0.0, "PlayerFitter: root_acceleration_sigma must be non-negative");
        CV_CheckGE(p.trunk_acceleration_sigma, 0.0, "PlayerFitter: trunk_acceleration_sigma must be non-negative");
        CV_CheckGE(p.trunk_spike_deg, 0.0, "PlayerFitter: trunk_spike_deg must be in [0, 180)");
        CV_CheckLT(p.trunk_spike_deg, 180.0, "PlayerFitter: trunk_spike_deg must be in [0, 180)");
        CV_CheckGT(p.trunk_spike_sigma, 0.0, "PlayerFitter: trunk_spike_sigma must be positive");
        CV_CheckGE(p.inferred_contact_band, 0.0, "PlayerFitter: inferred_contact_band must be non-negative");
        CV_CheckGE(p.guess_passes, 0, "PlayerFitter: guess_passes must be non-negative");
        params_ = p;
    }

    PlayerKeyframeFit fitKeyframe(const ScenePlayerKeyframe& keyframe, const PinholeCamera& camera,
                                  const BodyDimensions& body, const BodyPose& initial) const CV_OVERRIDE
    {
        detail::checkKeyframeMarks(keyframe, "key-frame " + std::to_string(keyframe.frame));
        if (!params_.adjust_on_rays)
        {
            KeyframeChoices choices;
            std::vector<PlayerKeyframeFit> fits = {solveKeyframe(keyframe, camera, body, initial, nullptr, &choices)};
            if (params_.refine_whole_body)
            {
                BodyDimensions fixed_body = body;
                // One key-frame with a known body is the interactive case (the annotator's live fit, under 100 ms
                // for the whole round trip): a few LM iterations take most of the gain.
                refineWholeBody({&keyframe}, {camera}, fits, fixed_body, {body.stature(), 1.0, params_.proportion_sigma, true},
                                false, 0, nullptr, 15);
            }
            return fits[0];
        }
        BodyDimensions fixed_body = body;
        return fitTogether({&keyframe}, {camera}, fixed_body, body.stature(), 1.0, false, initial)[0];
    }

    PlayerFit fit(const ScenePlayer& player, const KeyframeCameras& cameras) const CV_OVERRIDE;
    // fit() of the player as marked, without inferring contacts. @p told: the player as the user marked it, where
    // @p player carries guesses (WholeBodyKeyframe::told; null: @p player is as marked).
    PlayerFit fitAsMarked(const ScenePlayer& player, const KeyframeCameras& cameras,
                          const ScenePlayer* told = nullptr) const;
    // fit() with Params::adjust_on_rays.
    PlayerFit fitOnRays(const ScenePlayer& player, const KeyframeCameras& cameras, const ScenePlayer* told) const;

    // One key-frame. With `fixed`, the trunk is refined from its stored pose and the roots are those stored;
    // otherwise everything is chosen afresh and written to `chosen`, the trunk refined from `trunk_branch` if given
    // (another branch of its planar ambiguity). A key-frame without a floor contact stands at @p stand_distance
    // from the camera where that is finite (standDistances()). Never throws: a failure is reported in the
    // result.
    PlayerKeyframeFit solveKeyframe(const ScenePlayerKeyframe& kf, const PinholeCamera& camera,
                                    const BodyDimensions& body, const BodyPose& initial, const KeyframeChoices* fixed,
                                    KeyframeChoices* chosen, const TrunkFit* trunk_branch = nullptr,
                                    double stand_distance = std::numeric_limits<double>::quiet_NaN()) const;

    // The constrained IK on given targets, and the residuals of the marks.
    PlayerKeyframeFit finishKeyframe(const ScenePlayerKeyframe& kf, const PinholeCamera& camera,
                                     const BodyDimensions& body, const std::vector<Vec3d>& targets,
                                     const std::vector<uchar>& present, const BodyPose& start) const;

    // Key-frames solved one by one, then adjusted together (with the body when `fit_body`); `body` in: the start,
    // out: the fitted body.
    std::vector<PlayerKeyframeFit> fitTogether(const std::vector<const ScenePlayerKeyframe*>& kfs,
                                               const std::vector<PinholeCamera>& cameras, BodyDimensions& body,
                                               double stature_prior, double stature_sigma, bool fit_body,
                                               const BodyPose& initial) const;

    // The whole-body refinement (Params::refine_whole_body) of the solved key-frames of @p fits, with the body
    // when `fit_body`. Where it fails (a joint behind the camera, a foot through the floor), the sequential fit is
    // kept. @p told: the player as the user marked it, or null (fitAsMarked()).
    void refineWholeBody(const std::vector<const ScenePlayerKeyframe*>& kfs, const std::vector<PinholeCamera>& cameras,
                         std::vector<PlayerKeyframeFit>& fits, BodyDimensions& body, const StaturePrior& prior,
                         bool fit_body, double fps, const ScenePlayer* told, int max_iterations = 200) const;

    // Where each key-frame without a contact starts from the camera (detail::standDistances()), NaN elsewhere.
    // Only with the root's motion prior, whose assumption it shares: key-frames near in time are near in space
    // (with it off, the key-frames are independent poses; a test of the rotation priors has them up to 20 m apart).
    std::vector<double> standDistances(const ScenePlayer& player, const std::vector<PinholeCamera>& cameras,
                                       const BodyDimensions& body) const
    {
        if (!(params_.root_acceleration_sigma > 0))
            return std::vector<double>(player.keyframes.size(), std::numeric_limits<double>::quiet_NaN());
        return detail::standDistances(player, cameras, body);
    }

    // Key-frame @p kf refined alone by the whole-body refinement with @p body held (@p options: fit_body off), from
    // and into @p pose; returns the refinement's final cost. Throws as detail::refineWholeBody() does. @p told: the
    // key-frame as the user marked it where @p kf carries guesses (WholeBodyKeyframe::told).
    double refinedAlone(const ScenePlayerKeyframe& kf, const PinholeCamera& camera, const BodyDimensions& body,
                        const detail::WholeBodyOptions& options, BodyPose& pose,
                        const ScenePlayerKeyframe* told = nullptr, double root_anchor_sigma = 0,
                        const Vec3d& root_anchor = Vec3d()) const;

    // A pose as the whole-body refinement left it (feet above the floor as they will be levelled) made final in @p f:
    // the feet levelled within the ankles' limits, the limbs of a foot that still dips re-solved, the marks scored.
    // False when a joint ends up behind the camera or the fit is not finite. @p floor_ik: made at first need.
    bool finishRefinedPose(const ScenePlayerKeyframe& kf, const PinholeCamera& camera, const BodyDimensions& body,
                           PlayerKeyframeFit& f, Ptr<ConstrainedIKSkeleton>& floor_ik) const;

    // Of @p count starts for key-frame @p kf, each made by @p make (into the fit it is given; false: no such start)
    // and refined by @p refine (from and into the pose; returns the cost it ends at), the one that ends cheapest
    // and below @p own_cost, made final by finishRefinedPose(); not ok where none does. A start whose making or
    // refinement throws (a joint behind the camera) is not taken.
    PlayerKeyframeFit cheapestStart(const ScenePlayerKeyframe& kf, const PinholeCamera& camera,
                                    const BodyDimensions& body, size_t count, double own_cost,
                                    const std::function<bool(size_t, PlayerKeyframeFit&)>& make,
                                    const std::function<double(BodyPose&)>& refine,
                                    Ptr<ConstrainedIKSkeleton>& floor_ik) const;

    // The priors of a player's body fits: its given stature, or the typical one.
    StaturePrior staturePrior(const ScenePlayer& player) const
    {
        if (player.stature > 0)
            return {player.stature, params_.given_stature_sigma, params_.given_stature_trunk_sigma, true};
        // A floor contact pins the player's depth, and so the trunk's size in metres; without one the trunk's size is
        // what sets the scale, and is held as the limbs are (eval-mocap automatic mode, seed 1: rr-MPJPE 128.5 mm at
        // proportion_sigma, 138.6 mm at trunk_sigma).
        return {params_.stature_prior, params_.stature_sigma,
                detail::hasFloorContact(player) ? params_.trunk_sigma : params_.proportion_sigma, false};
    }

    // Where the image does not tell the trunk's planar branches apart, each solved key-frame takes the branch on
    // which the whole body (limbs, hints, contacts, limits) is explained best: each candidate solved and refined
    // alone, on the starting body (Params::choose_trunk_by_body).
    void chooseTrunkBranches(const ScenePlayer& player, const std::vector<PinholeCamera>& cameras,
                             const BodyDimensions& body, const StaturePrior& prior,
                             std::vector<PlayerKeyframeFit>& fits, std::vector<KeyframeChoices>& choices) const;

    // The whole-body refinement's options for a player with this prior.
    detail::WholeBodyOptions wholeBodyOptions(const StaturePrior& prior, bool fit_body, double fps,
                                              int max_iterations) const;

    // The limb roots that no hint decides, chosen jointly over the solved key-frames in time order
    // (smoothestLimbPlacements); the key-frames whose roots change are solved again with them.
    void chooseRootsOverTime(const ScenePlayer& player, const std::vector<PinholeCamera>& cameras,
                             const BodyDimensions& body, std::vector<PlayerKeyframeFit>& fits,
                             std::vector<KeyframeChoices>& choices) const;

    // After the whole-body refinement, each key-frame whose trunk turns away from where its neighbours agree it is
    // (detail::findTrunkSpikes()) solved again from each trunk branch and from its neighbours' trunk, refined alone
    // on the fitted body, keeping the least cost plus the distance from its neighbours' trunk
    // (Params::trunk_spike_deg, trunk_spike_sigma).
    void repairTrunkSpikes(const ScenePlayer& player, const std::vector<PinholeCamera>& cameras, PlayerFit& out,
                           const StaturePrior& prior) const;

    // After the whole-body refinement, each solved key-frame's limbs tried on the other sides of their depth
    // ambiguity (detail::mirroredLimbTargets()), each start solved by the IK and refined alone on the fitted body
    // with every term, the pose prior's too; a start that ends cheaper than the key-frame's own pose refined alone
    // replaces it (Params::choose_limb_sides). @p told as in refineWholeBody().
    void chooseLimbSides(const ScenePlayer& player, const std::vector<PinholeCamera>& cameras, PlayerFit& out,
                         const StaturePrior& prior, const ScenePlayer* told) const;

private:
    // The body's scale and the trunk's depth trade off, and root choices made at a wrong scale can trap the LM: a
    // golden-section search over the stature of the table's proportions, every key-frame solved afresh at each,
    // starts it near the scale the marks tell (the floor contacts are what make it observable). @p prior: the
    // given stature or the typical one, with Params::stature_sigma (a start, not the body fit's prior).
    double searchStature(const ScenePlayer& player, const KeyframeCameras& cameras, double prior) const
    {
        const double log_prior = std::log(prior);
        // A key-frame in the air stands where its size says here, not where its neighbours do
        // (standDistances()): at a held depth the table's body of each stature makes its pose's size vote on the
        // scale, and a jump's tuck is no table pose (CMU 13_40, hints, seed 1: stature 1.66 -> 1.75 m, rr-MPJPE
        // 36.7 -> 72.8 mm; 41 without it here; doc/accuracy.md, session 25).
        auto cost = [&](double log_stature) {
            const BodyDimensions body(std::exp(log_stature));
            double c = std::pow((log_stature - log_prior) / params_.stature_sigma, 2);
            for (const ScenePlayerKeyframe& kf : player.keyframes)
            {
                const PlayerKeyframeFit f =
                    solveKeyframe(kf, cameras.nearest(kf.frame), body, BodyPose(), nullptr, nullptr);
                if (!f.ok)
                    continue;
                for (int i = 0; i < FEATURE_COUNT; ++i)
                    if (kf.marked[i])
                        c += std::pow(f.residuals_px[i] / params_.point_sigma_px, 2);
            }
            return c;
        };
        const double golden = 0.5 * (std::sqrt(5.0) - 1);
        double lo = std::log(1.2), hi = std::log(2.3);
        double a = hi - golden * (hi - lo), b = lo + golden * (hi - lo);
        double ca = cost(a), cb = cost(b);
        for (int i = 0; i < 10; ++i)  // the bracket shrinks to 0.5 % of the stature; LM does the rest
        {
            if (ca < cb)
            {
                hi = b, b = a, cb = ca;
                a = hi - golden * (hi - lo);
                ca = cost(a);
            }
            else
            {
                lo = a, a = b, ca = cb;
                b = lo + golden * (hi - lo);
                cb = cost(b);
            }
        }
        return std::exp(ca < cb ? a : b);
    }

    Params params_;
    JointLimits limits_;
    Ptr<TrunkEPnPFitter> trunk_;
};

PlayerKeyframeFit PlayerFitterImpl::solveKeyframe(const ScenePlayerKeyframe& kf, const PinholeCamera& camera,
                                                  const BodyDimensions& body, const BodyPose& initial,
                                                  const KeyframeChoices* fixed, KeyframeChoices* chosen,
                                                  const TrunkFit* trunk_branch, double stand_distance) const
{
    PlayerKeyframeFit out;
    out.frame = kf.frame;
    out.residuals_px.assign(FEATURE_COUNT, std::numeric_limits<double>::quiet_NaN());
    try
    {
        const std::vector<Vec3d> rest = restPelvisFrameFeatures(body);
        const TrunkFit* trunk_start = fixed ? &fixed->trunk : trunk_branch;
        TrunkFit trunk = trunk_start ? trunk_->refine(camera, kf.keypoints, kf.marked, body, *trunk_start)
                               : trunk_->fit(camera, kf.keypoints, kf.marked, body);
        // On a fixed branch too: its refinement puts the trunk back where its size alone says.
        detail::standOverContacts(kf, camera, body, rest, trunk);
        if (std::isfinite(stand_distance))
            detail::standAtDistance(camera, rest, stand_distance, trunk);
        if (!fixed && params_.adjust_on_rays)
            detail::reachContacts(kf, camera, body, rest, trunk);
        if (chosen)
            chosen->trunk = trunk;

        // The rigid trunk fixes pelvis, hips, shoulders and head, marked or not.
        std::vector<Vec3d> targets(FEATURE_COUNT);
        std::vector<uchar> present(FEATURE_COUNT, 0);
        for (int f : trunkFeatures())
        {
            targets[f] = trunk.world_R_pelvis * rest[f] + trunk.world_t_pelvis;
            present[f] = 1;
        }
        const Vec3d eye = camera.position();
        const Ptr<ConstrainedIKSkeleton> ik = ConstrainedIKSkeleton::create(body, limits_);
        BodyPose start = initial;
        if (start.rotations.empty())
        {
            start = BodyPose::rest(body);
            start.root_position = targets[FEATURE_PELVIS];
        }

        // The root choices of a limb are compared on the trunk solved once (the limbs hang from it, chains 2-5).
        BodyPose trunk_pose;
        bool trunk_solved = false;
        for (size_t limb_index = 0; limb_index < detail::kPlacedLimbs.size(); ++limb_index)
        {
            const detail::LimbSpec& limb = detail::kPlacedLimbs[limb_index];
            const double upper = body.*limb.upper, lower = body.*limb.lower;
            // The candidate positions of mid and end for a choice of roots.
            auto place = [&](int mid_root, int end_root, Vec3d& mid, Vec3d& end, bool& has_mid, bool& has_end) {
                has_mid = kf.marked[limb.mid] != 0;
                has_end = kf.marked[limb.end] != 0;
                const Vec3d& root = targets[limb.root];
                if (has_mid)
                {
                    const Vec3d d = camera.rayDirection(kf.keypoints[limb.mid]);
                    if (!(kf.contacts[limb.mid] &&
                          detail::rayAtHeight(eye, d, detail::contactHeight(limb.mid, body), mid)))
                    {
                        const detail::RaySphereRoots r = detail::raySphere(eye, d, root, upper);
                        mid = mid_root ? r.farther : r.nearer;
                    }
                }
                if (has_end)
                {
                    const Vec3d d = camera.rayDirection(kf.keypoints[limb.end]);
                    if (!(kf.contacts[limb.end] &&
                          detail::rayAtHeight(eye, d, detail::contactHeight(limb.end, body), end)))
                    {
                        // Without its middle joint the end is only known to be within reach of the root.
                        const detail::RaySphereRoots r =
                            has_mid ? detail::raySphere(eye, d, mid, lower) : detail::raySphere(eye, d, root, upper + lower);
                        end = has_mid ? (end_root ? r.farther : r.nearer) : r.nearer;
                        if (!has_mid)
                        {
                            // The ray point nearest the root, when within reach, is the least committal choice.
                            const double s = std::max(d.dot(root - eye), 0.0);
                            const Vec3d closest = eye + s * d;
                            if (norm(closest - root) <= upper + lower)
                                end = closest;
                        }
                    }
                }
            };
            // Candidate root choices: a depth hint decides (+1 the nearer root, -1 the farther: "nearer than its
            // parent" read along the joint's own line of sight); without one both roots are tried and the one the
            // joint limits accept best is kept.
            std::vector<int> mid_options = {0}, end_options = {0};
            auto options = [&](int feature) {
                const int hint = kf.depth_hints[feature];
                return hint > 0 ? std::vector<int>{0} : hint < 0 ? std::vector<int>{1} : std::vector<int>{0, 1};
            };
            if (fixed)
            {
                mid_options = {fixed->root[limb.mid]};
                end_options = {fixed->root[limb.end]};
            }
            else
            {
                if (kf.marked[limb.mid] && !kf.contacts[limb.mid])
                    mid_options = options(limb.mid);
                if (kf.marked[limb.end] && kf.marked[limb.mid] && !kf.contacts[limb.end])
                    end_options = options(limb.end);
            }
            double best_cost = std::numeric_limits<double>::infinity();
            int best_mid = mid_options[0], best_end = end_options[0];
            auto record = [&](int m, int e, const Vec3d& mid, const Vec3d& end, bool has_mid, bool has_end,
                              double cost, double prior_cost) {
                if (!chosen)
                    return;
                detail::LimbPlacement placement;
                placement.mid_root = m, placement.end_root = e, placement.limit_cost = cost;
                placement.prior_cost = prior_cost;
                placement.has_mid = has_mid, placement.has_end = has_end;
                placement.mid = mid - targets[limb.root], placement.end = end - targets[limb.root];
                chosen->placements[limb_index].push_back(placement);
            };
            if (chosen)
                chosen->placements[limb_index].clear();
            if (mid_options.size() * end_options.size() > 1)
            {
                if (!trunk_solved)
                {
                    std::vector<uchar> trunk_only(FEATURE_COUNT, 0);
                    for (int f : trunkFeatures())
                        trunk_only[f] = 1;
                    trunk_pose = ik->solve(targets, trunk_only, start);
                    trunk_solved = true;
                }
                for (int m : mid_options)
                    for (int e : end_options)
                    {
                        Vec3d mid, end;
                        bool has_mid, has_end;
                        place(m, e, mid, end, has_mid, has_end);
                        std::vector<Vec3d> t = targets;
                        std::vector<uchar> p(FEATURE_COUNT, 0);
                        if (has_mid)
                            t[limb.mid] = mid, p[limb.mid] = 1;
                        if (has_end)
                            t[limb.end] = end, p[limb.end] = 1;
                        // How far the feasible pose must stay from the targets: zero when the limits allow them.
                        const std::vector<Vec3d> achieved =
                            posingFeatures(body, ik->solveLimbs(t, p, trunk_pose));
                        double cost = 0;
                        if (has_mid)
                            cost += norm(achieved[limb.mid] - mid);
                        if (has_end)
                            cost += norm(achieved[limb.end] - end);
                        // The pose prior judges the whole limb: only where both of its joints are placed, and one
                        // of them is open (a joint marked at its parent's depth is the user's word: with the
                        // prior also weighing those, the goal setting went from 46.4 to 51.0 mm rr-MPJPE).
                        double prior_cost = 0;
                        if (!params_.pose_prior.empty() && has_mid && has_end &&
                            (detail::sideLeftOpen(kf, limb.mid) || detail::sideLeftOpen(kf, limb.end)))
                            prior_cost = params_.pose_prior_weight * params_.pose_prior->limbCost(limb.end, t);
                        record(m, e, mid, end, has_mid, has_end, cost, prior_cost);
                        if (cost + prior_cost < best_cost - 1e-9)
                        {
                            best_cost = cost + prior_cost;
                            best_mid = m;
                            best_end = e;
                        }
                    }
            }
            Vec3d mid, end;
            bool has_mid, has_end;
            place(best_mid, best_end, mid, end, has_mid, has_end);
            if (mid_options.size() * end_options.size() == 1)
                record(best_mid, best_end, mid, end, has_mid, has_end, 0.0, 0.0);
            if (has_mid)
                targets[limb.mid] = mid, present[limb.mid] = 1;
            if (has_end)
                targets[limb.end] = end, present[limb.end] = 1;
            if (chosen)
            {
                chosen->root[limb.mid] = best_mid;
                chosen->root[limb.end] = best_end;
            }
        }

        if (chosen)
        {
            chosen->targets = targets;
            chosen->present = present;
        }
        out.pose = ik->solve(targets, present, start);
        out.features = posingFeatures(body, out.pose);
        scoreReprojection(kf, camera, out);
    }
    catch (const cv::Exception& e)
    {
        markFailed(e, out);
    }
    return out;
}

PlayerKeyframeFit PlayerFitterImpl::finishKeyframe(const ScenePlayerKeyframe& kf, const PinholeCamera& camera,
                                                   const BodyDimensions& body, const std::vector<Vec3d>& targets,
                                                   const std::vector<uchar>& present, const BodyPose& start) const
{
    PlayerKeyframeFit out;
    out.frame = kf.frame;
    out.residuals_px.assign(FEATURE_COUNT, std::numeric_limits<double>::quiet_NaN());
    try
    {
        const Ptr<ConstrainedIKSkeleton> ik = ConstrainedIKSkeleton::create(body, limits_);
        out.pose = ik->solve(targets, present, start);
        // No feature sees a foot, and one that follows its shank's tilt puts a toe or heel through the floor, which
        // lifts the leg off its targets: the feet are levelled (heading kept) and the IK run again.
        out.pose = ik->solve(targets, present, levelFeet(body, out.pose));
        out.features = posingFeatures(body, out.pose);
        scoreReprojection(kf, camera, out);
    }
    catch (const cv::Exception& e)
    {
        markFailed(e, out);
    }
    return out;
}

std::vector<PlayerKeyframeFit> PlayerFitterImpl::fitTogether(const std::vector<const ScenePlayerKeyframe*>& kfs,
                                                             const std::vector<PinholeCamera>& cameras,
                                                             BodyDimensions& body, double stature_prior,
                                                             double stature_sigma, bool fit_body,
                                                             const BodyPose& initial) const
{
    // First pass with the starting body: the trunk's branch of the planar ambiguity, the limb roots and a start
    // for every key-frame; the key-frames that cannot be solved at all are found here.
    std::vector<KeyframeChoices> choices(kfs.size());
    std::vector<PlayerKeyframeFit> fits;
    BodyPose previous = initial;
    for (size_t k = 0; k < kfs.size(); ++k)
    {
        fits.push_back(solveKeyframe(*kfs[k], cameras[k], body, previous, nullptr, &choices[k]));
        if (fits.back().ok)
            previous = fits.back().pose;
    }
    // All solvable key-frames adjusted together on the rays of their marks, with the body.
    std::vector<detail::RayBundleKeyframe> bundle;
    std::vector<size_t> index;
    for (size_t k = 0; k < kfs.size(); ++k)
    {
        if (!fits[k].ok)
            continue;
        detail::RayBundleKeyframe b;
        b.marks = kfs[k];
        b.camera = cameras[k];
        b.world_R_pelvis = choices[k].trunk.world_R_pelvis;
        b.world_t_pelvis = choices[k].trunk.world_t_pelvis;
        for (int f = 0; f < FEATURE_COUNT; ++f)
            if (kfs[k]->marked[f] && choices[k].present[f])
                b.points[f] = choices[k].targets[f];
        bundle.push_back(b);
        index.push_back(k);
    }
    if (bundle.empty())
        return fits;
    detail::RayBundleOptions o;
    o.fit_body = fit_body;
    o.point_sigma_px = params_.point_sigma_px;
    o.proportion_sigma = params_.proportion_sigma;
    o.width_proportion_sigma = params_.width_sigma;
    o.stature = stature_prior;
    o.stature_sigma = stature_sigma;
    body = detail::adjustRayBundle(bundle, body, o);

    // Final pass: the constrained IK on the adjusted targets.
    const std::vector<Vec3d> rest = restPelvisFrameFeatures(body);
    for (size_t i = 0; i < bundle.size(); ++i)
    {
        const size_t k = index[i];
        std::vector<Vec3d> targets(FEATURE_COUNT);
        std::vector<uchar> present(FEATURE_COUNT, 0);
        for (int f : trunkFeatures())
        {
            targets[f] = bundle[i].world_R_pelvis * rest[f] + bundle[i].world_t_pelvis;
            present[f] = 1;
        }
        // Each limb joint at its bone's exact length from its parent, on its ray (so that the IK can reproduce its
        // mark), at the ray-sphere root nearer the adjusted point; where the ray passes out of reach, its point
        // nearest the parent.
        const Vec3d eye = cameras[k].position();
        for (const detail::LimbSpec& limb : detail::kPlacedLimbs)
        {
            const double upper = body.*limb.upper, lower = body.*limb.lower;
            for (int f : {limb.mid, limb.end})
            {
                if (!kfs[k]->marked[f])
                    continue;
                const Vec3d adjusted = bundle[i].points[f];
                const int parent = f == limb.mid ? limb.root : limb.mid;
                targets[f] = adjusted;
                present[f] = 1;
                if (!present[parent])
                    continue;
                const Vec3d d = cameras[k].rayDirection(kfs[k]->keypoints[f]);
                const detail::RaySphereRoots r =
                    detail::raySphere(eye, d, targets[parent], f == limb.mid ? upper : lower);
                targets[f] = norm(r.nearer - adjusted) < norm(r.farther - adjusted) ? r.nearer : r.farther;
                // The IK lifts a sole below the floor (and the whole leg with it): keep the ankle above its height.
                const double lowest = (f == FEATURE_L_ANKLE || f == FEATURE_R_ANKLE) ? body.ankle_height : 0.0;
                Vec3d raised;
                if (targets[f][2] < lowest && detail::rayAtHeight(eye, d, lowest, raised))
                    targets[f] = raised;
            }
        }
        PlayerKeyframeFit f = finishKeyframe(*kfs[k], cameras[k], body, targets, present, fits[k].pose);
        if (f.ok)
            fits[k] = f;
    }
    return fits;
}

detail::WholeBodyOptions PlayerFitterImpl::wholeBodyOptions(const StaturePrior& prior, bool fit_body, double fps,
                                                            int max_iterations) const
{
    detail::WholeBodyOptions o;
    o.fit_body = fit_body;
    o.point_sigma_px = params_.point_sigma_px;
    o.proportion_sigma = params_.proportion_sigma;
    o.trunk_proportion_sigma = prior.trunk_sigma;
    o.width_proportion_sigma = params_.width_sigma;
    o.stature = prior.stature;
    o.stature_sigma = prior.sigma;
    o.hint_margin = params_.hint_margin;
    o.same_depth_tolerance = params_.same_depth_tolerance;
    o.upright_sigma = params_.upright_sigma_deg * CV_PI / 180;
    o.hip_twist_sigma = params_.hip_rotation_sigma_deg * CV_PI / 180;
    o.shoulder_twist_sigma = params_.shoulder_rotation_sigma_deg * CV_PI / 180;
    o.root_acceleration_sigma = params_.root_acceleration_sigma;
    o.trunk_acceleration_sigma = params_.trunk_acceleration_sigma;
    o.fps = fps;
    o.scale_body = !prior.given;  // an unknown stature: the contacts may rescale it
    o.max_iterations = max_iterations;
    o.pose_prior = params_.pose_prior.get();
    o.pose_prior_weight = params_.pose_prior_refinement_weight;
    return o;
}

double PlayerFitterImpl::refinedAlone(const ScenePlayerKeyframe& kf, const PinholeCamera& camera,
                                      const BodyDimensions& body, const detail::WholeBodyOptions& options,
                                      BodyPose& pose, const ScenePlayerKeyframe* told, double root_anchor_sigma,
                                      const Vec3d& root_anchor) const
{
    std::vector<detail::WholeBodyKeyframe> alone(1);
    alone[0].marks = &kf;
    alone[0].told = told;
    alone[0].camera = camera;
    alone[0].pose = pose;
    alone[0].root_anchor_sigma = root_anchor_sigma;
    alone[0].root_anchor = root_anchor;
    BodyDimensions held = body;
    const double cost = detail::refineWholeBody(alone, held, limits_, options).final_cost;
    pose = alone[0].pose;
    return cost;
}

bool PlayerFitterImpl::finishRefinedPose(const ScenePlayerKeyframe& kf, const PinholeCamera& camera,
                                         const BodyDimensions& body, PlayerKeyframeFit& f,
                                         Ptr<ConstrainedIKSkeleton>& floor_ik) const
{
    // Each foot level within its ankle's limits, as the refinement held it above the floor.
    f.pose = limits_.project(levelFeet(body, f.pose));
    // The floor is a stiff penalty in the refinement, and a foot that cannot be level within its ankle's limits
    // may still dip: the IK's floor step re-solves only the limbs through the floor.
    double lowest = 0;
    for (const Vec3d& p : forwardKinematics(body, f.pose).floor_points)
        lowest = std::min(lowest, p[2]);
    if (lowest < 0)
    {
        if (!floor_ik)
            floor_ik = ConstrainedIKSkeleton::create(body, limits_);
        f.pose = floor_ik->enforceConstraints(f.pose);
    }
    f.features = posingFeatures(body, f.pose);
    try
    {
        scoreReprojection(kf, camera, f);
    }
    catch (const cv::Exception&)
    {
        return false;
    }
    return f.ok;
}

PlayerKeyframeFit PlayerFitterImpl::cheapestStart(const ScenePlayerKeyframe& kf, const PinholeCamera& camera,
                                                 const BodyDimensions& body, size_t count, double own_cost,
                                                 const std::function<bool(size_t, PlayerKeyframeFit&)>& make,
                                                 const std::function<double(BodyPose&)>& refine,
                                                 Ptr<ConstrainedIKSkeleton>& floor_ik) const
{
    PlayerKeyframeFit best;
    double best_cost = own_cost;
    for (size_t i = 0; i < count; ++i)
    {
        PlayerKeyframeFit f;
        double cost;
        try
        {
            if (!make(i, f))
                continue;
            cost = refine(f.pose);
        }
        catch (const cv::Exception&)
        {
            continue;
        }
        if (cost < best_cost && finishRefinedPose(kf, camera, body, f, floor_ik))
        {
            best_cost = cost;
            best = f;
        }
    }
    return best;
}

void PlayerFitterImpl::refineWholeBody(const std::vector<const ScenePlayerKeyframe*>& kfs,
                                       const std::vector<PinholeCamera>& cameras, std::vector<PlayerKeyframeFit>& fits,
                                       BodyDimensions& body, const StaturePrior& prior, bool fit_body,
                                       double fps, const ScenePlayer* told, int max_iterations) const
{
    CV_Assert(!told || told->keyframes.size() == kfs.size());  // the same key-frames, in the same order
    std::vector<detail::WholeBodyKeyframe> refined;
    std::vector<size_t> index;
    for (size_t k = 0; k < kfs.size(); ++k)
    {
        if (!fits[k].ok)
            continue;
        detail::WholeBodyKeyframe w;
        w.marks = kfs[k];
        w.told = told ? &told->keyframes[k] : nullptr;
        w.camera = cameras[k];
        w.pose = fits[k].pose;
        refined.push_back(w);
        index.push_back(k);
    }
    if (refined.empty())
        return;
    const detail::WholeBodyOptions o = wholeBodyOptions(prior, fit_body, fps, max_iterations);
    BodyDimensions new_body = body;
    try
    {
        detail::refineWholeBody(refined, new_body, limits_, o);
    }
    catch (const cv::Exception&)
    {
        return;  // keep the sequential fit
    }
    std::vector<PlayerKeyframeFit> new_fits = fits;
    Ptr<ConstrainedIKSkeleton> floor_ik;  // made once, for the first key-frame that dips
    for (size_t i = 0; i < refined.size(); ++i)
    {
        PlayerKeyframeFit& f = new_fits[index[i]];
        f.pose = refined[i].pose;
        if (!finishRefinedPose(*kfs[index[i]], cameras[index[i]], new_body, f, floor_ik))
            return;  // a joint behind the camera: keep the sequential fit
    }
    fits = new_fits;
    body = new_body;
}

PlayerFit PlayerFitterImpl::fitOnRays(const ScenePlayer& player, const KeyframeCameras& cameras,
                                      const ScenePlayer* told) const
{
    PlayerFit out;
    out.id = player.id;
    const StaturePrior prior = staturePrior(player);
    out.body = BodyDimensions(prior.stature);
    std::vector<const ScenePlayerKeyframe*> kfs;
    for (const ScenePlayerKeyframe& kf : player.keyframes)
        kfs.push_back(&kf);
    const std::vector<PinholeCamera> kf_cameras = keyframeCamerasOf(player, cameras);
    std::vector<PlayerKeyframeFit> fits =
        fitTogether(kfs, kf_cameras, out.body, prior.stature, prior.sigma,
                    params_.fit_body && params_.max_body_iterations > 0, BodyPose());
    if (params_.refine_whole_body)
        refineWholeBody(kfs, kf_cameras, fits, out.body, prior, params_.fit_body, cameras.fps, told);
    bool any = false;
    for (const PlayerKeyframeFit& f : fits)
        any = any || f.ok;
    if (!any)
    {
        std::string why = fits.empty() ? "no key-frames" : fits[0].failure;
        CV_Error_(ERROR_UNSOLVABLE_GEOMETRY, ("player \"%s\": no key-frame could be solved (key-frame %d: %s)",
                                             player.id.c_str(), fits.empty() ? -1 : fits[0].frame, why.c_str()));
    }
    for (const PlayerKeyframeFit& f : fits)
    {
        if (!f.ok)
            out.failed_keyframes.push_back(f.frame);
        out.keyframes.push_back(f);
    }
    return out;
}

// Residuals of the body fit: reprojection of every marked key-point of every solvable key-frame (in units of
// the point noise), the segments' proportions (log ratio to their share of the stature) and the stature.
// Parameters: the log-lengths of the segments the posing features see, then the log-stature; the hand and foot
// segments, which no feature sees, follow the stature by their share.
class BodyFitCallback CV_FINAL : public LMSolver::Callback
{
public:
    BodyFitCallback(const PlayerFitterImpl& fitter, const PlayerFitter::Params& params, const ScenePlayer& player,
                    const std::vector<int>& keyframes, const std::vector<PinholeCamera>& all_cameras,
                    const std::vector<PinholeCamera>& cameras, const std::vector<KeyframeChoices>& choices,
                    const std::vector<BodyPose>& poses)
        : fitter_(fitter), params_(params), player_(player), keyframes_(keyframes), all_cameras_(all_cameras),
          cameras_(cameras), choices_(choices), poses_(poses)
    {
        const StaturePrior prior = fitter.staturePrior(player);
        log_stature_prior_ = std::log(prior.stature);
        stature_sigma_ = prior.sigma;
        proportion_sigmas_ = shape_.proportionSigmas(params.proportion_sigma, prior.trunk_sigma, params.width_sigma);
        n_residuals_ = (int)shape_.free.size() + 2;
        for (int k : keyframes_)
            n_residuals_ += 2 * player_.keyframes[k].markedCount();
    }

    int parameterCount() const { return shape_.count(); }

    //! The LM start of a body.
    Mat parametersOf(const BodyDimensions& body) const
    {
        Mat param(parameterCount(), 1, CV_64F);
        shape_.fromBody(body, param.ptr<double>());
        return param;
    }

    BodyDimensions bodyOf(const Mat& param) const
    {
        return shape_.toBody(param.ptr<double>());
    }

    bool residuals(const Mat& param, double* r) const
    {
        BodyDimensions body;
        try
        {
            body = bodyOf(param);
        }
        catch (const cv::Exception&)
        {
            return false;
        }
        int row = 0;
        const std::vector<double> stand = fitter_.standDistances(player_, all_cameras_, body);
        for (size_t i = 0; i < keyframes_.size(); ++i)
        {
            const ScenePlayerKeyframe& kf = player_.keyframes[keyframes_[i]];
            const PlayerKeyframeFit fit = fitter_.solveKeyframe(kf, cameras_[i], body, poses_[i], &choices_[i],
                                                                nullptr, nullptr, stand[keyframes_[i]]);
            if (!fit.ok)
                return false;
            for (int f = 0; f < FEATURE_COUNT; ++f)
            {
                if (!kf.marked[f])
                    continue;
                const Point2d d = cameras_[i].project(fit.features[f]) - kf.keypoints[f];
                r[row++] = d.x / params_.point_sigma_px;
                r[row++] = d.y / params_.point_sigma_px;
            }
        }
        const double log_stature = param.at<double>(shape_.count() - 1);
        for (size_t i = 0; i < shape_.free.size(); ++i)
            r[row++] = shape_.proportion(param.ptr<double>(), (int)i) / proportion_sigmas_[i];
        // The stature parameter is the body's own stature, and near the given (or typical) one.
        r[row++] = (std::log(body.stature()) - log_stature) / 0.005;
        r[row++] = (log_stature - log_stature_prior_) / stature_sigma_;
        return true;
    }

    bool compute(InputArray param_in, OutputArray err_out, OutputArray J_out) const CV_OVERRIDE
    {
        const Mat param = param_in.getMat().clone();
        err_out.create(n_residuals_, 1, CV_64F);
        Mat err = err_out.getMat();
        if (!residuals(param, err.ptr<double>()))
            return false;
        if (!J_out.needed())
            return true;
        // The key-frame fits (PnP refinement, IK) have no closed-form derivatives: forward differences in the
        // log-lengths, with the root choices fixed so that the residual is smooth.
        J_out.create(n_residuals_, param.rows, CV_64F);
        Mat J = J_out.getMat();
        std::vector<double> shifted(n_residuals_);
        const double h = 1e-5;
        for (int j = 0; j < param.rows; ++j)
        {
            Mat p = param.clone();
            p.at<double>(j) += h;
            if (!residuals(p, shifted.data()))
                return false;
            for (int i = 0; i < n_residuals_; ++i)
                J.at<double>(i, j) = (shifted[i] - err.at<double>(i)) / h;
        }
        return true;
    }

private:
    const PlayerFitterImpl& fitter_;
    PlayerFitter::Params params_;
    const ScenePlayer& player_;
    const std::vector<int>& keyframes_;
    const std::vector<PinholeCamera>& all_cameras_;  // of every key-frame of the player
    const std::vector<PinholeCamera>& cameras_;      // of the solvable ones (keyframes_)
    const std::vector<KeyframeChoices>& choices_;
    const std::vector<BodyPose>& poses_;
    detail::BodyParameters shape_;
    double log_stature_prior_ = 0, stature_sigma_ = 1;
    std::vector<double> proportion_sigmas_;  // of each free segment
    int n_residuals_ = 0;
};

void PlayerFitterImpl::chooseTrunkBranches(const ScenePlayer& player, const std::vector<PinholeCamera>& cameras,
                                           const BodyDimensions& body, const StaturePrior& prior,
                                           std::vector<PlayerKeyframeFit>& fits,
                                           std::vector<KeyframeChoices>& choices) const
{
    if (!params_.refine_whole_body || !params_.choose_trunk_by_body)
        return;
    const std::vector<double> stand = standDistances(player, cameras, body);
    // Enough iterations for a single key-frame's refinement to settle (with 15 the two branches' costs still
    // differ by the start more than by the branch), and a margin (in the cost's units, half a chi-square) that
    // another branch must win by: under weak perspective the whole body has a mirror image too, and where both
    // branches explain the marks about as well the most upright stays. Motion capture, 19 clips, mean rr-MPJPE of
    // three seeds: 70.6 mm without the choice, 68.2 with a margin of 10, 67.2 with 30, 67.5 with 60 (the wrong
    // switches won by 10-18, the right ones by up to 300; doc/accuracy.md, session 10).
    const int iterations = 60;
    const double margin = 30;
    // Without the hips' and shoulders' rotation priors: each branch is the sequential fit's pose refined alone for
    // a few dozen iterations, its limbs' rotations still about where that fit left them, so the priors charged a
    // branch for its start (motion capture, Bandai dataset-2 run, seed 3, the hips' prior: a wrong branch chosen,
    // rr-MPJPE 61 -> 133 mm; 58 mm without it here).
    detail::WholeBodyOptions alone_options = wholeBodyOptions(prior, false, 0, iterations);
    alone_options.hip_twist_sigma = alone_options.shoulder_twist_sigma = 0;
    // Nor the pose prior: it judges the limbs in the trunk's frame, so a limb it finds unusual charges the branch
    // under it, and the branch is the marks' and the limits' to tell (automatic mode, seed 1: PA-MPJPE 63.3 -> 61.9
    // mm with the prior left out here; doc/accuracy.md, session 18).
    alone_options.pose_prior = nullptr;
    for (size_t k = 0; k < fits.size(); ++k)
    {
        if (!fits[k].ok)
            continue;
        const ScenePlayerKeyframe& kf = player.keyframes[k];
        std::vector<TrunkFit> candidates;
        try
        {
            candidates = trunk_->fitCandidates(cameras[k], kf.keypoints, kf.marked, body);
        }
        catch (const cv::Exception&)
        {
            continue;
        }
        if (candidates.size() < 2)
            continue;  // the image decides
        double best_cost = std::numeric_limits<double>::infinity();
        for (size_t c = 0; c < candidates.size(); ++c)
        {
            // The first candidate is the branch the key-frame was solved on.
            KeyframeChoices chosen = choices[k];
            const PlayerKeyframeFit f =
                c == 0 ? fits[k]
                       : solveKeyframe(kf, cameras[k], body, fits[k].pose, nullptr, &chosen, &candidates[c], stand[k]);
            if (!f.ok)
                continue;
            double cost = std::numeric_limits<double>::infinity();
            try
            {
                BodyPose refined = f.pose;
                cost = refinedAlone(kf, cameras[k], body, alone_options, refined);
            }
            catch (const cv::Exception&)
            {
                continue;  // a refinement that fails (a joint behind the camera) does not choose this branch
            }
            if (c == 0 ? cost < best_cost : cost + margin < best_cost)
            {
                best_cost = cost;
                if (c > 0)
                {
                    fits[k] = f;
                    choices[k] = chosen;
                }
            }
        }
    }
}

void PlayerFitterImpl::chooseRootsOverTime(const ScenePlayer& player, const std::vector<PinholeCamera>& cameras,
                                           const BodyDimensions& body, std::vector<PlayerKeyframeFit>& fits,
                                           std::vector<KeyframeChoices>& choices) const
{
    if (!(params_.root_smoothness > 0))
        return;
    const std::vector<double> stand = standDistances(player, cameras, body);
    std::vector<size_t> order;
    for (size_t k = 0; k < fits.size(); ++k)
        if (fits[k].ok)
            order.push_back(k);
    if (order.size() < 2)
        return;
    std::sort(order.begin(), order.end(),
              [&](size_t a, size_t b) { return player.keyframes[a].frame < player.keyframes[b].frame; });
    std::vector<bool> changed(fits.size(), false);
    for (size_t l = 0; l < detail::kPlacedLimbs.size(); ++l)
    {
        std::vector<std::vector<detail::LimbPlacement> > path;
        for (size_t k : order)
            path.push_back(choices[k].placements[l]);
        const std::vector<int> picked = detail::smoothestLimbPlacements(path, params_.root_smoothness);
        for (size_t i = 0; i < order.size(); ++i)
        {
            if (picked[i] < 0)
                continue;
            const detail::LimbPlacement& p = path[i][picked[i]];
            KeyframeChoices& c = choices[order[i]];
            if (c.root[detail::kPlacedLimbs[l].mid] != p.mid_root || c.root[detail::kPlacedLimbs[l].end] != p.end_root)
            {
                c.root[detail::kPlacedLimbs[l].mid] = p.mid_root;
                c.root[detail::kPlacedLimbs[l].end] = p.end_root;
                changed[order[i]] = true;
            }
        }
    }
    for (size_t k : order)
    {
        if (!changed[k])
            continue;
        const KeyframeChoices fixed = choices[k];
        PlayerKeyframeFit f =
            solveKeyframe(player.keyframes[k], cameras[k], body, fits[k].pose, &fixed, &choices[k], nullptr, stand[k]);
        choices[k].placements = fixed.placements;
        if (f.ok)
            fits[k] = f;
        else
            choices[k] = fixed;  // keep the key-frame's own choice
    }
}

void PlayerFitterImpl::repairTrunkSpikes(const ScenePlayer& player, const std::vector<PinholeCamera>& cameras,
                                         PlayerFit& out, const StaturePrior& prior) const
{
    if (!params_.refine_whole_body || !(params_.trunk_spike_deg > 0))
        return;
    const std::vector<double> stand = standDistances(player, cameras, out.body);
    std::vector<size_t> order;
    for (size_t k = 0; k < out.keyframes.size(); ++k)
        if (out.keyframes[k].ok)
            order.push_back(k);
    std::sort(order.begin(), order.end(),
              [&](size_t a, size_t b) { return player.keyframes[a].frame < player.keyframes[b].frame; });
    std::vector<std::vector<Vec3d> > features;
    std::vector<int> frames;
    for (size_t k : order)
    {
        features.push_back(out.keyframes[k].features);
        frames.push_back(player.keyframes[k].frame);
    }
    // As many iterations as the branch choice gives a key-frame alone (chooseTrunkBranches), on the fitted body,
    // already standing on its contacts.
    detail::WholeBodyOptions alone_options = wholeBodyOptions(prior, false, 0, 60);
    alone_options.start_on_contacts = false;
    alone_options.pose_prior = nullptr;  // as in the choice of the trunk's branch: the marks and limits decide
    const BodyDimensions& body = out.body;
    Ptr<ConstrainedIKSkeleton> floor_ik;
    // The worst spike first, and the rest found again after each repair: while a spike stands, a neighbour of it can
    // look like one too (motion capture, martial_04: the key-frame before a 57-degree spike was drawn towards it,
    // 31 to 57 degrees off). Each key-frame is tried once.
    std::vector<uchar> tried(order.size(), 0);
    for (;;)
    {
        std::vector<detail::TrunkSpike> spikes;
        try
        {
            spikes = detail::findTrunkSpikes(features, frames, params_.trunk_spike_deg * CV_PI / 180);
        }
        catch (const cv::Exception&)
        {
            return;  // a trunk without a frame (hips and shoulders in a line): the refinement's fit stands
        }
        const detail::TrunkSpike* worst = nullptr;
        for (const detail::TrunkSpike& s : spikes)
            if (!tried[s.at] && (!worst || s.deviation > worst->deviation))
                worst = &s;
        if (!worst)
            break;
        const detail::TrunkSpike spike = *worst;
        tried[spike.at] = 1;
        const size_t k = order[spike.at];
        const ScenePlayerKeyframe& kf = player.keyframes[k];
        const double sigma = spike.prior_scale * params_.trunk_spike_sigma;
        // Refined alone, a key-frame without a contact is free to slide along its line of sight, where its size
        // alone holds it (a first key-frame in the air, a synthetic landing: 7 m nearer, its trunk turned to fit
        // there): its root is held near where the whole-body refinement, with the root's motion prior, put it.
        const Vec3d refined_root = out.keyframes[k].pose.root_position;
        auto total = [&](BodyPose& pose) {
            const double cost =
                refinedAlone(kf, cameras[k], body, alone_options, pose, nullptr, kAloneRootSigma, refined_root);
            return cost + detail::trunkSpikePrior(posingFeatures(body, pose), features[spike.before],
                                                  features[spike.after], spike.t, sigma);
        };
        // The starts: each branch of the trunk's planar ambiguity, and the trunk turned to its neighbours'.
        std::vector<TrunkFit> starts;
        try
        {
            starts = trunk_->fitCandidates(cameras[k], kf.keypoints, kf.marked, body);
        }
        catch (const cv::Exception&)
        {
            // no branch from the trunk's marks alone: the neighbours' trunk is still a start
        }
        const BodyPose& own = out.keyframes[k].pose;
        TrunkFit turned;
        Matx33d world_R_expected, world_R_own, world_R_pelvis;
        Rodrigues(rvecFromQuaternion(spike.expected), world_R_expected);
        Rodrigues(rvecFromQuaternion(detail::trunkFrame(features[spike.at])), world_R_own);
        Rodrigues(rvecFromQuaternion(own.rootOrientation()), world_R_pelvis);
        turned.world_R_pelvis = world_R_expected * world_R_own.t() * world_R_pelvis;
        turned.world_t_pelvis = own.root_position;
        starts.push_back(turned);
        double own_cost;
        try
        {
            BodyPose pose = own;
            own_cost = total(pose);
        }
        catch (const cv::Exception&)
        {
            continue;  // the key-frame alone cannot be refined: leave it
        }
        const PlayerKeyframeFit best = cheapestStart(
            kf, cameras[k], body, starts.size(), own_cost,
            [&](size_t i, PlayerKeyframeFit& f) {
                KeyframeChoices chosen;
                f = solveKeyframe(kf, cameras[k], body, own, nullptr, &chosen, &starts[i], stand[k]);
                return f.ok;
            },
            total, floor_ik);
        if (best.ok)
        {
            out.keyframes[k] = best;
            features[spike.at] = best.features;
        }
    }
}

void PlayerFitterImpl::chooseLimbSides(const ScenePlayer& player, const std::vector<PinholeCamera>& cameras,
                                       PlayerFit& out, const StaturePrior& prior, const ScenePlayer* told) const
{
    // Only with the pose prior and its term in the refinement, the setting it was measured in (automatic mode with
    // held-out priors): without them the two sides of a limb differ by the joint limits and the rotation priors
    // alone, which the choice of roots has weighed (not measured here).
    if (!params_.choose_limb_sides || !params_.refine_whole_body || params_.pose_prior.empty() ||
        !(params_.pose_prior_refinement_weight > 0))
        return;
    CV_Assert(!told || told->keyframes.size() == player.keyframes.size());
    // As many iterations as the choice of the trunk's branch gives a key-frame alone. The key-frame's own pose is
    // refined alone as well, so that both sides are judged by the same cost. The least cost wins, without a margin:
    // automatic mode, seed 1, PA-MPJPE 58.4 mm with none against 59.8 with 1 and 62.2 with 5 (which almost never
    // switches; doc/accuracy.md, session 20).
    const int iterations = 60;
    detail::WholeBodyOptions options = wholeBodyOptions(prior, false, 0, iterations);
    options.start_on_contacts = false;  // the fit already stands on them
    const BodyDimensions& body = out.body;
    Ptr<ConstrainedIKSkeleton> ik, floor_ik;
    for (size_t k = 0; k < out.keyframes.size(); ++k)
    {
        PlayerKeyframeFit& fit = out.keyframes[k];
        if (!fit.ok || fit.features.size() != (size_t)FEATURE_COUNT)
            continue;
        const ScenePlayerKeyframe& kf = player.keyframes[k];
        const ScenePlayerKeyframe& said = told ? told->keyframes[k] : kf;
        const PinholeCamera& camera = cameras[k];
        // A joint may turn where the user left its side open: marked, no depth hint, not marked at its parent's
        // depth, not on the floor. A hint the pose prior guessed leaves it open, though the refinement charges a
        // turn against it.
        std::vector<Vec3d> rays(FEATURE_COUNT);
        std::vector<uchar> may_turn(FEATURE_COUNT, 0), held(FEATURE_COUNT, 0);
        for (int f = 0; f < FEATURE_COUNT; ++f)
        {
            if (!kf.marked[f])
                continue;
            rays[f] = camera.rayDirection(kf.keypoints[f]);
            held[f] = f < (int)kf.contacts.size() && kf.contacts[f];
            may_turn[f] = detail::sideLeftOpen(said, f);
        }
        const std::vector<std::vector<Vec3d> > starts =
            detail::mirroredLimbTargets(fit.features, camera.position(), rays, kf.marked, may_turn, held);
        if (starts.empty())
            continue;  // every side marked: nothing to turn
        // An optional step: whatever fails in it leaves the key-frame as the refinement had it.
        try
        {
            // Held near where the whole-body refinement put it, as a trunk spike's repair is.
            const Vec3d refined_root = fit.pose.root_position;
            auto alone = [&](BodyPose& pose) {
                return refinedAlone(kf, camera, body, options, pose, told ? &said : nullptr, kAloneRootSigma,
                                    refined_root);
            };
            BodyPose own = fit.pose;
            const double own_cost = alone(own);
            if (!ik)
                ik = ConstrainedIKSkeleton::create(body, limits_);
            const PlayerKeyframeFit best = cheapestStart(
                kf, camera, body, starts.size(), own_cost,
                [&](size_t i, PlayerKeyframeFit& f) {
                    f.frame = fit.frame;
                    f.residuals_px.assign(FEATURE_COUNT, std::numeric_limits<double>::quiet_NaN());
                    f.pose = ik->solve(starts[i], kf.marked, fit.pose);
                    return true;
                },
                alone, floor_ik);
            // Without a margin, a start that falls back into the own pose's minimum can end a rounding cheaper; it
            // would only swap the jointly refined pose for one refined alone. A winner must have turned a joint
            // (automatic mode, means of seeds 1-3: PA-MPJPE 60.3 mm against 60.4, rr-MPJPE 71.2 against 71.4;
            // doc/accuracy.md, session 21): some joint the user left open (a contact's too, which may move with its
            // parent) on the other side of its parent's point of its ray from where the own pose refined alone has
            // it, by more than 2 cm in both poses.
            const double side_tolerance = 0.02;
            if (best.ok && detail::changesASide(posingFeatures(body, own), best.features, rays, may_turn,
                                                side_tolerance))
                fit = best;
        }
        catch (const cv::Exception&)
        {
            // the key-frame alone cannot be refined, or its feet not levelled: leave it
        }
    }
}

PlayerFit PlayerFitterImpl::fit(const ScenePlayer& player, const KeyframeCameras& cameras) const
{
    detail::checkPlayerMarks(player);
    const bool guess_contacts = params_.infer_contacts && !detail::hasFloorContact(player);
    const bool guess_hints = !params_.pose_prior.empty() && params_.pose_prior_hints;
    if (!guess_contacts && !guess_hints)
        return fitAsMarked(player, cameras);
    CV_Assert(!cameras.cameras.empty());
    const std::vector<PinholeCamera> kf_cameras = keyframeCamerasOf(player, cameras);
    // The player with what `fit` guesses added to the user's marks.
    auto guessedFrom = [&](const PlayerFit& fit) {
        ScenePlayer guessed = player;
        if (guess_contacts)
            guessed = detail::withInferredContacts(guessed, fit, params_.inferred_contact_band);
        if (guess_hints)
            guessed = detail::withPriorHints(guessed, fit, kf_cameras, *params_.pose_prior,
                                             params_.pose_prior_hint_margin);
        return guessed;
    };
    auto sameGuesses = [](const ScenePlayer& a, const ScenePlayer& b) {
        for (size_t k = 0; k < a.keyframes.size(); ++k)
            if (a.keyframes[k].contacts != b.keyframes[k].contacts ||
                a.keyframes[k].depth_hints != b.keyframes[k].depth_hints)
                return false;
        return true;
    };
    PlayerFit kept = fitAsMarked(player, cameras);
    ScenePlayer last = player;  // the marks the kept fit was made with
    for (int pass = 0; pass < params_.guess_passes; ++pass)
    {
        ScenePlayer guessed = guessedFrom(kept);
        if (sameGuesses(guessed, last))
            break;  // the same marks would give the same fit
        PlayerFit next;
        try
        {
            next = fitAsMarked(guessed, cameras, &player);
        }
        catch (const cv::Exception&)
        {
            break;  // marks the user never made must not fail a scene that solves without them
        }
        // A guess that fails a key-frame the kept fit solved is not kept. It is kept however much worse it
        // explains the marks: a player 0.3 m in the air, marked exactly, fits 0.17 px off without contacts and
        // 1.2 px with them on the floor, but the depth without them is 19-35 m off and with them about a metre.
        std::vector<int> failed_kept = kept.failed_keyframes, failed_next = next.failed_keyframes;
        std::sort(failed_kept.begin(), failed_kept.end());
        std::sort(failed_next.begin(), failed_next.end());
        if (!std::includes(failed_kept.begin(), failed_kept.end(), failed_next.begin(), failed_next.end()))
            break;
        kept = std::move(next);
        last = std::move(guessed);
    }
    return kept;
}

PlayerFit PlayerFitterImpl::fitAsMarked(const ScenePlayer& player, const KeyframeCameras& cameras,
                                        const ScenePlayer* told) const
{
    CV_Assert(!cameras.cameras.empty());
    // Without a floor contact nothing pins the scale of the adjustment but the priors, and it can run away
    // (eval-mocap automatic mode: a 12 m body): the adjustment is only used with contacts.
    if (params_.adjust_on_rays && detail::hasFloorContact(player))
        return fitOnRays(player, cameras, told);
    PlayerFit out;
    out.id = player.id;
    const StaturePrior prior = staturePrior(player);
    out.body = BodyDimensions(prior.stature);
    // A given stature is held by the body fit, but is not where it starts: the table's proportions at that stature
    // can misplace the trunk (eval-mocap, CMU 13: legs 10 % longer and trunk shorter than the table's), and the
    // first pass's choices made with it trap the fit (goal setting with the stature given, 19 clips: rr-MPJPE
    // 119.6 mm against 82.3 mm unknown; 89.7 mm from here). The scale at which the table explains the marks is the
    // start.
    if (params_.fit_body)
        out.body = BodyDimensions(searchStature(player, cameras, prior.stature));

    // First pass with the prior body: chooses trunk branches and limb roots, and finds the failures.
    const std::vector<PinholeCamera> kf_cameras = keyframeCamerasOf(player, cameras);
    std::vector<KeyframeChoices> choices(player.keyframes.size());
    std::vector<PlayerKeyframeFit> fits;
    BodyPose previous;
    std::vector<double> stand = standDistances(player, kf_cameras, out.body);
    for (size_t k = 0; k < player.keyframes.size(); ++k)
    {
        fits.push_back(
            solveKeyframe(player.keyframes[k], kf_cameras[k], out.body, previous, nullptr, &choices[k], nullptr, stand[k]));
        if (fits.back().ok)
            previous = fits.back().pose;
    }
    std::vector<int> solvable;
    for (size_t k = 0; k < fits.size(); ++k)
        if (fits[k].ok)
            solvable.push_back((int)k);
    if (solvable.empty())
    {
        std::string why = fits.empty() ? "no key-frames" : fits[0].failure;
        CV_Error_(ERROR_UNSOLVABLE_GEOMETRY, ("player \"%s\": no key-frame could be solved (key-frame %d: %s)",
                                             player.id.c_str(), fits.empty() ? -1 : fits[0].frame, why.c_str()));
    }

    chooseTrunkBranches(player, kf_cameras, out.body, prior, fits, choices);
    chooseRootsOverTime(player, kf_cameras, out.body, fits, choices);

    if (params_.fit_body && params_.max_body_iterations > 0)
    {
        std::vector<PinholeCamera> lm_cameras;
        std::vector<KeyframeChoices> lm_choices;
        std::vector<BodyPose> lm_poses;
        for (int k : solvable)
        {
            lm_cameras.push_back(kf_cameras[k]);
            lm_choices.push_back(choices[k]);
            lm_poses.push_back(fits[k].pose);
        }
        Ptr<BodyFitCallback> callback =
            makePtr<BodyFitCallback>(*this, params_, player, solvable, kf_cameras, lm_cameras, lm_choices, lm_poses);
        Mat param = callback->parametersOf(out.body);
        const Mat start = param.clone();
        const int iterations = LMSolver::create(callback, params_.max_body_iterations, 1e-6)->run(param);
        // A callback failure (-1) leaves the parameters wherever LM stood: start over from the prior then.
        bool usable = iterations != -1;
        for (int i = 0; i < param.rows && usable; ++i)
            usable = std::isfinite(param.at<double>(i));
        if (usable)
        {
            try
            {
                out.body = callback->bodyOf(param);
            }
            catch (const cv::Exception&)
            {
                out.body = callback->bodyOf(start);
            }
        }
    }

    // Final pass with the fitted body: the solvable key-frames keep the trunk branch and roots the body was
    // fitted with; the others are tried afresh.
    previous = BodyPose();
    stand = standDistances(player, kf_cameras, out.body);
    for (size_t k = 0; k < player.keyframes.size(); ++k)
    {
        const bool was_solved = fits[k].ok;
        PlayerKeyframeFit f = solveKeyframe(player.keyframes[k], kf_cameras[k], out.body,
                                            was_solved ? fits[k].pose : previous, was_solved ? &choices[k] : nullptr,
                                            nullptr, nullptr, stand[k]);
        if (f.ok)
            previous = f.pose;
        else
            out.failed_keyframes.push_back(f.frame);
        out.keyframes.push_back(f);
    }
    if (out.failed_keyframes.size() == out.keyframes.size())
        CV_Error_(ERROR_UNSOLVABLE_GEOMETRY, ("player \"%s\": no key-frame could be solved with the fitted body (%s)",
                                             player.id.c_str(), out.keyframes[0].failure.c_str()));
    if (params_.refine_whole_body)
    {
        std::vector<const ScenePlayerKeyframe*> kfs;
        for (const ScenePlayerKeyframe& kf : player.keyframes)
            kfs.push_back(&kf);
        refineWholeBody(kfs, kf_cameras, out.keyframes, out.body, prior, params_.fit_body, cameras.fps, told);
        repairTrunkSpikes(player, kf_cameras, out, prior);
        chooseLimbSides(player, kf_cameras, out, prior, told);
    }
    return out;
}

}  // namespace

Ptr<PlayerFitter> PlayerFitter::create(const PlayerFitter::Params& params, const JointLimits& limits)
{
    return makePtr<PlayerFitterImpl>(params, limits);
}

}  // namespace sportpose
}  // namespace cv
