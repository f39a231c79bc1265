// This file is part of sportpose, a module in the style of OpenCV contrib.
// The prior on the trunk's motion relative to the pelvis between key-frames.
#include "precomp.hpp"
#include "refinement/sequence_terms.hpp"
#include "fit/keyframe_parallel.hpp"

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
    // Fixed-capacity blocks: a term's three key-frames' Jacobians are small, and a heap allocation per product was
    // most of the term's cost.
    using PointsByShared = Eigen::Matrix<double, 3 * kPoints, Eigen::Dynamic, 0, 3 * kPoints, kMaxPoseParameters>;
    using PointsByBody = Eigen::Matrix<double, 3 * kPoints, Eigen::Dynamic, 0, 3 * kPoints, kMaxBodyParameters>;
    using SharedBlock = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxPoseParameters, kMaxPoseParameters>;
    using BodyBlock = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxBodyParameters, kMaxBodyParameters>;
    using BodyByShared =
        Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxBodyParameters, kMaxPoseParameters>;
    using SharedVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxPoseParameters, 1>;
    using BodyVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxBodyParameters, 1>;
    // One term's share of the normal equations, J = [J_body, c_a D_a for its three key-frames], block by block.
    struct Share
    {
        Share() {}  // not value-initialised: std::vector would zero every block's whole capacity (MBs per call)
        BodyBlock body;
        BodyVector body_gradient;
        BodyByShared body_keyframe[3];
        SharedVector gradient[3];
        SharedBlock keyframes[3][3];  // [a][b] for b >= a; S(b, a) is S(a, b)'s transpose
    };
    // The products on OpenCV's threads, term by term; summed below in the terms' order, so the same for any number
    // of threads.
    std::vector<Share> shares(terms_.size());
    forEachKeyframe(terms_.size(), [&](size_t i) {
        const AccelerationWeights& t = terms_[i];
        Share& share = shares[i];
        Points r = Points::Zero();
        for (int a = 0; a < 3; ++a)
            r += t.c[a] * points[t.k[a]];
        const int nb = (int)Db[t.k[0]].cols();
        PointsByBody J_body = PointsByBody::Zero(3 * kPoints, nb);
        for (int a = 0; a < 3 && nb > 0; ++a)
            J_body += t.c[a] * Db[t.k[a]];
        if (nb > 0)
        {
            share.body.noalias() = J_body.transpose() * J_body;
            share.body_gradient.noalias() = J_body.transpose() * r;
        }
        PointsByShared J[3];
        for (int a = 0; a < 3; ++a)
            J[a] = t.c[a] * D[t.k[a]];
        for (int a = 0; a < 3; ++a)
        {
            if (nb > 0)
                share.body_keyframe[a].noalias() = J_body.transpose() * J[a];
            share.gradient[a].noalias() = J[a].transpose() * r;
            for (int b = a; b < 3; ++b)
                share.keyframes[a][b].noalias() = J[a].transpose() * J[b];
        }
    });
    for (size_t i = 0; i < terms_.size(); ++i)
    {
        const AccelerationWeights& t = terms_[i];
        const Share& share = shares[i];
        const int nb = (int)Db[t.k[0]].cols(), m = (int)D[t.k[0]].cols();
        if (nb > 0)
        {
            S.body() += share.body;
            S.gradient().head(nb) += share.body_gradient;
        }
        for (int a = 0; a < 3; ++a)
        {
            if (nb > 0)
                S.bodyKeyframe(t.k[a]) += share.body_keyframe[a];
            S.gradient().segment(S.at(t.k[a]), m) += share.gradient[a];
            for (int b = a; b < 3; ++b)
                S.addKeyframes(t.k[a], t.k[b], share.keyframes[a][b]);
        }
    }
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
