// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "precomp.hpp"
#include "fit/fit_context.hpp"
#include "shipped_pose_prior.hpp"
#include "fit/contact_stance.hpp"
#include "fit/player_guesses.hpp"

namespace cv {
namespace sportpose {
namespace detail {

FitContext::FitContext(const PlayerFitter::Params& p, const FitTuning& t, const JointLimits& l)
    : params(p), tuning(t), limits(l), trunk(TrunkEPnPFitter::create()),
      pose_prior(!p.use_pose_prior ? Ptr<PosePrior>() : !p.pose_prior.empty() ? p.pose_prior : shippedPosePrior())
{
}

Ptr<ConstrainedIKSkeleton> FitContext::ik(const BodyDimensions& body) const
{
    ConstrainedIKSkeleton::Params p;
    p.trunk_restart_above = 1e9;
    p.max_trunk_iterations = tuning.ik_trunk_iterations;
    return ConstrainedIKSkeleton::create(body, limits, p);
}

StaturePrior FitContext::staturePrior(const ScenePlayer& player) const
{
    if (player.stature > 0)
        return {player.stature, tuning.given_stature_sigma, tuning.given_stature_trunk_sigma, true};
    // A floor contact pins the player's depth, and so the trunk's size in metres; without one the trunk's size is
    // what sets the scale, and is held as the limbs are.
    return {params.stature_prior, tuning.stature_sigma,
            hasFloorContact(player) ? tuning.trunk_sigma : tuning.proportion_sigma, false};
}

std::vector<double> FitContext::standDistances(const ScenePlayer& player, const std::vector<PinholeCamera>& cameras,
                                               const BodyDimensions& body) const
{
    if (!(params.root_acceleration_sigma > 0))
        return std::vector<double>(player.keyframes.size(), kNoDistance);
    return detail::standDistances(player, cameras, body);
}

WholeBodyOptions FitContext::refinementOptions(const StaturePrior& prior, bool fit_body, double fps,
                                               int iterations) const
{
    WholeBodyOptions o;
    o.fit_body = fit_body;
    o.point_sigma_px = params.point_sigma_px;
    o.proposed_sigma_scale = tuning.proposed_sigma_scale;
    o.reprojection_huber = tuning.reprojection_huber;
    o.proposed_reprojection_huber = tuning.proposed_reprojection_huber;
    o.proportion_sigma = tuning.proportion_sigma;
    o.trunk_proportion_sigma = prior.trunk_sigma;
    o.width_proportion_sigma = tuning.width_sigma;
    o.stature = prior.stature;
    o.stature_sigma = prior.sigma;
    o.hint_margin = tuning.hint_margin;
    o.same_depth_tolerance = tuning.same_depth_tolerance;
    o.upright_sigma = params.upright_sigma_deg * CV_PI / 180;
    o.hip_twist_sigma = tuning.hip_rotation_sigma_deg * CV_PI / 180;
    o.shoulder_twist_sigma = tuning.shoulder_rotation_sigma_deg * CV_PI / 180;
    o.root_acceleration_sigma = params.root_acceleration_sigma;
    o.trunk_acceleration_sigma = tuning.trunk_acceleration_sigma;
    o.fps = fps;
    o.scale_body = !prior.given;  // an unknown stature: the contacts may rescale it
    o.max_iterations = iterations;
    o.tolerance = tuning.refinement_tolerance;
    o.pose_prior = pose_prior.get();
    o.pose_prior_weight = tuning.pose_prior_refinement_weight;
    return o;
}

std::vector<PinholeCamera> keyframeCamerasOf(const ScenePlayer& player, const KeyframeCameras& cameras)
{
    std::vector<PinholeCamera> out;
    for (const ScenePlayerKeyframe& kf : player.keyframes)
        out.push_back(cameras.nearest(kf.frame));
    return out;
}

std::vector<size_t> solvedInTimeOrder(const ScenePlayer& player, const std::vector<PlayerKeyframeFit>& fits)
{
    std::vector<size_t> order;
    for (size_t k = 0; k < fits.size(); ++k)
        if (fits[k].ok)
            order.push_back(k);
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t a, size_t b) { return player.keyframes[a].frame < player.keyframes[b].frame; });
    return order;
}

std::vector<const ScenePlayerKeyframe*> keyframesOf(const ScenePlayer& player)
{
    std::vector<const ScenePlayerKeyframe*> kfs;
    for (const ScenePlayerKeyframe& kf : player.keyframes)
        kfs.push_back(&kf);
    return kfs;
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
