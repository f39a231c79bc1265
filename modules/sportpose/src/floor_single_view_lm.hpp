// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: a fixed-size, allocation-free Levenberg-Marquardt for small least-squares problems, following the
// rules of OpenCV 4.6's cv::LMSolver (the Balda/LMSolve scheme), so that the single-view calibration gives the
// same minimiser, iteration counts and stopping behaviour as the cv::LMSolver path of the multi-view code:
//  - damping lambda * D with D the diagonal of J'J at the starting point (Marquardt scaling), lambda = 1 first;
//  - the gain ratio R of actual to predicted decrease: R > 0.75 halves lambda (to 0 below the cut-off lc),
//    R < 0.25 multiplies it by nu in [2, 10] (from the step's own directional derivative), restarting it from
//    1 / max diag((J'J)^-1) when it was 0;
//  - a step is taken only when it lowers the cost;
//  - stop after max_iterations, or when the last step or the largest residual falls below the tolerance.
// cv::LMSolver solves each damped system by an eigen-decomposition of a cv::Mat; here a fixed-size Cholesky does it
// (an eigen-decomposition only when J'J is singular), which is where most of the time went.
#ifndef OPENCV_SPORTPOSE_FLOOR_SINGLE_VIEW_LM_HPP
#define OPENCV_SPORTPOSE_FLOOR_SINGLE_VIEW_LM_HPP

#include <algorithm>
#include <cfloat>
#include <cmath>

#include <Eigen/Dense>

namespace cv {
namespace sportpose {
namespace detail {

//! How a FixedSizeLM run ended.
struct LMOutcome
{
    int iterations = 0;      //!< iterations done (each one solves one damped system)
    bool converged = false;  //!< stopped on the step or residual tolerance, not on the iteration cap
};

/** The normal equations of a least-squares problem at one point: J'J, J'r, the cost |r|^2 and max |r_i|. */
template <int N>
struct NormalEquations
{
    Eigen::Matrix<double, N, N> JtJ;
    Eigen::Matrix<double, N, 1> Jtr;
    double cost = 0;
    double max_abs_residual = 0;
};

/** The Cholesky factor L L' = A of a symmetric positive definite matrix of fixed size, by plain loops. Eigen's
LDLT and LLT go through dynamic blocks and its general product kernels even at 7 x 7, and cost more than the
whole residual evaluation; these loops unroll. */
template <int N>
class FixedCholesky
{
public:
    //! False when a pivot is not positive: A is not (numerically) positive definite.
    bool compute(const Eigen::Matrix<double, N, N>& A)
    {
        for (int j = 0; j < N; ++j)
        {
            double pivot = A(j, j);
            for (int k = 0; k < j; ++k)
                pivot -= L_(j, k) * L_(j, k);
            if (!(pivot > 0))
                return false;
            L_(j, j) = std::sqrt(pivot);
            inverse_diagonal_(j) = 1.0 / L_(j, j);
            for (int i = j + 1; i < N; ++i)
            {
                double s = A(i, j);
                for (int k = 0; k < j; ++k)
                    s -= L_(i, k) * L_(j, k);
                L_(i, j) = s * inverse_diagonal_(j);
            }
        }
        return true;
    }

    //! A^-1 b, from the factor of the last successful compute().
    Eigen::Matrix<double, N, 1> solve(const Eigen::Matrix<double, N, 1>& b) const
    {
        Eigen::Matrix<double, N, 1> x;
        for (int i = 0; i < N; ++i)  // L y = b
        {
            double s = b(i);
            for (int k = 0; k < i; ++k)
                s -= L_(i, k) * x(k);
            x(i) = s * inverse_diagonal_(i);
        }
        for (int i = N - 1; i >= 0; --i)  // L' x = y
        {
            double s = x(i);
            for (int k = i + 1; k < N; ++k)
                s -= L_(k, i) * x(k);
            x(i) = s * inverse_diagonal_(i);
        }
        return x;
    }

