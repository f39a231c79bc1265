// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "precomp.hpp"
#include "fit/body_passes.hpp"
#include "fit/sequence_refinement.hpp"

namespace cv {
namespace sportpose {
namespace detail {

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
    for (int pass = 0; pass < ctx.tuning.body_passes; ++pass)
    {
        const std::vector<double> stand = ctx.standDistances(player, cameras, out.body);
        for (size_t k = 0; k < player.keyframes.size(); ++k)
        {
            if (!out.keyframes[k].ok)
                continue;
            const PlayerKeyframeFit f = solveKeyframe(ctx, player.keyframes[k], cameras[k], out.body,
                                                      out.keyframes[k].pose, &choices[k], nullptr, nullptr, stand[k]);
            if (f.ok)
                out.keyframes[k] = f;
        }
        refineSequence(ctx, kfs, cameras, out.keyframes, out.body, prior, true, fps, told, 0,
                       pass + 1 < ctx.tuning.body_passes);
    }
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
