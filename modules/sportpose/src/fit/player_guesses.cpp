// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: the floor contacts and depth hints that automatic mode guesses from a fit (player_guesses.hpp).
#include "precomp.hpp"
#include "fit/player_guesses.hpp"
#include "fit/player_limbs.hpp"
#include "fit/player_marks.hpp"

namespace cv {
namespace sportpose {
namespace detail {

bool hasFloorContact(const ScenePlayer& player)
{
    for (const ScenePlayerKeyframe& kf : player.keyframes)
        if (std::count(kf.contacts.begin(), kf.contacts.end(), 1) > 0)
            return true;
    return false;
}

ScenePlayer withInferredContacts(const ScenePlayer& player, const PlayerFit& fit, double band)
{
    CV_Assert(fit.keyframes.size() == player.keyframes.size());
    ScenePlayer out = player;
    const int ankles[2] = {FEATURE_L_ANKLE, FEATURE_R_ANKLE};
    for (size_t k = 0; k < out.keyframes.size(); ++k)
    {
        ScenePlayerKeyframe& kf = out.keyframes[k];
        const PlayerKeyframeFit& f = fit.keyframes[k];
        if (!f.ok || f.features.size() != (size_t)FEATURE_COUNT)
            continue;
        double lowest_marked = std::numeric_limits<double>::infinity(), lowest = lowest_marked;
        for (int a : ankles)
        {
            lowest = std::min(lowest, f.features[a][2]);
            if (kf.marked[a])
                lowest_marked = std::min(lowest_marked, f.features[a][2]);
        }
        if (!std::isfinite(lowest_marked) || lowest_marked > lowest + band)
            continue;
        kf.contacts.resize(FEATURE_COUNT, 0);
        for (int a : ankles)
            if (kf.marked[a] && f.features[a][2] <= lowest_marked + band)
                kf.contacts[a] = 1;
    }
    return out;
}

namespace {

// Whether the user marked any depth on @p kf: a depth hint or a same-depth mark on any joint.
bool marksDepths(const ScenePlayerKeyframe& kf)
{
    for (int f = 0; f < FEATURE_COUNT; ++f)
        if (kf.depth_hints[f] != 0 || kf.isSameDepth(f))
            return true;
    return false;
}

// Whether the prior may guess joint @p f's hint on @p kf: marked, its side left open, not on the floor.
bool guessable(const ScenePlayerKeyframe& kf, int f)
{
    return kf.marked[f] && sideLeftOpen(kf, f) && !(f < (int)kf.contacts.size() && kf.contacts[f]);
}

}  // namespace

bool opensToPriorHints(const ScenePlayer& player)
{
    for (const ScenePlayerKeyframe& kf : player.keyframes)
    {
        if (marksDepths(kf))
            continue;
        for (const LimbSpec& limb : kPlacedLimbs)
            if (!limb.leg)
                for (int f : {limb.mid, limb.end})
                    if (guessable(kf, f))
                        return true;
    }
    return false;
}

ScenePlayer withPriorHints(const ScenePlayer& player, const PlayerFit& fit, const std::vector<PinholeCamera>& cameras,
                           const PosePrior& prior, double margin)
{
    CV_Assert(fit.keyframes.size() == player.keyframes.size() && cameras.size() == player.keyframes.size());
    ScenePlayer out = player;
    for (size_t k = 0; k < out.keyframes.size(); ++k)
    {
        ScenePlayerKeyframe& kf = out.keyframes[k];
        const PlayerKeyframeFit& f = fit.keyframes[k];
        if (!f.ok || f.features.size() != (size_t)FEATURE_COUNT || marksDepths(kf))
            continue;
        const Vec3d eye = cameras[k].position();
        // The point of `feature`'s ray on `side` (-1 nearer, +1 farther) of the ray point nearest `parent`.
        auto probe = [&](int feature, const Vec3d& parent, double length, int side) {
            const Vec3d d = cameras[k].rayDirection(kf.keypoints[feature]);
            const double along = d.dot(parent - eye);
            const double off_ray = std::max(norm(parent - eye) * norm(parent - eye) - along * along, 0.0);
            const double reach = std::sqrt(std::max(length * length - off_ray, 0.0));
            return Vec3d(eye + (along + side * std::max(reach, 0.3 * length)) * d);
        };
        for (const LimbSpec& limb : kPlacedLimbs)
        {
            // The arms only: the legs' hints cost more than they gave (automatic mode, 19 clips, seed 1: rr-MPJPE
            // 78.8 mm with the arms' alone, 81.7 with the legs' too; pelvis 191 against 242 mm). Contacts and the
            // knees' limits hold the legs; a wrong hint on a knee moves the depth of the whole player.
            if (limb.leg)
                continue;
            const bool decide_mid = guessable(kf, limb.mid);
            const bool decide_end = guessable(kf, limb.end) && kf.marked[limb.mid];
            if (!decide_mid && !decide_end)
                continue;
            const double upper = fit.body.*limb.upper, lower = fit.body.*limb.lower;
            // The middle joint's sides: its own hint where it has one, else both.
            std::vector<int> mid_sides = {-1, 1};
            if (!decide_mid)
                mid_sides = {kf.depth_hints[limb.mid] > 0 ? -1 : kf.depth_hints[limb.mid] < 0 ? 1 : 0};
            double best[2][2];  // [mid side][end side]: the prior's cost
            for (int ms : mid_sides)
                for (int es = 0; es < 2; ++es)
                {
                    std::vector<Vec3d> placed = f.features;
                    if (ms != 0)
                        placed[limb.mid] = probe(limb.mid, f.features[limb.root], upper, ms);
                    if (decide_end)
                        placed[limb.end] = probe(limb.end, placed[limb.mid], lower, es ? 1 : -1);
                    else  // an end that is not judged keeps its place relative to the middle joint
                        placed[limb.end] = placed[limb.mid] + (f.features[limb.end] - f.features[limb.mid]);
                    best[ms > 0][es] = prior.limbCost(limb.end, placed);
                }
            int mid_side = mid_sides.size() == 1 ? mid_sides[0] : 0;
            if (decide_mid)
            {
                const double nearer = std::min(best[0][0], best[0][1]), farther = std::min(best[1][0], best[1][1]);
                if (std::abs(nearer - farther) > margin)
                {
                    mid_side = nearer < farther ? -1 : 1;
                    kf.depth_hints[limb.mid] = mid_side < 0 ? 1 : -1;
                }
            }
            // The end is judged from the middle joint's side: the one decided, or the fit's where the middle joint
            // is not the prior's to decide (hinted, same depth, a contact); not where the prior left it open.
            if (decide_end && (!decide_mid || mid_side != 0))
            {
                const double* c = best[mid_side > 0];
                if (std::abs(c[0] - c[1]) > margin)
                    kf.depth_hints[limb.end] = c[0] < c[1] ? 1 : -1;
            }
        }
    }
    return out;
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
