// This file is part of sportpose, a module in the style of OpenCV contrib.
// The prior on the root's acceleration between key-frames, and the weights every motion prior shares.
#include "precomp.hpp"
#include "refinement/sequence_terms.hpp"

#include <numeric>

namespace cv {
namespace sportpose {
namespace detail {

namespace {

// The reference spacing of the motion priors: key-frames 0.2 s apart, where a spread is its option's.
const double kReferenceSpacing = 0.2;  // s

Eigen::Vector3d rootAcceleration(const RefinementState& s, const AccelerationWeights& t)
{
    Eigen::Vector3d r = Eigen::Vector3d::Zero();
    for (int a = 0; a < 3; ++a)
        r += t.c[a] * s.x[t.k[a]].head<3>();
    return r;
}

}  // namespace

std::vector<AccelerationWeights> accelerationWeights(const std::vector<int>& frames, double fps, double sigma)
{
    std::vector<AccelerationWeights> terms;
    if (!(sigma > 0) || !(fps > 0) || frames.size() < 3)
        return terms;
    std::vector<int> order(frames.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return frames[a] < frames[b]; });
    for (size_t i = 1; i + 1 < order.size(); ++i)
    {
        const int k0 = order[i - 1], k1 = order[i], k2 = order[i + 1];
        const double d1 = (frames[k1] - frames[k0]) / fps, d2 = (frames[k2] - frames[k1]) / fps;
        if (!(d1 > 0) || !(d2 > 0))
            continue;  // two key-frames of one frame: no time between them
        const double spread = sigma * std::sqrt(kReferenceSpacing / (0.5 * (d1 + d2)));
        terms.push_back({{k0, k1, k2},
                         {2 / (d1 * (d1 + d2) * spread), -2 / (d1 * d2 * spread), 2 / (d2 * (d1 + d2) * spread)}});
    }
    return terms;
}

RootMotionTerm::RootMotionTerm(const std::vector<int>& frames, double fps, double sigma)
    : terms_(accelerationWeights(frames, fps, sigma))
{
}

double RootMotionTerm::squaredNorm(const RefinementState& s) const
{
    double c = 0;
    for (const AccelerationWeights& t : terms_)
        c += rootAcceleration(s, t).squaredNorm();
    return c;
}

void RootMotionTerm::addNormalEquations(const RefinementState& s, ReducedSystem& S) const
{
    for (const AccelerationWeights& t : terms_)
    {
        const Eigen::Vector3d r = rootAcceleration(s, t);
        for (int a = 0; a < 3; ++a)
        {
            S.gradient().segment(S.at(t.k[a]), 3) += t.c[a] * r;
            for (int b = a; b < 3; ++b)  // S(b, a) is S(a, b)'s transpose
                S.addKeyframes(t.k[a], t.k[b], t.c[a] * t.c[b] * Eigen::MatrixXd::Identity(3, 3));
        }
    }
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
