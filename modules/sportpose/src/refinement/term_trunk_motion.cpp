// This file is part of sportpose, a module in the style of OpenCV contrib.
// The prior on the trunk's motion relative to the pelvis between key-frames.
#include "precomp.hpp"
#include "refinement/sequence_terms.hpp"

namespace cv {
namespace sportpose {
namespace detail {

const int TrunkMotionTerm::kFeatures[TrunkMotionTerm::kPoints] = {FEATURE_L_SHOULDER, FEATURE_R_SHOULDER,
                                                                  FEATURE_L_HIP, FEATURE_R_HIP};

TrunkMotionTerm::TrunkMotionTerm(const std::vector<int>& frames, double fps, double sigma)
    : terms_(accelerationWeights(frames, fps, sigma))
{
}

TrunkMotionTerm::Points TrunkMotionTerm::pointsOf(const PosedBody& posed)
{
    Points p;
    const Vec3 pelvis = posed.feature(FEATURE_PELVIS);
    for (int i = 0; i < kPoints; ++i)
        p.segment<3>(3 * i) = posed.feature(kFeatures[i]) - pelvis;
    return p;
}

void TrunkMotionTerm::jacobianOf(const PosedBody& posed, int shared, Eigen::MatrixXd& D, Eigen::MatrixXd& Db)
{
    PointJacobian Jp, J;
    PointBodyJacobian Jbp, Jb;
    posed.featureJacobian(FEATURE_PELVIS, Jp, Jbp);
    D.setZero(3 * kPoints, shared);
    Db.setZero(3 * kPoints, posed.bodyParameterCount());
    for (int i = 0; i < kPoints; ++i)
    {
        posed.featureJacobian(kFeatures[i], J, Jb);
        D.middleRows<3>(3 * i) = (J - Jp).leftCols(shared);
        if (Db.cols() > 0)
            Db.middleRows<3>(3 * i) = Jb - Jbp;
    }
}

double TrunkMotionTerm::squaredNorm(const std::vector<Points>& points) const
{
    double c = 0;
    for (const AccelerationWeights& t : terms_)
    {
        Points r = Points::Zero();
        for (int a = 0; a < 3; ++a)
            r += t.c[a] * points[t.k[a]];
        c += r.squaredNorm();
    }
    return c;
}

void TrunkMotionTerm::addNormalEquations(const std::vector<Points>& points, const std::vector<Eigen::MatrixXd>& D,
                                         const std::vector<Eigen::MatrixXd>& Db, ReducedSystem& S) const
{
    for (const AccelerationWeights& t : terms_)
    {
        // J = [J_body, c_a D_a for the term's three key-frames]: its normal equations block by block.
        Points r = Points::Zero();
        for (int a = 0; a < 3; ++a)
            r += t.c[a] * points[t.k[a]];
        const int nb = (int)Db[t.k[0]].cols();
        Eigen::MatrixXd J_body = Eigen::MatrixXd::Zero(r.size(), nb);
        for (int a = 0; a < 3 && nb > 0; ++a)
            J_body += t.c[a] * Db[t.k[a]];
        const int m = (int)D[t.k[0]].cols();
        S.body().noalias() += J_body.transpose() * J_body;
        S.gradient().head(nb).noalias() += J_body.transpose() * r;
        for (int a = 0; a < 3; ++a)
        {
            const Eigen::MatrixXd J_a = t.c[a] * D[t.k[a]];
            S.bodyKeyframe(t.k[a]).noalias() += J_body.transpose() * J_a;
            S.gradient().segment(S.at(t.k[a]), m).noalias() += J_a.transpose() * r;
            for (int b = a; b < 3; ++b)  // S(b, a) is S(a, b)'s transpose
                S.addKeyframes(t.k[a], t.k[b], J_a.transpose() * (t.c[b] * D[t.k[b]]));
        }
    }
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
