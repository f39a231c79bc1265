// This file is part of sportpose, a module in the style of OpenCV contrib.
// Key-frames refined alone, held near where the whole sequence's refinement put their roots.
#include "precomp.hpp"
#include "refinement/sequence_terms.hpp"

namespace cv {
namespace sportpose {
namespace detail {

RootAnchorTerm::RootAnchorTerm(const std::vector<double>& sigma, const std::vector<Vec3>& at)
{
    CV_Assert(sigma.size() == at.size());
    for (size_t k = 0; k < sigma.size(); ++k)
        if (sigma[k] > 0)
        {
            CV_Assert(at[k].allFinite());
            anchors_.push_back({(int)k, 1 / sigma[k], at[k]});
        }
}

double RootAnchorTerm::squaredNorm(const RefinementState& s) const
{
    double c = 0;
    for (const Anchor& a : anchors_)
        c += (a.c * (s.x[a.k].head<3>() - a.at)).squaredNorm();
    return c;
}

void RootAnchorTerm::addNormalEquations(const RefinementState& s, ReducedSystem& S) const
{
    // Linear, and it touches only its own key-frame's root position.
    for (const Anchor& a : anchors_)
    {
        S.gradient().segment(S.at(a.k), 3) += a.c * a.c * (s.x[a.k].head<3>() - a.at);
        S.addKeyframes(a.k, a.k, a.c * a.c * Eigen::MatrixXd::Identity(3, 3));
    }
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
