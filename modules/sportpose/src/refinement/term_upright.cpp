// This file is part of sportpose, a module in the style of OpenCV contrib.
// The trunk's tilt from the vertical under a Cauchy prior (uprightResiduals()).
#include "precomp.hpp"
#include "refinement/upright_prior.hpp"
#include "refinement/terms.hpp"

namespace cv {
namespace sportpose {
namespace detail {

namespace {

class UprightTerm CV_FINAL : public KeyframeTerm
{
public:
    explicit UprightTerm(double sigma) : sin_sigma_(std::sin(sigma)) {}

    int rows() const CV_OVERRIDE { return 2; }

    void evaluate(const KeyframeEvaluation& e, TermRows& out) const CV_OVERRIDE
    {
        const PosedBody& posed = e.posed;
        const Vec3 v = posed.position(JOINT_NECK) - posed.position(JOINT_PELVIS);
        uprightResiduals(fromVec(posed.position(JOINT_PELVIS)), fromVec(posed.position(JOINT_NECK)), sin_sigma_,
                         out.r);
        if (!e.derivatives)
            return;
        const double length = v.norm();
        if (!(length > 1e-12))
            return;
        // r = (a, b) g(a^2 + b^2) with (a, b) the horizontal part of the unit trunk axis over sin(sigma) and
        // g(u2) = sqrt(log1p(u2) / u2).
        const Vec3 up = v / length;
        const double a = up.x() / sin_sigma_, b = up.y() / sin_sigma_, u2 = a * a + b * b;
        double g, dg;  // g and dg / du2
        if (u2 > 1e-6)
        {
            const double ratio = std::log1p(u2) / u2;
            g = std::sqrt(ratio);
            dg = (1 / (1 + u2) - ratio) / u2 / (2 * g);
        }
        else
        {
            g = 1 - 0.25 * u2;
            dg = -0.25 + (13.0 / 48.0) * u2;
        }
        Eigen::Matrix2d dr_dab;
        dr_dab << g + 2 * a * a * dg, 2 * a * b * dg, 2 * a * b * dg, g + 2 * b * b * dg;
        // d(a, b) / d(up) d(up) / dv: the first two rows of (I - up up^T) / |v|, over sin(sigma).
        const Mat3 dup = (Mat3::Identity() - up * up.transpose()) / length;
        const Eigen::Matrix<double, 2, 3> dr_dv = dr_dab * dup.topRows<2>() / sin_sigma_;
        PointJacobian Jn, Jp;
        PointBodyJacobian Jbn, Jbp;
        posed.pointJacobian(JOINT_NECK, posed.position(JOINT_NECK), nullptr, Jn, Jbn);
        posed.pointJacobian(JOINT_PELVIS, posed.position(JOINT_PELVIS), nullptr, Jp, Jbp);
        out.J.noalias() = dr_dv * (Jn - Jp);
        if (out.Jb.cols() > 0)
            out.Jb.noalias() = dr_dv * (Jbn - Jbp);
    }

private:
    double sin_sigma_;
};

}  // namespace

std::unique_ptr<KeyframeTerm> makeUprightTerm(double sigma)
{
    CV_Assert(sigma > 0);
    return std::unique_ptr<KeyframeTerm>(new UprightTerm(sigma));
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
