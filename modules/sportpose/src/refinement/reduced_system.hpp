// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: the normal equations that the whole-body refinement solves after each key-frame's own unknowns are
// eliminated, stored by blocks: the body's unknowns (coupled to every key-frame) and each key-frame's shared ones
// (coupled to the key-frames that a motion prior's term ties it to: its neighbours in time).
#ifndef OPENCV_SPORTPOSE_REDUCED_SYSTEM_HPP
#define OPENCV_SPORTPOSE_REDUCED_SYSTEM_HPP

#include <algorithm>
#include <vector>

#include <Eigen/Dense>

namespace cv {
namespace sportpose {
namespace detail {

/** A symmetric system of `nb` body unknowns and `m` unknowns for each of `K` key-frames, in that order. Only the
blocks that a term touches are stored: a motion prior couples each key-frame to its neighbours within a few places
in the order of the key-frames (their time order), so the key-frames' part is block-banded, and the body an arrow
beside it. It is factored as such (a block-banded Cholesky factorisation of the key-frames' part, then the body's
Schur complement): about K m^3 operations, where a dense matrix of K key-frames would cost K^3 m^3. */
class ReducedSystem
{
public:
    ReducedSystem() : ReducedSystem(0, 0, 0) {}
    ReducedSystem(int nb, int m, int K)
        : nb_(nb), m_(m), K_(K), body_(Eigen::MatrixXd::Zero(nb, nb)), body_kf_(K, Eigen::MatrixXd::Zero(nb, m)),
          band_(1, std::vector<Eigen::MatrixXd>(K, Eigen::MatrixXd::Zero(m, m))), g_(Eigen::VectorXd::Zero(nb + m * K))
    {
    }

    int size() const { return nb_ + m_ * K_; }
    //! The row of key-frame @p k's first shared unknown.
    int at(int k) const { return nb_ + m_ * k; }

    Eigen::MatrixXd& body() { return body_; }
    //! The coupling of the body's unknowns (rows) to key-frame @p k's (columns).
    Eigen::MatrixXd& bodyKeyframe(int k) { return body_kf_[k]; }
    //! The diagonal block of key-frame @p k.
    Eigen::MatrixXd& keyframe(int k) { return band_[0][k]; }
    /** Adds @p X to the top-left corner of S(a, b) (all of it when @p X is m x m), and so its transpose to S(b, a)
    (once for a pair of key-frames: S is symmetric). */
    template <class Matrix>
    void addKeyframes(int a, int b, const Matrix& X)
    {
        if (a <= b)
            block(a, b).topLeftCorner(X.rows(), X.cols()) += X;
        else
            block(b, a).topLeftCorner(X.cols(), X.rows()) += X.transpose();
    }
    Eigen::VectorXd& gradient() { return g_; }

    //! Levenberg's damping: every diagonal entry d grows by lambda * max(d, 1e-6).
    void damp(double lambda)
    {
        dampDiagonal(body_, lambda);
        for (int k = 0; k < K_; ++k)
            dampDiagonal(band_[0][k], lambda);
    }

    //! Solves S x = -g; false when S is not positive definite or the solution is not finite.
    bool solve(Eigen::VectorXd& x) const;

    //! Levenberg's damping of one matrix: every diagonal entry d grows by lambda * max(d, 1e-6).
    static void dampDiagonal(Eigen::MatrixXd& A, double lambda)
    {
        for (int i = 0; i < A.rows(); ++i)
            A(i, i) += lambda * std::max(A(i, i), 1e-6);
    }

private:
    template <int M>
    bool solveWith(Eigen::VectorXd& x) const;

    // S(a, b) for a <= b: the band's diagonal b - a, grown as terms reach farther.
    Eigen::MatrixXd& block(int a, int b)
    {
        const int d = b - a;
        while ((int)band_.size() <= d)
            band_.emplace_back(K_, Eigen::MatrixXd::Zero(m_, m_));
        return band_[d][a];
    }

