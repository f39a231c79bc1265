// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: the normal equations that the whole-body refinement solves after each key-frame's own unknowns are
// eliminated, stored by blocks: the body's unknowns (coupled to every key-frame) and each key-frame's shared ones
// (coupled to the key-frames that a motion prior's term ties it to: its neighbours in time).
#ifndef OPENCV_SPORTPOSE_REDUCED_SYSTEM_HPP
#define OPENCV_SPORTPOSE_REDUCED_SYSTEM_HPP

#include <algorithm>
#include <map>
#include <utility>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Sparse>

namespace cv {
namespace sportpose {
namespace detail {

/** A symmetric system of `nb` body unknowns and `m` unknowns for each of `K` key-frames, in that order. Only the
blocks that a term touches are stored: a motion prior couples each key-frame to its two neighbours on either side
in time, so a dense matrix of K key-frames would cost K^3 to factor where this costs about K (a sparse Cholesky
factorisation with a fill-reducing ordering). */
class ReducedSystem
{
public:
    ReducedSystem(int nb, int m, int K)
        : nb_(nb), m_(m), K_(K), body_(Eigen::MatrixXd::Zero(nb, nb)), body_kf_(K, Eigen::MatrixXd::Zero(nb, m)),
          g_(Eigen::VectorXd::Zero(nb + m * K))
    {
    }

    int size() const { return nb_ + m_ * K_; }
    //! The row of key-frame @p k's first shared unknown.
    int at(int k) const { return nb_ + m_ * k; }

    Eigen::MatrixXd& body() { return body_; }
    //! The coupling of the body's unknowns (rows) to key-frame @p k's (columns).
    Eigen::MatrixXd& bodyKeyframe(int k) { return body_kf_[k]; }
    //! The diagonal block of key-frame @p k.
    Eigen::MatrixXd& keyframe(int k) { return keyframeBlock(k, k); }
    /** Adds @p X to the top-left corner of S(a, b) (all of it when @p X is m x m), and so its transpose to S(b, a)
    (once for a pair of key-frames: S is symmetric). */
    void addKeyframes(int a, int b, const Eigen::MatrixXd& X)
    {
        if (a <= b)
            keyframeBlock(a, b).topLeftCorner(X.rows(), X.cols()) += X;
        else
            keyframeBlock(b, a).topLeftCorner(X.cols(), X.rows()) += X.transpose();
    }
    Eigen::VectorXd& gradient() { return g_; }

    //! Levenberg's damping: every diagonal entry d grows by lambda * max(d, 1e-6).
    void damp(double lambda)
    {
        dampDiagonal(body_, lambda);
        for (int k = 0; k < K_; ++k)
            dampDiagonal(keyframeBlock(k, k), lambda);
    }

    //! Solves S x = -g; false when S is not positive definite or the solution is not finite.
    bool solve(Eigen::VectorXd& x) const
    {
        std::vector<Eigen::Triplet<double> > entries;
        addDense(entries, 0, 0, body_);
        for (int k = 0; k < K_; ++k)
        {
            addDense(entries, 0, at(k), body_kf_[k]);
            addDense(entries, at(k), 0, body_kf_[k].transpose());
        }
        for (const auto& b : blocks_)
        {
            addDense(entries, at(b.first.first), at(b.first.second), b.second);
            if (b.first.first != b.first.second)
                addDense(entries, at(b.first.second), at(b.first.first), b.second.transpose());
        }
        Eigen::SparseMatrix<double> S(size(), size());
        S.setFromTriplets(entries.begin(), entries.end());
        const Eigen::SimplicialLLT<Eigen::SparseMatrix<double> > llt(S);
        if (llt.info() != Eigen::Success)
            return false;
        x = llt.solve(-g_);
        return llt.info() == Eigen::Success && x.allFinite();
    }

    //! Levenberg's damping of one matrix: every diagonal entry d grows by lambda * max(d, 1e-6).
    static void dampDiagonal(Eigen::MatrixXd& A, double lambda)
    {
        for (int i = 0; i < A.rows(); ++i)
            A(i, i) += lambda * std::max(A(i, i), 1e-6);
    }

private:
    Eigen::MatrixXd& keyframeBlock(int a, int b)  // a <= b
    {
        auto it = blocks_.find({a, b});
        if (it == blocks_.end())
            it = blocks_.emplace(std::make_pair(a, b), Eigen::MatrixXd::Zero(m_, m_)).first;
        return it->second;
    }

    static void addDense(std::vector<Eigen::Triplet<double> >& entries, int row, int col, const Eigen::MatrixXd& A)
    {
        for (int j = 0; j < A.cols(); ++j)
            for (int i = 0; i < A.rows(); ++i)
                if (A(i, j) != 0)
                    entries.emplace_back(row + i, col + j, A(i, j));
    }

    int nb_, m_, K_;
    Eigen::MatrixXd body_;
    std::vector<Eigen::MatrixXd> body_kf_;
    std::map<std::pair<int, int>, Eigen::MatrixXd> blocks_;  // S(a, b) for a <= b
    Eigen::VectorXd g_;
};

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
