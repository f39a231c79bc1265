// This file is part of sportpose. Property tests of the whole-body refinement's reduced system (src/reduced_system.hpp):
// stored by blocks and factored sparse, it solves what the dense matrix of the same blocks solves.
#include <gtest/gtest.h>

#include <random>

#include "refinement/normal_equations.hpp"
#include "refinement/reduced_system.hpp"

using cv::sportpose::detail::ReducedSystem;

namespace {

// Random blocks of a key-frame chain: a body arrow and each key-frame coupled to the next two (a motion prior's
// term), written both into @p S and into the dense @p A; positive definite by a dominant diagonal.
void fillChain(std::mt19937& rng, int nb, int m, int K, ReducedSystem& S, Eigen::MatrixXd& A)
{
    std::normal_distribution<double> n01(0, 1);
    auto random = [&](int rows, int cols) {
        Eigen::MatrixXd X(rows, cols);
        for (int j = 0; j < cols; ++j)
            for (int i = 0; i < rows; ++i)
                X(i, j) = n01(rng);
        return X;
    };
    A = Eigen::MatrixXd::Zero(S.size(), S.size());
    const Eigen::MatrixXd body = random(nb, nb);
    S.body() = body * body.transpose();
    A.topLeftCorner(nb, nb) = S.body();
    for (int k = 0; k < K; ++k)
    {
        S.bodyKeyframe(k) = random(nb, m);
        A.block(0, S.at(k), nb, m) = S.bodyKeyframe(k);
        A.block(S.at(k), 0, m, nb) = S.bodyKeyframe(k).transpose();
        for (int d = 1; d <= 2 && k + d < K; ++d)
        {
            // Added from the later key-frame's side for one pair: the transpose must land in the same block.
            const Eigen::MatrixXd X = random(m, m);
            if (d == 1)
                S.addKeyframes(k, k + d, X);
            else
                S.addKeyframes(k + d, k, X.transpose());
            A.block(S.at(k), S.at(k + d), m, m) += X;
            A.block(S.at(k + d), S.at(k), m, m) += X.transpose();
        }
    }
    for (int k = 0; k < K; ++k)
    {
        const Eigen::MatrixXd X = random(m, m);
        const Eigen::MatrixXd diagonal = X * X.transpose() + 10.0 * (nb + 3 * m) * Eigen::MatrixXd::Identity(m, m);
        S.addKeyframes(k, k, diagonal);
        A.block(S.at(k), S.at(k), m, m) += diagonal;
    }
    S.body() += 10.0 * (nb + K * m) * Eigen::MatrixXd::Identity(nb, nb);
    A.topLeftCorner(nb, nb) += 10.0 * (nb + K * m) * Eigen::MatrixXd::Identity(nb, nb);
    S.gradient() = random(S.size(), 1);
}

}  // namespace

TEST(Sportpose_ReducedSystem, solvesWhatTheDenseMatrixSolves)
{
    std::mt19937 rng(81);
    // Blocks of any size, and of the sizes factored on fixed-size blocks (the root's 3, the trunk's 24).
    for (const int m : {4, 3, 24})
    for (const int K : {1, 3, 12})
    {
        ReducedSystem S(5, m, K);
        Eigen::MatrixXd A;
        fillChain(rng, 5, m, K, S, A);
        S.damp(0.1);
        for (int i = 0; i < A.rows(); ++i)
            A(i, i) += 0.1 * std::max(A(i, i), 1e-6);
        Eigen::VectorXd x;
        ASSERT_TRUE(S.solve(x)) << K;
        const Eigen::VectorXd dense = A.llt().solve(-S.gradient());
        EXPECT_LT((x - dense).norm(), 1e-9 * (1 + dense.norm())) << K << " key-frames of " << m;
    }
}

TEST(Sportpose_ReducedSystem, solvesWithoutABody)
{
    // A key-frame refined alone with its body held has no body unknowns: nothing of the body's part is solved (the
    // sanitizer build caught a triangular solve of an empty right-hand side reading a null pointer).
    std::mt19937 rng(83);
    for (const int m : {4, 3, 24})
    {
        ReducedSystem S(0, m, 3);
        Eigen::MatrixXd A;
        fillChain(rng, 0, m, 3, S, A);
        Eigen::VectorXd x;
        ASSERT_TRUE(S.solve(x)) << m;
        const Eigen::VectorXd dense = A.llt().solve(-S.gradient());
        EXPECT_LT((x - dense).norm(), 1e-9 * (1 + dense.norm())) << m;
    }
}

TEST(Sportpose_ReducedSystem, refusesASystemThatIsNotPositiveDefinite)
{
    ReducedSystem S(1, 2, 2);
    S.body()(0, 0) = 1;
    S.addKeyframes(0, 0, Eigen::Matrix2d::Identity());
    S.addKeyframes(1, 1, -Eigen::Matrix2d::Identity());
    Eigen::VectorXd x;
    EXPECT_FALSE(S.solve(x));
}

TEST(Sportpose_ReducedSystem, normalEquationsAreTheDenseProducts)
{
    // Rows of every kind: zero (an inactive bound), one coordinate (a prior), several, some touching the body.
    std::mt19937 rng(82);
    std::normal_distribution<double> n01(0, 1);
    const int rows = 40, n = 12, nb = 5;
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(rows, n), Jb = Eigen::MatrixXd::Zero(rows, nb);
    Eigen::VectorXd r(rows);
    for (int i = 0; i < rows; ++i)
    {
        r[i] = n01(rng);
        const int kind = i % 4;
        if (kind == 1)
            J(i, i % n) = n01(rng);
        else if (kind >= 2)
            for (int c = 0; c < n; ++c)
                J(i, c) = n01(rng);
        if (kind == 3)
            for (int c = 0; c < nb; ++c)
                Jb(i, c) = n01(rng);
    }
    Eigen::MatrixXd B = Eigen::MatrixXd::Zero(n, n), C = Eigen::MatrixXd::Identity(nb, nb), E;
    Eigen::VectorXd g = Eigen::VectorXd::Zero(n), g_body = Eigen::VectorXd::Ones(nb);
    Eigen::MatrixXd Jbd;
    Eigen::VectorXd rd;
    cv::sportpose::detail::keyframeNormalEquations(r, J, Jb, B, g, E, Jbd, rd);
    cv::sportpose::detail::bodyNormalEquations(Jbd, rd, C, g_body);
    EXPECT_LT((B - J.transpose() * J).norm(), 1e-12 * B.norm());
    EXPECT_LT((g - J.transpose() * r).norm(), 1e-12 * g.norm());
    EXPECT_LT((E - J.transpose() * Jb).norm(), 1e-12 * E.norm());
    EXPECT_LT((C - Eigen::MatrixXd::Identity(nb, nb) - Jb.transpose() * Jb).norm(), 1e-12 * C.norm());
    EXPECT_LT((g_body - Eigen::VectorXd::Ones(nb) - Jb.transpose() * r).norm(), 1e-12 * g_body.norm());
}
