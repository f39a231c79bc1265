// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "precomp.hpp"
#include "fit/limb_side_choice.hpp"
#include "fit/keyframe_parallel.hpp"
#include "fit/limb_sides.hpp"
#include "fit/player_marks.hpp"
#include "fit/sequence_refinement.hpp"

#include <algorithm>

namespace cv {
namespace sportpose {
namespace detail {

void chooseLimbSides(const FitContext& ctx, const ScenePlayer& player, const std::vector<PinholeCamera>& cameras,
                     PlayerFit& out, const StaturePrior& prior, const ScenePlayer* told)
{
    // Only with the pose prior and its term in the refinement: without them the two sides of a limb differ by the
    // joint limits and the rotation priors alone, which the choice of roots has weighed.
    if (!ctx.tuning.choose_limb_sides || !ctx.params.refine_whole_body || ctx.pose_prior.empty() ||
        !(ctx.tuning.pose_prior_refinement_weight > 0))
        return;
    CV_Assert(!told || told->keyframes.size() == player.keyframes.size());
    // As the choice of the trunk's branch refines a key-frame alone. The key-frame's own pose is refined alone as
    // well, so that both sides are judged by the same cost; the least cost wins, without a margin (a margin of a few
    // units almost never switches).
    WholeBodyOptions options = ctx.refinementOptions(prior, false, 0, ctx.tuning.alone_iterations);
    options.tolerance = ctx.tuning.alone_tolerance;
    options.start_on_contacts = false;  // the fit already stands on them
    const BodyDimensions& body = out.body;
    const Ptr<ConstrainedIKSkeleton> ik = ctx.ik(body);
    // Each key-frame reads and writes its own fit alone.
    forEachKeyframe(out.keyframes.size(), [&](size_t k) {
        PlayerKeyframeFit& fit = out.keyframes[k];
        if (!fit.ok || fit.features.size() != (size_t)FEATURE_COUNT)
            return;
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
            may_turn[f] = sideLeftOpen(said, f);
        }
        const std::vector<std::vector<Vec3d> > starts =
            mirroredLimbTargets(fit.features, camera.position(), rays, kf.marked, may_turn, held);
        if (starts.empty())
            return;  // every side marked: nothing to turn
        // An optional step: whatever fails in it leaves the key-frame as the refinement had it.
        try
        {
            // Held near where the whole-body refinement put it, as a trunk spike's repair is.
            const Vec3d refined_root = fit.pose.root_position;
            auto refine = [&](const WholeBodyOptions& o, BodyPose& pose) {
                return refinedAlone(ctx, kf, camera, body, o, pose, told ? &said : nullptr, kAloneRootSigma,
                                    refined_root);
            };
            // Each start ranked by a few iterations of its refinement, and only the best ranked refined to the end:
            // most starts fall back into the own pose's minimum or stay far above it. The own pose is refined the
            // same two ways, so that every pose is judged by the same path.
            const bool screen = ctx.tuning.limb_side_screen_iterations > 0;
            WholeBodyOptions screening = options;
            screening.max_iterations = ctx.tuning.limb_side_screen_iterations;
            BodyPose own = fit.pose;
            if (screen)
                refine(screening, own);
            const double own_cost = refine(options, own);
            std::vector<BodyPose> poses(starts.size());
            std::vector<std::pair<double, size_t> > ranked;
            for (size_t i = 0; i < starts.size(); ++i)
            {
                try
                {
                    // A start turns a limb only: the trunk stays as the refinement left it.
                    poses[i] = ik->solveLimbs(starts[i], kf.marked, fit.pose);
                    ranked.emplace_back(screen ? refine(screening, poses[i]) : 0.0, i);
                }
                catch (const cv::Exception&)
                {
                    // a start that cannot be made or refined is not ranked
                }
            }
            std::sort(ranked.begin(), ranked.end());  // by cost, ties in the order of the starts
            Ptr<ConstrainedIKSkeleton> floor_ik;
            const size_t finished =
                screen ? std::min(ranked.size(), (size_t)ctx.tuning.limb_sides_finished) : ranked.size();
            const PlayerKeyframeFit best = cheapestStart(
                ctx, kf, camera, body, finished, own_cost,
                [&](size_t n, PlayerKeyframeFit& f) {
                    f.frame = fit.frame;
                    f.residuals_px.assign(FEATURE_COUNT, std::numeric_limits<double>::quiet_NaN());
                    f.pose = poses[ranked[n].second];
                    return true;
                },
                [&](BodyPose& pose) { return refine(options, pose); }, floor_ik);
            // Without a margin, a start that falls back into the own pose's minimum can end a rounding cheaper; it
            // would only swap the jointly refined pose for one refined alone. A winner must have turned a joint: some
            // joint the user left open (a contact's too, which may move with its parent) on the other side of its
            // parent's point of its ray from where the own pose refined alone has it, by more than 2 cm in both poses.
            const double side_tolerance = 0.02;
            if (best.ok && changesASide(posingFeatures(body, own), best.features, rays, may_turn, side_tolerance))
                fit = best;
        }
        catch (const cv::Exception&)
        {
            // the key-frame alone cannot be refined, or its feet not levelled: leave it
        }
    });
}


}  // namespace detail
}  // namespace sportpose
}  // namespace cv
