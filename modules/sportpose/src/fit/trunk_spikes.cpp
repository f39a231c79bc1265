// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "precomp.hpp"
#include "fit/trunk_spikes.hpp"

#include "opencv2/sportpose/body_model.hpp"
#include "opencv2/sportpose/interpolation.hpp"

namespace cv {
namespace sportpose {
namespace detail {

Vec4d trunkFrame(const std::vector<Vec3d>& features)
{
    CV_Assert(features.size() == (size_t)FEATURE_COUNT);
    const std::vector<Vec3d>& q = features;
    const Vec3d across = (q[FEATURE_R_HIP] - q[FEATURE_L_HIP]) + (q[FEATURE_R_SHOULDER] - q[FEATURE_L_SHOULDER]);
    const Vec3d up = 0.5 * (q[FEATURE_L_SHOULDER] + q[FEATURE_R_SHOULDER]) - q[FEATURE_PELVIS];
    const Vec3d x = normalize(across), forward = up.cross(x);
    CV_Assert(norm(across) > 1e-9 && norm(forward) > 1e-9);
    const Vec3d y = normalize(forward), z = x.cross(y);
    const Matx33d world_R_trunk(x[0], y[0], z[0], x[1], y[1], z[1], x[2], y[2], z[2]);
    Vec3d rvec;
    Rodrigues(world_R_trunk, rvec);
    return quaternionFromRvec(rvec);
}

std::vector<TrunkSpike> findTrunkSpikes(const std::vector<std::vector<Vec3d> >& frame_features,
                                        const std::vector<int>& frames, double spike_rad)
{
    CV_Assert(frame_features.size() == frames.size());
    std::vector<TrunkSpike> spikes;
    if (frames.size() < 3)
        return spikes;
    std::vector<Vec4d> q;
    for (const std::vector<Vec3d>& f : frame_features)
        q.push_back(trunkFrame(f));
    for (size_t k = 1; k + 1 < frames.size(); ++k)
    {
        CV_Assert(frames[k - 1] < frames[k] && frames[k] < frames[k + 1]);
        TrunkSpike s;
        s.before = k - 1, s.at = k, s.after = k + 1;
        s.t = double(frames[k] - frames[k - 1]) / double(frames[k + 1] - frames[k - 1]);
        s.expected = slerp(q[k - 1], q[k + 1], s.t);
        s.deviation = rotationAngle(q[k], s.expected);
        if (s.deviation > spike_rad && s.deviation > rotationAngle(q[k - 1], q[k + 1]))
            spikes.push_back(s);
    }
    // The first and the last key-frame, against the one neighbour they have: with half the evidence, twice the
    // angle. That neighbour's own turn from the next one in, at the rate it shows, is what a real motion could
    // have done in the gap: a spike also turns more than twice that, so that a steady turn, evenly spaced or not,
    // never is one.
    const size_t last = frames.size() - 1;
    const size_t ends[2][3] = {{0, 1, 2}, {last, last - 1, last - 2}};  // the end, its neighbour, the next in
    for (const auto& e : ends)
    {
        TrunkSpike s;
        s.at = e[0], s.before = s.after = e[1], s.t = 0, s.prior_scale = 2;
        s.expected = q[e[1]];
        s.deviation = rotationAngle(q[e[0]], s.expected);
        // (The loop above checked that the frames increase.)
        const double gap = std::abs(frames[e[0]] - frames[e[1]]), inner_gap = std::abs(frames[e[1]] - frames[e[2]]);
        const double possible = rotationAngle(q[e[1]], q[e[2]]) * gap / inner_gap;
        if (s.deviation > 2 * spike_rad && s.deviation > 2 * possible)
            spikes.push_back(s);
    }
    return spikes;
}

double trunkSpikePrior(const std::vector<Vec3d>& features, const std::vector<Vec3d>& before,
                       const std::vector<Vec3d>& after, double t, double sigma)
{
    CV_Assert(features.size() == (size_t)FEATURE_COUNT && before.size() == features.size() &&
              after.size() == features.size() && sigma > 0);
    double sum = 0;
    for (int f : {FEATURE_HEAD, FEATURE_L_HIP, FEATURE_R_HIP, FEATURE_L_SHOULDER, FEATURE_R_SHOULDER})
    {
        const Vec3d expected = (1 - t) * (before[f] - before[FEATURE_PELVIS]) + t * (after[f] - after[FEATURE_PELVIS]);
        const Vec3d e = (features[f] - features[FEATURE_PELVIS]) - expected;
        sum += e.dot(e);
    }
    return 0.5 * sum / (sigma * sigma);
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
