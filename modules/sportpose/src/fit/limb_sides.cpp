// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "precomp.hpp"
#include "fit/limb_sides.hpp"

#include <array>

#include "opencv2/sportpose/body_model.hpp"
#include "opencv2/sportpose/scene.hpp"

namespace cv {
namespace sportpose {
namespace detail {

Vec3d mirroredOnRay(const Vec3d& eye, const Vec3d& ray, const Vec3d& at, const Vec3d& about)
{
    return eye + (2 * ray.dot(about - eye) - ray.dot(at - eye)) * ray;
}

std::vector<std::vector<Vec3d> > mirroredLimbTargets(const std::vector<Vec3d>& features, const Vec3d& eye,
                                                     const std::vector<Vec3d>& rays, const std::vector<uchar>& marked,
                                                     const std::vector<uchar>& may_turn,
                                                     const std::vector<uchar>& held)
{
    CV_CheckEQ(features.size(), (size_t)FEATURE_COUNT, "mirroredLimbTargets: one point per posing feature");
    CV_CheckEQ(rays.size(), (size_t)FEATURE_COUNT, "mirroredLimbTargets: one ray per posing feature");
    CV_CheckEQ(marked.size(), (size_t)FEATURE_COUNT, "mirroredLimbTargets: one mark flag per posing feature");
    CV_CheckEQ(may_turn.size(), (size_t)FEATURE_COUNT, "mirroredLimbTargets: one flag per posing feature");
    CV_CheckEQ(held.size(), (size_t)FEATURE_COUNT, "mirroredLimbTargets: one flag per posing feature");
    // Legs first, then arms; left before right, so that limb l and l + 1 are a pair.
    struct Limb
    {
        int root, mid, end;
    };
    const std::array<Limb, 4> limbs = {{{FEATURE_L_HIP, FEATURE_L_KNEE, FEATURE_L_ANKLE},
                                        {FEATURE_R_HIP, FEATURE_R_KNEE, FEATURE_R_ANKLE},
                                        {FEATURE_L_SHOULDER, FEATURE_L_ELBOW, FEATURE_L_WRIST},
                                        {FEATURE_R_SHOULDER, FEATURE_R_ELBOW, FEATURE_R_WRIST}}};
    // Each limb's changes, in the order of the documentation (0 the middle joint turned, 1 both, 2 the end alone):
    // where its joints go, and whether the limb can be so changed.
    struct Change
    {
        Vec3d mid, end;
        bool open = false;
    };
    std::array<std::array<Change, 3>, 4> changes;
    for (size_t l = 0; l < limbs.size(); ++l)
    {
        const Limb& limb = limbs[l];
        const Vec3d& root = features[limb.root];
        const Vec3d& mid = features[limb.mid];
        const Vec3d& end = features[limb.end];
        const bool turn_mid = may_turn[limb.mid] && !held[limb.mid] && marked[limb.mid];
        const bool turn_end = may_turn[limb.end] && !held[limb.end] && marked[limb.end] && marked[limb.mid];
        if (turn_mid)
        {
            const Vec3d mid2 = mirroredOnRay(eye, rays[limb.mid], mid, root);
            // The end keeps its depth relative to the middle joint: moved along its ray as far as the middle
            // joint moved along it. A held end (on the floor) stays.
            const bool end_stays = held[limb.end] || !marked[limb.end];
            const Vec3d end2 = end_stays ? end : Vec3d(end + rays[limb.end].dot(mid2 - mid) * rays[limb.end]);
            changes[l][0] = {mid2, end2, true};
            if (turn_end)
                changes[l][1] = {mid2, mirroredOnRay(eye, rays[limb.end], end2, mid2), true};
        }
        if (turn_end)
            changes[l][2] = {mid, mirroredOnRay(eye, rays[limb.end], end, mid), true};
    }
    std::vector<std::vector<Vec3d> > out;
    auto apply = [&](std::vector<Vec3d>& t, size_t l, size_t kind) {
        t[limbs[l].mid] = changes[l][kind].mid;
        t[limbs[l].end] = changes[l][kind].end;
    };
    for (size_t l = 0; l < limbs.size(); ++l)
        for (size_t kind = 0; kind < 3; ++kind)
            if (changes[l][kind].open)
            {
                out.push_back(features);
                apply(out.back(), l, kind);
            }
    for (size_t l = 0; l < limbs.size(); l += 2)
        for (size_t kind = 0; kind < 3; ++kind)
            if (changes[l][kind].open && changes[l + 1][kind].open)
            {
                out.push_back(features);
                apply(out.back(), l, kind);
                apply(out.back(), l + 1, kind);
            }
    return out;
}

bool changesASide(const std::vector<Vec3d>& a, const std::vector<Vec3d>& b, const std::vector<Vec3d>& rays,
                  const std::vector<uchar>& may_turn, double tolerance)
{
    CV_CheckEQ(a.size(), (size_t)FEATURE_COUNT, "changesASide: one point per posing feature");
    CV_CheckEQ(b.size(), (size_t)FEATURE_COUNT, "changesASide: one point per posing feature");
    CV_CheckEQ(rays.size(), (size_t)FEATURE_COUNT, "changesASide: one ray per posing feature");
    CV_CheckEQ(may_turn.size(), (size_t)FEATURE_COUNT, "changesASide: one flag per posing feature");
    for (int f = 0; f < FEATURE_COUNT; ++f)
    {
        const int parent = depthHintParent(f);
        if (parent < 0 || !may_turn[f])
            continue;
        // How far beyond its parent's point of its ray the joint lies along it.
        auto beyond = [&](const std::vector<Vec3d>& p) { return rays[f].dot(p[f] - p[parent]); };
        const double in_a = beyond(a), in_b = beyond(b);
        if (in_a * in_b < 0 && std::abs(in_a) > tolerance && std::abs(in_b) > tolerance)
            return true;
    }
    return false;
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
