// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "precomp.hpp"
#include "fit/root_choice.hpp"
#include "fit/keyframe_parallel.hpp"
#include "fit/player_limbs.hpp"

namespace cv {
namespace sportpose {
namespace detail {

void chooseRootsOverTime(const FitContext& ctx, const ScenePlayer& player, const std::vector<PinholeCamera>& cameras,
                         const BodyDimensions& body, std::vector<PlayerKeyframeFit>& fits,
                         std::vector<KeyframeChoices>& choices)
{
    if (!(ctx.tuning.root_smoothness > 0))
        return;
    const std::vector<size_t> order = solvedInTimeOrder(player, fits);
    if (order.size() < 2)
        return;
    const std::vector<double> stand = ctx.standDistances(player, cameras, body);
    std::vector<bool> changed(fits.size(), false);
    for (size_t l = 0; l < kPlacedLimbs.size(); ++l)
    {
        std::vector<std::vector<LimbPlacement> > path;
        for (size_t k : order)
            path.push_back(choices[k].placements[l]);
        const std::vector<int> picked = smoothestLimbPlacements(path, ctx.tuning.root_smoothness);
        for (size_t i = 0; i < order.size(); ++i)
        {
            if (picked[i] < 0)
                continue;
            const LimbPlacement& p = path[i][picked[i]];
            KeyframeChoices& c = choices[order[i]];
            if (c.root[kPlacedLimbs[l].mid] != p.mid_root || c.root[kPlacedLimbs[l].end] != p.end_root)
            {
                c.root[kPlacedLimbs[l].mid] = p.mid_root;
                c.root[kPlacedLimbs[l].end] = p.end_root;
                changed[order[i]] = true;
            }
        }
    }
    // Each key-frame solved again reads and writes its own fit and choices alone.
    forEachKeyframe(order.size(), [&](size_t i) {
        const size_t k = order[i];
        if (!changed[k])
            return;
        const KeyframeChoices fixed = choices[k];
        const PlayerKeyframeFit f =
            solveKeyframe(ctx, player.keyframes[k], cameras[k], body, fits[k].pose, &fixed, &choices[k], nullptr,
                          stand[k]);
        choices[k].placements = fixed.placements;
        if (f.ok)
            fits[k] = f;
        else
            choices[k] = fixed;  // keep the key-frame's own choice
    });
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