    int nb_, m_, K_;
    Eigen::MatrixXd body_;
    std::vector<Eigen::MatrixXd> body_kf_;
    std::vector<std::vector<Eigen::MatrixXd> > band_;  // band_[d][k] = S(k, k + d)
    Eigen::VectorXd g_;
};

// The factorisation for key-frame blocks of M unknowns (Eigen::Dynamic: any), so that the common sizes (the root's
// 3, the trunk's 18) run on fixed-size blocks: no allocation and unrolled products.
template <int M>
inline bool ReducedSystem::solveWith(Eigen::VectorXd& x) const
{
    using Block = Eigen::Matrix<double, M, M>;
    using Vector = Eigen::Matrix<double, M, 1>;
    using Rows = Eigen::Matrix<double, Eigen::Dynamic, M>;  // body x key-frame
    const int w = (int)band_.size() - 1;  // the band's half width in blocks
    // L L^T of the key-frames' part: L(k, j) for k - w <= j <= k, within the band (no fill outside it).
    std::vector<Block> L((size_t)K_ * (w + 1), Block(m_, m_));  // L[k (w + 1) + k - j]
    auto at_L = [&](int k, int j) -> Block& { return L[(size_t)k * (w + 1) + (k - j)]; };
    std::vector<Eigen::LLT<Block> > diagonal(K_);
    for (int k = 0; k < K_; ++k)
    {
        for (int j = std::max(0, k - w); j < k; ++j)
        {
            Block s = band_[k - j][j].transpose();  // S(k, j)
            for (int i = std::max(0, k - w); i < j; ++i)
                s.noalias() -= at_L(k, i) * at_L(j, i).transpose();
            // L(k, j) = s L(j, j)^-T
            at_L(k, j) = diagonal[j].matrixL().solve(s.transpose()).transpose();
        }
        Block s = band_[0][k];
        for (int i = std::max(0, k - w); i < k; ++i)
            s.noalias() -= at_L(k, i) * at_L(k, i).transpose();
        diagonal[k].compute(s);
        if (diagonal[k].info() != Eigen::Success)
            return false;
    }
    // The body's rows of the factor, X = B L^-T (B: the body's coupling), and its Schur complement. Without a body
    // there is nothing to solve for (and Eigen's triangular solve of an empty right-hand side reads a null pointer).
    std::vector<Rows> X(K_);
    Eigen::MatrixXd C = body_;
    for (int k = 0; nb_ > 0 && k < K_; ++k)
    {
        Rows b = body_kf_[k];
        for (int i = std::max(0, k - w); i < k; ++i)
            b.noalias() -= X[i] * at_L(k, i).transpose();
        X[k] = diagonal[k].matrixL().solve(b.transpose()).transpose();
        C.noalias() -= X[k] * X[k].transpose();
    }
    Eigen::LLT<Eigen::MatrixXd> body_llt;
    if (nb_ > 0)
    {
        body_llt.compute(C);
        if (body_llt.info() != Eigen::Success)
            return false;
    }
    // Forward: y = L^-1 (-g), key-frames first, then the body.
    std::vector<Vector> y(K_);
    for (int k = 0; k < K_; ++k)
    {
        Vector r = -g_.segment(at(k), m_);
        for (int i = std::max(0, k - w); i < k; ++i)
            r.noalias() -= at_L(k, i) * y[i];
        y[k] = diagonal[k].matrixL().solve(r);
    }
    Eigen::VectorXd yb = -g_.head(nb_);
    for (int k = 0; nb_ > 0 && k < K_; ++k)
        yb.noalias() -= X[k] * y[k];
    x.resize(size());
    if (nb_ > 0)
        x.head(nb_) = body_llt.matrixU().solve(body_llt.matrixL().solve(yb));
    // Backward: L^T x = y.
    for (int k = K_ - 1; k >= 0; --k)
    {
        Vector r = y[k];
        if (nb_ > 0)
            r.noalias() -= X[k].transpose() * x.head(nb_);
        for (int i = k + 1; i <= std::min(K_ - 1, k + w); ++i)
            r.noalias() -= at_L(i, k).transpose() * x.segment(at(i), m_);
        x.segment(at(k), m_) = diagonal[k].matrixU().solve(r);
    }
    return x.allFinite();
}

inline bool ReducedSystem::solve(Eigen::VectorXd& x) const
{
    if (m_ == 18)
        return solveWith<18>(x);
    if (m_ == 3)
        return solveWith<3>(x);
    return solveWith<Eigen::Dynamic>(x);
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
