// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "precomp.hpp"
#include "fit/stature_search.hpp"
#include "fit/keyframe_parallel.hpp"
#include "fit/keyframe_solve.hpp"

namespace cv {
namespace sportpose {
namespace detail {

double searchStature(const FitContext& ctx, const ScenePlayer& player, const std::vector<PinholeCamera>& cameras,
                     double prior)
{
    // The key-frames that vote: all of them, or as many as the tuning allows, evenly spread in the marks' order.
    std::vector<size_t> voters;
    const size_t n = player.keyframes.size(), most = (size_t)ctx.tuning.stature_keyframes;
    for (size_t i = 0; i < n; ++i)
        if (most == 0 || n <= most)
            voters.push_back(i);
    for (size_t i = 0; most > 0 && n > most && i < most; ++i)
        voters.push_back((i * (n - 1) + (most - 1) / 2) / (most - 1 > 0 ? most - 1 : 1));
    const double log_prior = std::log(prior), sigma = ctx.tuning.stature_sigma;
    auto cost = [&](double log_stature) {
        const BodyDimensions body(std::exp(log_stature));
        double c = std::pow((log_stature - log_prior) / sigma, 2);
        // The voters solved on OpenCV's threads, their residuals summed in order.
        std::vector<PlayerKeyframeFit> fits(voters.size());
        forEachKeyframe(voters.size(), [&](size_t v) {
            fits[v] = solveKeyframe(ctx, player.keyframes[voters[v]], cameras[voters[v]], body, BodyPose(), nullptr,
                                    nullptr);
        });
        for (size_t v = 0; v < voters.size(); ++v)
        {
            const ScenePlayerKeyframe& kf = player.keyframes[voters[v]];
            const PlayerKeyframeFit& f = fits[v];
            if (!f.ok)
                continue;
            for (int i = 0; i < FEATURE_COUNT; ++i)
                if (kf.marked[i])
                    c += std::pow(f.residuals_px[i] / ctx.params.point_sigma_px, 2);
        }
        return c;
    };
    const double golden = 0.5 * (std::sqrt(5.0) - 1);
    double lo = std::log(1.2), hi = std::log(2.3);
    double a = hi - golden * (hi - lo), b = lo + golden * (hi - lo);
    double ca = cost(a), cb = cost(b);
    for (int i = 0; i < 10; ++i)  // the bracket shrinks to 0.5 % of the stature; the refinement does the rest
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

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
