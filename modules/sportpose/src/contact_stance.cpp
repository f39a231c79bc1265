// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: the trunk stood on its floor contacts (contact_stance.hpp).
#include "precomp.hpp"
#include "contact_stance.hpp"
#include "limb_rays.hpp"

namespace cv {
namespace sportpose {
namespace detail {

namespace {

// A leg whose ankle is marked on the floor: its hip where the trunk puts it, its ankle where the ankle's ray meets
// the sole height.
struct ContactLeg
{
    Vec3d hip, ankle;
};

std::vector<ContactLeg> contactLegs(const ScenePlayerKeyframe& kf, const PinholeCamera& camera,
                                    const BodyDimensions& body, const std::vector<Vec3d>& rest, const TrunkFit& trunk)
{
    const Vec3d eye = camera.position();
    std::vector<ContactLeg> legs;
    for (int side = 0; side < 2; ++side)
    {
        const int ankle = side ? FEATURE_R_ANKLE : FEATURE_L_ANKLE, hip = side ? FEATURE_R_HIP : FEATURE_L_HIP;
        Vec3d on_floor;
        if (kf.marked[ankle] && kf.contacts[ankle] &&
            rayAtHeight(eye, camera.rayDirection(kf.keypoints[ankle]), body.ankle_height, on_floor))
            legs.push_back({trunk.world_R_pelvis * rest[hip] + trunk.world_t_pelvis, on_floor});
    }
    return legs;
}

}  // namespace

void standOverContacts(const ScenePlayerKeyframe& kf, const PinholeCamera& camera, const BodyDimensions& body,
                       const std::vector<Vec3d>& rest, TrunkFit& trunk)
{
    const Vec3d eye = camera.position();
    double hips = 0, ankles = 0;
    for (const ContactLeg& l : contactLegs(kf, camera, body, rest, trunk))
    {
        const Vec3d h = l.hip - eye, a = l.ankle - eye;
        hips += std::hypot(h[0], h[1]);
        ankles += std::hypot(a[0], a[1]);
    }
    if (!(hips > 0) || !(ankles > 0))
        return;  // no contact, or a camera right above the hips
    const double scale = std::min(std::max(ankles / hips, 0.5), 2.0);
    trunk.world_t_pelvis = eye + scale * (trunk.world_t_pelvis - eye);
}

void reachContacts(const ScenePlayerKeyframe& kf, const PinholeCamera& camera, const BodyDimensions& body,
                   const std::vector<Vec3d>& rest, TrunkFit& trunk)
{
    const std::vector<ContactLeg> legs = contactLegs(kf, camera, body, rest, trunk);
    if (legs.empty())
        return;
    const Vec3d eye = camera.position();
    const double reach = body.thigh + body.shank;
    const Vec3d away = trunk.world_t_pelvis - eye;
    auto excess = [&](double scale) {
        double e = -std::numeric_limits<double>::infinity();
        for (const ContactLeg& l : legs)
            e = std::max(e, norm(l.hip + (scale - 1) * away - l.ankle) - reach);
        return e;
    };
    if (excess(1.0) <= 0)
        return;
    // The scale nearest 1 that reaches (steps of 0.05 %, up to a factor 1.75 either way), else the one that
    // comes closest.
    double best = 1.0, best_excess = excess(1.0);
    for (int i = 1; i <= 1500 && best_excess > 0; ++i)
        for (double scale : {1.0 - 0.0005 * i, 1.0 + 0.0005 * i})
        {
            const double e = excess(scale);
            if (e < best_excess && (best_excess > 0))
                best = scale, best_excess = e;
            if (e <= 0)
                break;
        }
    trunk.world_t_pelvis = eye + best * away;
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
