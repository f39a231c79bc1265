// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: one key-frame's share of the whole-body refinement's normal equations.
#ifndef OPENCV_SPORTPOSE_REFINEMENT_NORMAL_EQUATIONS_HPP
#define OPENCV_SPORTPOSE_REFINEMENT_NORMAL_EQUATIONS_HPP

#include <vector>

#include <Eigen/Dense>

namespace cv {
namespace sportpose {
namespace detail {

/** A key-frame's own Gauss-Newton terms from its rows r, J (by its own unknowns), Jb (by the body's): B += J^T J,
g += J^T r, E = J^T Jb; its rows that touch the body, Jbd and rd, for bodyNormalEquations(). Most rows are zero
where they are inactive bounds, and many others touch one coordinate (a prior, a limit): those go straight to the
diagonal, and the products are made over the rest alone. */
inline void keyframeNormalEquations(const Eigen::VectorXd& r, const Eigen::MatrixXd& J, const Eigen::MatrixXd& Jb,
                                    Eigen::MatrixXd& B, Eigen::VectorXd& g, Eigen::MatrixXd& E, Eigen::MatrixXd& Jbd,
                                    Eigen::VectorXd& rd)
{
    const int n = (int)J.cols(), nb = (int)Jb.cols();
    std::vector<int> dense;
    dense.reserve(J.rows());
    for (int i = 0; i < J.rows(); ++i)
    {
        int nonzero = 0, at = -1;
        for (int c = 0; c < n && nonzero < 2; ++c)
            if (J(i, c) != 0)
                ++nonzero, at = c;
        for (int c = 0; c < nb && nonzero < 2; ++c)
            if (Jb(i, c) != 0)
                nonzero += 2;
        if (nonzero == 0)
            continue;
        if (nonzero == 1)
        {
            B(at, at) += J(i, at) * J(i, at);
            g[at] += J(i, at) * r[i];
        }
        else
            dense.push_back(i);
    }
    const int m = (int)dense.size();
    Eigen::MatrixXd Jd(m, n);
    Jbd.resize(m, nb);
    rd.resize(m);
    for (int i = 0; i < m; ++i)
    {
        Jd.row(i) = J.row(dense[i]);
        Jbd.row(i) = Jb.row(dense[i]);
        rd[i] = r[dense[i]];
    }
    B.selfadjointView<Eigen::Lower>().rankUpdate(Jd.transpose());
    B.triangularView<Eigen::StrictlyUpper>() = B.transpose();
    g.noalias() += Jd.transpose() * rd;
    E.noalias() = Jd.transpose() * Jbd;
}

/** The body's share of a key-frame's terms (keyframeNormalEquations()'s Jbd and rd): C += Jbd^T Jbd,
g_body += Jbd^T rd. */
inline void bodyNormalEquations(const Eigen::MatrixXd& Jbd, const Eigen::VectorXd& rd, Eigen::MatrixXd& C,
                                Eigen::VectorXd& g_body)
{
    if (Jbd.cols() == 0)
        return;
    C.selfadjointView<Eigen::Lower>().rankUpdate(Jbd.transpose());
    C.triangularView<Eigen::StrictlyUpper>() = C.transpose();
    g_body.noalias() += Jbd.transpose() * rd;
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
