// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "precomp.hpp"
#include "fit/trunk_branches.hpp"
#include "fit/keyframe_parallel.hpp"
#include "fit/sequence_refinement.hpp"

namespace cv {
namespace sportpose {
namespace detail {

void chooseTrunkBranches(const FitContext& ctx, const ScenePlayer& player, const std::vector<PinholeCamera>& cameras,
                         const BodyDimensions& body, const StaturePrior& prior, std::vector<PlayerKeyframeFit>& fits,
                         std::vector<KeyframeChoices>& choices)
{
    if (!ctx.params.refine_whole_body || !ctx.tuning.choose_trunk_by_body)
        return;
    const std::vector<double> stand = ctx.standDistances(player, cameras, body);
    // Enough iterations for a key-frame's refinement alone to settle: with few, two branches' costs differ by their
    // starts more than by the branch. Without the hips' and shoulders' rotation priors: each branch starts with its
    // limbs' rotations where the sequence left them, and those priors would charge a branch for its start. Nor the
    // pose prior: it judges the limbs in the trunk's frame, so a limb it finds unusual would charge the branch under
    // it, and the branch is the marks' and the limits' to tell.
    WholeBodyOptions alone = ctx.refinementOptions(prior, false, 0, ctx.tuning.alone_iterations);
    alone.tolerance = ctx.tuning.alone_tolerance;
    alone.hip_twist_sigma = alone.shoulder_twist_sigma = 0;
    alone.pose_prior = nullptr;
    // Each key-frame reads and writes its own fit and choices alone.
    forEachKeyframe(fits.size(), [&](size_t k) {
        if (!fits[k].ok)
            return;
        const ScenePlayerKeyframe& kf = player.keyframes[k];
        std::vector<TrunkFit> candidates;
        try
        {
            candidates = ctx.trunk->fitCandidates(cameras[k], kf.keypoints, kf.marked, body);
        }
        catch (const cv::Exception&)
        {
            return;
        }
        if (candidates.size() < 2)
            return;  // the image decides
        double best_cost = std::numeric_limits<double>::infinity();
        for (size_t c = 0; c < candidates.size(); ++c)
        {
            // The first candidate is the branch the key-frame was solved on.
            KeyframeChoices chosen = choices[k];
            const PlayerKeyframeFit f =
                c == 0 ? fits[k]
                       : solveKeyframe(ctx, kf, cameras[k], body, fits[k].pose, nullptr, &chosen, &candidates[c],
                                       stand[k]);
            if (!f.ok)
                continue;
            double cost;
            try
            {
                BodyPose refined = f.pose;
                cost = refinedAlone(ctx, kf, cameras[k], body, alone, refined);
            }
            catch (const cv::Exception&)
            {
                continue;  // a refinement that fails (a joint behind the camera) does not choose this branch
            }
            if (c == 0 ? cost < best_cost : cost + ctx.tuning.trunk_branch_margin < best_cost)
            {
                best_cost = cost;
                if (c > 0)
                {
                    fits[k] = f;
                    choices[k] = chosen;
                }
            }
        }
    });
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
