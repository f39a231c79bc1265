// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "precomp.hpp"
#include "fit/spike_repair.hpp"
#include "fit/keyframe_solve.hpp"
#include "fit/sequence_refinement.hpp"
#include "fit/trunk_spikes.hpp"

namespace cv {
namespace sportpose {
namespace detail {

void repairTrunkSpikes(const FitContext& ctx, const ScenePlayer& player, const std::vector<PinholeCamera>& cameras,
                       PlayerFit& out, const StaturePrior& prior)
{
    if (!ctx.params.refine_whole_body || !(ctx.tuning.trunk_spike_deg > 0))
        return;
    const std::vector<double> stand = ctx.standDistances(player, cameras, out.body);
    const std::vector<size_t> order = solvedInTimeOrder(player, out.keyframes);
    std::vector<std::vector<Vec3d> > features;
    std::vector<int> frames;
    for (size_t k : order)
    {
        features.push_back(out.keyframes[k].features);
        frames.push_back(player.keyframes[k].frame);
    }
    // As the branch choice refines a key-frame alone (chooseTrunkBranches()), on the fitted body, already standing on
    // its contacts.
    WholeBodyOptions alone_options = ctx.refinementOptions(prior, false, 0, ctx.tuning.alone_iterations);
    alone_options.tolerance = ctx.tuning.alone_tolerance;
    alone_options.start_on_contacts = false;
    alone_options.pose_prior = nullptr;  // as in the choice of the trunk's branch: the marks and limits decide
    const BodyDimensions& body = out.body;
    Ptr<ConstrainedIKSkeleton> floor_ik;
    // The worst spike first, and the rest found again after each repair: while a spike stands, a neighbour of it can
    // look like one too, drawn towards it by the trunk's motion prior. Each key-frame is tried once.
    std::vector<uchar> tried(order.size(), 0);
    for (;;)
    {
        std::vector<TrunkSpike> spikes;
        try
        {
            spikes = findTrunkSpikes(features, frames, ctx.tuning.trunk_spike_deg * CV_PI / 180);
        }
        catch (const cv::Exception&)
        {
            return;  // a trunk without a frame (hips and shoulders in a line): the refinement's fit stands
        }
        const TrunkSpike* worst = nullptr;
        for (const TrunkSpike& s : spikes)
            if (!tried[s.at] && (!worst || s.deviation > worst->deviation))
                worst = &s;
        if (!worst)
            break;
        const TrunkSpike spike = *worst;
        tried[spike.at] = 1;
        const size_t k = order[spike.at];
        const ScenePlayerKeyframe& kf = player.keyframes[k];
        const double sigma = spike.prior_scale * ctx.tuning.trunk_spike_sigma;
        // Refined alone, a key-frame without a contact is free to slide along its line of sight, where its size alone
        // holds it (metres off, its trunk turned to fit there): its root is held near where the whole sequence's
        // refinement, with the root's motion prior, put it.
        const Vec3d refined_root = out.keyframes[k].pose.root_position;
        auto total = [&](BodyPose& pose) {
            const double cost =
                refinedAlone(ctx, kf, cameras[k], body, alone_options, pose, nullptr, kAloneRootSigma, refined_root);
            return cost + trunkSpikePrior(posingFeatures(body, pose), features[spike.before], features[spike.after],
                                          spike.t, sigma);
        };
        // The starts: each branch of the trunk's planar ambiguity, and the trunk turned to its neighbours'.
        std::vector<TrunkFit> starts;
        try
        {
            starts = ctx.trunk->fitCandidates(cameras[k], kf.keypoints, kf.marked, body);
        }
        catch (const cv::Exception&)
        {
            // no branch from the trunk's marks alone: the neighbours' trunk is still a start
        }
        const BodyPose& own = out.keyframes[k].pose;
        TrunkFit turned;
        Matx33d world_R_expected, world_R_own, world_R_pelvis;
        Rodrigues(rvecFromQuaternion(spike.expected), world_R_expected);
        Rodrigues(rvecFromQuaternion(trunkFrame(features[spike.at])), world_R_own);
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
            ctx, kf, cameras[k], body, starts.size(), own_cost,
            [&](size_t i, PlayerKeyframeFit& f) {
                KeyframeChoices chosen;
                f = solveKeyframe(ctx, kf, cameras[k], body, own, nullptr, &chosen, &starts[i], stand[k]);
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


}  // namespace detail
}  // namespace sportpose
}  // namespace cv
