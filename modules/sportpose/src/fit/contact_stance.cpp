// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: the trunk stood on its floor contacts (contact_stance.hpp).
#include "precomp.hpp"
#include "fit/contact_stance.hpp"
#include "fit/limb_rays.hpp"

#include <algorithm>
#include <utility>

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

// Where the ray of @p ankle meets its sole height, if the ankle is marked on the floor and its ray meets it.
bool ankleOnFloor(const ScenePlayerKeyframe& kf, const PinholeCamera& camera, const BodyDimensions& body, int ankle,
                  Vec3d& on_floor)
{
    return kf.marked[ankle] && kf.contacts[ankle] &&
           rayAtHeight(camera.position(), camera.rayDirection(kf.keypoints[ankle]), body.ankle_height, on_floor);
}

std::vector<ContactLeg> contactLegs(const ScenePlayerKeyframe& kf, const PinholeCamera& camera,
                                    const BodyDimensions& body, const std::vector<Vec3d>& rest, const TrunkFit& trunk)
{
    std::vector<ContactLeg> legs;
    for (int side = 0; side < 2; ++side)
    {
        const int ankle = side ? FEATURE_R_ANKLE : FEATURE_L_ANKLE, hip = side ? FEATURE_R_HIP : FEATURE_L_HIP;
        Vec3d on_floor;
        if (ankleOnFloor(kf, camera, body, ankle, on_floor))
            legs.push_back({trunk.world_R_pelvis * rest[hip] + trunk.world_t_pelvis, on_floor});
    }
    return legs;
}

}  // namespace

namespace {

// How many key-frames with a contact, the nearest in time, a key-frame in the air beyond the first or the last
// contact is extrapolated from: with one (the distance held) a player running at 3 m/s towards the camera started
// a first key-frame in the air 0.5 m off, with three 0.12 m at worst (test_root_motion_prior.cpp, 4 trials), and
// with two the stance feet's stride, each ahead or behind the hips, is doubled.
const size_t kEndFit = 3;

// The mean horizontal distance from the camera of the trunk's hips (rest: restPelvisFrameFeatures(body)).
double hipsDistance(const Vec3d& eye, const std::vector<Vec3d>& rest, const TrunkFit& trunk)
{
    double sum = 0;
    for (int hip : {FEATURE_L_HIP, FEATURE_R_HIP})
    {
        const Vec3d h = trunk.world_R_pelvis * rest[hip] + trunk.world_t_pelvis - eye;
        sum += 0.5 * std::hypot(h[0], h[1]);
    }
    return sum;
}

// The trunk's position scaled about the camera centre by target / current, within a factor 2 either way.
void scaleAboutCamera(const Vec3d& eye, double current, double target, TrunkFit& trunk)
{
    if (!(current > 0) || !(target > 0))
        return;  // a camera right above the hips
    const double scale = std::min(std::max(target / current, 0.5), 2.0);
    trunk.world_t_pelvis = eye + scale * (trunk.world_t_pelvis - eye);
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
    scaleAboutCamera(eye, hips, ankles, trunk);  // (no contact: both 0, nothing moves)
}

double contactDistance(const ScenePlayerKeyframe& kf, const PinholeCamera& camera, const BodyDimensions& body)
{
    const Vec3d eye = camera.position();
    double sum = 0;
    int n = 0;
    for (int ankle : {FEATURE_L_ANKLE, FEATURE_R_ANKLE})
    {
        Vec3d on_floor;
        if (ankleOnFloor(kf, camera, body, ankle, on_floor))
        {
            sum += std::hypot(on_floor[0] - eye[0], on_floor[1] - eye[1]);
            ++n;
        }
    }
    return n ? sum / n : std::numeric_limits<double>::quiet_NaN();
}

std::vector<double> standDistances(const ScenePlayer& player, const std::vector<PinholeCamera>& cameras,
                                   const BodyDimensions& body)
{
    CV_Assert(cameras.size() == player.keyframes.size());
    const double none = std::numeric_limits<double>::quiet_NaN();
    const size_t n = player.keyframes.size();
    std::vector<double> own(n, none), out(n, none);
    for (size_t k = 0; k < n; ++k)
        own[k] = contactDistance(player.keyframes[k], cameras[k], body);
    for (size_t k = 0; k < n; ++k)
    {
        if (std::isfinite(own[k]))
            continue;  // stood on its own contacts
        // The nearest key-frames in time on either side with a contact (the key-frames need not be in order).
        const int frame = player.keyframes[k].frame;
        int before = -1, after = -1;
        for (size_t j = 0; j < n; ++j)
        {
            if (!std::isfinite(own[j]))
                continue;
            const int f = player.keyframes[j].frame;
            if (f < frame && (before < 0 || f > player.keyframes[before].frame))
                before = (int)j;
            if (f > frame && (after < 0 || f < player.keyframes[after].frame))
                after = (int)j;
        }
        if (before >= 0 && after >= 0)
        {
            const double f0 = player.keyframes[before].frame, f1 = player.keyframes[after].frame;
            const double t = (frame - f0) / (f1 - f0);
            out[k] = (1 - t) * own[before] + t * own[after];
        }
        else if (before >= 0 || after >= 0)
        {
            // Beyond the first or last contact: extrapolated by a line fitted over the nearest key-frames with a
            // contact (kEndFit, all on that side), which averages out where each stance foot lies.
            std::vector<std::pair<int, size_t> > side;
            for (size_t j = 0; j < n; ++j)
                if (std::isfinite(own[j]))
                    side.push_back({std::abs(player.keyframes[j].frame - frame), j});
            std::sort(side.begin(), side.end());
            side.resize(std::min(side.size(), kEndFit));
            double sum_t = 0, sum_d = 0, sum_tt = 0, sum_td = 0;  // t: frames from the key-frame
            for (const auto& e : side)
            {
                const double t = player.keyframes[e.second].frame - frame, d = own[e.second];
                sum_t += t, sum_d += d, sum_tt += t * t, sum_td += t * d;
            }
            const double m = (double)side.size(), det = m * sum_tt - sum_t * sum_t;
            // The line's value at t = 0, or the one contact's distance held.
            out[k] = det > 1e-9 ? (sum_d * sum_tt - sum_t * sum_td) / det : sum_d / m;
        }
    }
    return out;
}

void standAtDistance(const PinholeCamera& camera, const std::vector<Vec3d>& rest, double distance, TrunkFit& trunk)
{
    const Vec3d eye = camera.position();
    scaleAboutCamera(eye, hipsDistance(eye, rest, trunk), distance, trunk);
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