    //! The diagonal of A^-1 = L^-T L^-1: element i is the squared norm of column i of L^-1.
    Eigen::Matrix<double, N, 1> inverseDiagonal() const
    {
        Eigen::Matrix<double, N, N> L_inv = Eigen::Matrix<double, N, N>::Zero();  // lower triangular
        for (int j = 0; j < N; ++j)
        {
            L_inv(j, j) = inverse_diagonal_(j);
            for (int i = j + 1; i < N; ++i)
            {
                double s = 0;
                for (int k = j; k < i; ++k)
                    s -= L_(i, k) * L_inv(k, j);
                L_inv(i, j) = s * inverse_diagonal_(i);
            }
        }
        return L_inv.cwiseAbs2().colwise().sum().transpose();
    }

private:
    Eigen::Matrix<double, N, N> L_;  // lower triangle used
    Eigen::Matrix<double, N, 1> inverse_diagonal_;
};

/** Solves A x = b for a symmetric positive semi-definite A: by Cholesky, or, when A is singular, by the
eigen-decomposition with the null directions dropped (cv::solve with DECOMP_EIG does the same). */
template <int N>
Eigen::Matrix<double, N, 1> solveSymmetric(const Eigen::Matrix<double, N, N>& A, const Eigen::Matrix<double, N, 1>& b)
{
    FixedCholesky<N> cholesky;
    if (cholesky.compute(A))
    {
        const Eigen::Matrix<double, N, 1> x = cholesky.solve(b);
        if (x.allFinite())
            return x;
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>> eig(A);
    const Eigen::Matrix<double, N, 1> w = eig.eigenvalues();
    const double threshold = DBL_EPSILON * N * std::max(w.cwiseAbs().maxCoeff(), DBL_MIN);
    Eigen::Matrix<double, N, 1> coefficients = eig.eigenvectors().transpose() * b;
    for (int i = 0; i < N; ++i)
        coefficients(i) = std::abs(w(i)) > threshold ? coefficients(i) / w(i) : 0.0;
    return eig.eigenvectors() * coefficients;
}

/** The largest diagonal element of the (pseudo-)inverse of a symmetric positive semi-definite matrix. */
template <int N>
double maxDiagonalOfInverse(const Eigen::Matrix<double, N, N>& A)
{
    double max_value = DBL_EPSILON;
    FixedCholesky<N> cholesky;
    if (cholesky.compute(A))
    {
        const Eigen::Matrix<double, N, 1> diagonal = cholesky.inverseDiagonal();
        if (diagonal.allFinite())
            return std::max(max_value, diagonal.maxCoeff());
    }
    for (int i = 0; i < N; ++i)
        max_value = std::max(max_value, std::abs(solveSymmetric<N>(A, Eigen::Matrix<double, N, 1>::Unit(i))(i)));
    return max_value;
}

/** Minimises |r(x)|^2 from `x`, in place. `Problem` provides `static constexpr int kParams`,
`double cost(const Vector&, double* max_abs_residual) const` and
`void normalEquations(const Vector&, NormalEquations<kParams>&) const`. On return `at_x` holds the normal
equations at the final `x`. */
template <typename Problem>
LMOutcome runFixedSizeLM(const Problem& problem, Eigen::Matrix<double, Problem::kParams, 1>& x, int max_iterations,
                         double tolerance, NormalEquations<Problem::kParams>& at_x)
{
    constexpr int N = Problem::kParams;
    using Vector = Eigen::Matrix<double, N, 1>;
    const double kGoodGain = 0.75, kPoorGain = 0.25;

    problem.normalEquations(x, at_x);
    const Vector marquardt_scale = at_x.JtJ.diagonal();
    double lambda = 1, lambda_cutoff = 0.75;

    LMOutcome outcome;
    for (;;)
    {
        Eigen::Matrix<double, N, N> damped = at_x.JtJ;
        damped.diagonal() += lambda * marquardt_scale;
        // Step x_trial = x - d with (J'J + lambda D) d = J'r.
        const Vector d = solveSymmetric<N>(damped, at_x.Jtr);
        const Vector x_trial = x - d;
        const double trial_cost = problem.cost(x_trial, nullptr);
        // Decrease predicted by the linear model: d' (2 J'r - J'J d).
        const double predicted = d.dot(2 * at_x.Jtr - at_x.JtJ * d);
        const double gain = (at_x.cost - trial_cost) / (std::abs(predicted) > DBL_EPSILON ? predicted : 1);

        if (gain > kGoodGain)
        {
            lambda *= 0.5;
            if (lambda < lambda_cutoff)
                lambda = 0;
        }
        else if (gain < kPoorGain)
        {
            const double slope = d.dot(at_x.Jtr);
            double nu = (trial_cost - at_x.cost) / (std::abs(slope) > DBL_EPSILON ? slope : 1) + 2;
            nu = std::min(std::max(nu, 2.0), 10.0);
            if (lambda == 0)
            {
                lambda = lambda_cutoff = 1.0 / maxDiagonalOfInverse<N>(at_x.JtJ);
                nu *= 0.5;
            }
            lambda *= nu;
        }

        if (trial_cost < at_x.cost)
        {
            x = x_trial;
            problem.normalEquations(x, at_x);
        }

        ++outcome.iterations;
        const bool small_step = !(d.cwiseAbs().maxCoeff() >= tolerance);
        const bool small_residual = !(at_x.max_abs_residual >= tolerance);
        if (small_step || small_residual)
        {
            outcome.converged = true;
            break;
        }
        if (outcome.iterations >= max_iterations)
            break;
    }
    return outcome;
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
