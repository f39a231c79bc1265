// This file is part of sportpose, a module in the style of OpenCV contrib.
// The priors on the body's dimensions: anthropometric proportions and the stature.
#include "precomp.hpp"
#include "refinement/sequence_terms.hpp"

namespace cv {
namespace sportpose {
namespace detail {

namespace {

// How closely the stature parameter is the body's own stature (relative): a parameter of the proportions'
// reference, tied to what the lengths add up to.
const double kStatureTie = 0.005;

}  // namespace

BodyPriorTerm::BodyPriorTerm(double stature, double stature_sigma, double limb_sigma, double trunk_sigma,
                             double width_sigma)
    : log_stature_prior_(std::log(stature)), stature_sigma_(stature_sigma),
      proportion_sigmas_(shape_.proportionSigmas(limb_sigma, trunk_sigma, width_sigma))
{
}

void BodyPriorTerm::evaluate(const Eigen::VectorXd& p, const BodyDimensions& body, const BodyJacobian& bj, double* r,
                             Eigen::MatrixXd* J) const
{
    const int n = (int)shape_.free.size(), stature = shape_.count() - 1;
    if (J)
        J->setZero(rows(), shape_.count());
    for (int i = 0; i < n; ++i)
    {
        // log-length - log-share - log-stature
        r[i] = shape_.proportion(p.data(), i) / proportion_sigmas_[i];
        if (J)
        {
            (*J)(i, i) = 1 / proportion_sigmas_[i];
            (*J)(i, stature) = -1 / proportion_sigmas_[i];
        }
    }
    r[n] = (std::log(body.stature()) - p[stature]) / kStatureTie;
    r[n + 1] = (p[stature] - log_stature_prior_) / stature_sigma_;
    if (J)
    {
        J->row(n) = bj.log_stature / kStatureTie;
        (*J)(n, stature) -= 1 / kStatureTie;
        (*J)(n + 1, stature) = 1 / stature_sigma_;
    }
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
