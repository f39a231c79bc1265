// This file is part of sportpose. Tests of the pose scores (opencv2/sportpose/evaluation.hpp): properties, not
// golden numbers.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/sportpose/evaluation.hpp>

namespace {

using namespace cv;
using namespace cv::sportpose;

std::vector<Vec3d> randomPose(RNG& rng, int n = 14)
{
    std::vector<Vec3d> p(n);
    for (Vec3d& v : p)
        v = Vec3d(rng.uniform(-0.5, 0.5), rng.uniform(-0.3, 0.3), rng.uniform(0.0, 1.8));
    return p;
}

Matx33d randomRotation(RNG& rng)
{
    Vec3d r(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0));
    r *= rng.uniform(0.0, CV_PI) / norm(r);
    Matx33d R;
    Rodrigues(r, R);
    return R;
}

std::vector<Vec3d> transformed(const std::vector<Vec3d>& p, double s, const Matx33d& R, const Vec3d& t)
{
    std::vector<Vec3d> q;
    for (const Vec3d& v : p)
        q.push_back(s * (R * v) + t);
    return q;
}

TEST(Sportpose_Evaluation, procrustes_recovers_a_similarity_and_pa_mpjpe_of_a_copy_is_zero)
{
    RNG rng(7);
    for (int trial = 0; trial < 50; ++trial)
    {
        const std::vector<Vec3d> truth = randomPose(rng);
        const double s = rng.uniform(0.3, 3.0);
        const Matx33d R = randomRotation(rng);
        const Vec3d t(rng.uniform(-30.0, 30.0), rng.uniform(-30.0, 30.0), rng.uniform(-5.0, 5.0));
        const std::vector<Vec3d> moved = transformed(truth, s, R, t);
        EXPECT_LT(procrustesMpjpe(moved, truth), 1e-9);
        const SimilarityTransform T = procrustesAlign(truth, moved);
        EXPECT_NEAR(T.scale, s, 1e-9 * s);
        EXPECT_LT(norm(T.R - R, NORM_INF), 1e-9);
        EXPECT_LT(norm(T.t - t), 1e-8);
        EXPECT_NEAR(determinant(T.R), 1.0, 1e-12);
    }
}

TEST(Sportpose_Evaluation, rigid_alignment_keeps_scale_one_and_never_reflects)
{
    RNG rng(11);
    const std::vector<Vec3d> truth = randomPose(rng);
    // A mirror image: the best proper rotation cannot undo it, and the error stays clearly above zero.
    std::vector<Vec3d> mirrored = truth;
    for (Vec3d& v : mirrored)
        v[0] = -v[0];
    const SimilarityTransform rigid = procrustesAlign(mirrored, truth, false);
    EXPECT_EQ(rigid.scale, 1.0);
    EXPECT_NEAR(determinant(rigid.R), 1.0, 1e-12);
    EXPECT_GT(procrustesMpjpe(mirrored, truth), 0.01);
}

TEST(Sportpose_Evaluation, root_relative_mpjpe_ignores_translation_and_absolute_does_not)
{
    RNG rng(3);
    for (int trial = 0; trial < 20; ++trial)
    {
        const std::vector<Vec3d> truth = randomPose(rng);
        std::vector<Vec3d> predicted = truth;
        for (Vec3d& v : predicted)
            v += Vec3d(rng.gaussian(0.02), rng.gaussian(0.02), rng.gaussian(0.02));
        const double rr = rootRelativeMpjpe(predicted, truth, 0);
        const Vec3d shift(rng.uniform(-10.0, 10.0), rng.uniform(-10.0, 10.0), rng.uniform(-1.0, 1.0));
        const std::vector<Vec3d> shifted = transformed(predicted, 1.0, Matx33d::eye(), shift);
        EXPECT_NEAR(rootRelativeMpjpe(shifted, truth, 0), rr, 1e-12);
        EXPECT_GT(mpjpe(shifted, truth), norm(shift) - 0.1);
        EXPECT_NEAR(procrustesMpjpe(shifted, truth), procrustesMpjpe(predicted, truth), 1e-9);
    }
}

TEST(Sportpose_Evaluation, per_joint_errors_average_to_the_scores)
{
    RNG rng(5);
    const std::vector<Vec3d> truth = randomPose(rng);
    std::vector<Vec3d> predicted = truth;
    predicted[4] += Vec3d(0.03, 0.04, 0);  // one joint 5 cm off
    Mat e;
    jointErrors(predicted, truth, e);
    ASSERT_EQ(e.rows, 14);
    EXPECT_NEAR(e.at<double>(4), 0.05, 1e-12);
    EXPECT_NEAR(mpjpe(predicted, truth), 0.05 / 14, 1e-12);
    Mat rr;
    EXPECT_NEAR(rootRelativeMpjpe(predicted, truth, 0, rr), 0.05 / 14, 1e-12);
    EXPECT_EQ(rr.at<double>(0), 0.0);  // the root counts, with zero error (Human3.6M protocol 1)
    // The same pose as a 14 x 3 CV_32F matrix.
    std::vector<Vec3d> truth_copy = truth;
    Mat p32, t32;
    Mat((int)predicted.size(), 3, CV_64F, predicted.data()).convertTo(p32, CV_32F);
    Mat((int)truth_copy.size(), 3, CV_64F, truth_copy.data()).convertTo(t32, CV_32F);
    EXPECT_NEAR(mpjpe(p32, t32), 0.05 / 14, 1e-6);
}

TEST(Sportpose_Evaluation, bad_input_throws)
{
    RNG rng(1);
    const std::vector<Vec3d> truth = randomPose(rng);
    std::vector<Vec3d> shorter(truth.begin(), truth.end() - 1);
    EXPECT_THROW(mpjpe(shorter, truth), cv::Exception);
    EXPECT_THROW(mpjpe(std::vector<Vec3d>(), std::vector<Vec3d>()), cv::Exception);
    std::vector<Vec3d> nan = truth;
    nan[2][1] = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(procrustesMpjpe(nan, truth), cv::Exception);
    EXPECT_THROW(rootRelativeMpjpe(truth, truth, 14), cv::Exception);
    EXPECT_THROW(mpjpe(std::vector<Point2d>(14), std::vector<Point2d>(14)), cv::Exception);
    // All points in one place: only a translation is defined.
    const SimilarityTransform T = procrustesAlign(std::vector<Vec3d>(truth.size(), Vec3d(1, 2, 3)), truth);
    EXPECT_EQ(T.scale, 1.0);
}

}  // namespace
