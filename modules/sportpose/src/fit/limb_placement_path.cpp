// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "precomp.hpp"
#include "fit/limb_placement_path.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace cv {
namespace sportpose {
namespace detail {

namespace {

// How far the limb's joints move between two placements (only the joints both have).
double travel(const LimbPlacement& a, const LimbPlacement& b)
{
    double d = 0;
    if (a.has_mid && b.has_mid)
        d += norm(a.mid - b.mid);
    if (a.has_end && b.has_end)
        d += norm(a.end - b.end);
    return d;
}

}  // namespace

std::vector<int> smoothestLimbPlacements(const std::vector<std::vector<LimbPlacement> >& keyframes, double smoothness)
{
    CV_CheckGE(smoothness, 0.0, "smoothestLimbPlacements: the smoothness weight must be non-negative");
    CV_Check(smoothness, std::isfinite(smoothness), "smoothestLimbPlacements: the smoothness weight must be finite");
    const double inf = std::numeric_limits<double>::infinity();
    const size_t n = keyframes.size();
    std::vector<int> chosen(n, -1);
    // best[k][i]: the least cost of a path through key-frames start..k ending in placement i; from[k][i] its
    // predecessor. A key-frame without placements ends a chain and the next one starts afresh.
    std::vector<std::vector<double> > best(n);
    std::vector<std::vector<int> > from(n);
    for (size_t k = 0; k < n; ++k)
    {
        const std::vector<LimbPlacement>& here = keyframes[k];
        best[k].assign(here.size(), inf);
        from[k].assign(here.size(), -1);
        const bool chained = k > 0 && !keyframes[k - 1].empty();
        for (size_t i = 0; i < here.size(); ++i)
        {
            if (!chained)
            {
                best[k][i] = here[i].limit_cost + here[i].prior_cost;
                continue;
            }
            for (size_t j = 0; j < keyframes[k - 1].size(); ++j)
            {
                const double c = best[k - 1][j] + smoothness * travel(keyframes[k - 1][j], here[i]) +
                                 here[i].limit_cost + here[i].prior_cost;
                if (c < best[k][i])
                {
                    best[k][i] = c;
                    from[k][i] = (int)j;
                }
            }
        }
    }
    // Back along each chain: its last key-frame takes its cheapest end, every other the predecessor of the choice
    // after it.
    for (size_t k = n; k-- > 0;)
    {
        if (keyframes[k].empty())
            continue;
        const bool chain_end = k + 1 == n || keyframes[k + 1].empty();
        chosen[k] = chain_end ? (int)(std::min_element(best[k].begin(), best[k].end()) - best[k].begin())
                              : from[k + 1][chosen[k + 1]];
        if (chosen[k] < 0)
            chosen[k] = 0;  // every path here cost infinity (weights that overflow): any placement is as good
    }
    return chosen;
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
