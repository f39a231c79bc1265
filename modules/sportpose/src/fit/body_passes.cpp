// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "precomp.hpp"
#include "fit/body_passes.hpp"
#include "fit/keyframe_parallel.hpp"
#include "fit/sequence_refinement.hpp"

namespace cv {
namespace sportpose {
namespace detail {

namespace {

// How far the refinement's cost of two fits of the same marks may differ by the marks' noise alone: the spread of a
// half chi-square over the marked image coordinates of the solved key-frames, sqrt(n / 2).
double costNoise(const ScenePlayer& player, const std::vector<PlayerKeyframeFit>& fits)
{
    double n = 0;
    for (size_t k = 0; k < fits.size(); ++k)
        if (fits[k].ok)
            for (uchar m : player.keyframes[k].marked)
                n += m ? 2 : 0;
    return std::sqrt(0.5 * n);
}

}  // namespace

void solveAgainWithBody(const FitContext& ctx, const ScenePlayer& player, const std::vector<PinholeCamera>& cameras,
                        const std::vector<KeyframeChoices>& choices, PlayerFit& out, const StaturePrior& prior,
                        double fps, const ScenePlayer* told)
{
    // A single key-frame's refinement holds its lengths with its pose already: its sequence solved again would only
    // move its depth, which nothing but its size tells (a photo without contacts, exact marks: 4 cm off instead of
    // 1). Lengths seen across key-frames are what the sequence gains from.
    if (!ctx.params.fit_body || !ctx.params.refine_whole_body || solvedInTimeOrder(player, out.keyframes).size() < 2)
        return;
    const std::vector<const ScenePlayerKeyframe*> kfs = keyframesOf(player);
    double cost = comparableCost(ctx, kfs, cameras, out.keyframes, out.body, prior, fps, told);
    for (int pass = 0; pass < ctx.tuning.body_passes; ++pass)
    {
        const PlayerFit before = out;
        const std::vector<double> stand = ctx.standDistances(player, cameras, out.body);
        forEachKeyframe(player.keyframes.size(), [&](size_t k) {
            if (!out.keyframes[k].ok)
                return;
            const PlayerKeyframeFit f = solveKeyframe(ctx, player.keyframes[k], cameras[k], out.body,
                                                      out.keyframes[k].pose, &choices[k], nullptr, nullptr, stand[k]);
            if (f.ok)
                out.keyframes[k] = f;
        });
        refineSequence(ctx, kfs, cameras, out.keyframes, out.body, prior, true, fps, told, 0,
                       pass + 1 < ctx.tuning.body_passes);
        // The passes alternate (the sequence with the body, then the refinement); they are not a descent, and a pass
        // may end a little above the cost it started from. One that ends above it by more than the marks' noise
        // accounts for fell into a worse minimum (key-frames solved again on another side drag the body with them):
        // the fit before it is kept, refined to the end as the last pass would have been (every refinement before
        // the last stops early).
        const double after = comparableCost(ctx, kfs, cameras, out.keyframes, out.body, prior, fps, told);
        if (!(after <= cost + costNoise(player, before.keyframes)))
        {
            out = before;
            refineSequence(ctx, kfs, cameras, out.keyframes, out.body, prior, true, fps, told);
            break;
        }
        cost = after;
    }
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
