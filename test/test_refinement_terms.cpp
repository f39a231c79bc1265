// This file is part of sportpose. The whole-body refinement's terms: each one's analytic Jacobian, by the
// key-frame's parameters and by the body's, against central finite differences of its own residuals, at poses where
// its one-sided bounds are active (away from their kinks).
#include <gtest/gtest.h>

#include <functional>

#include "refinement/posed_body.hpp"
#include "refinement/sequence_terms.hpp"
#include "refinement/terms.hpp"
#include "synthetic_players.hpp"

using namespace cv;
using namespace cv::sportpose;
using namespace cv::sportpose::detail;
using namespace sportpose_test;

namespace {

// One key-frame's set-up: a body, a pose, its marks and camera, the layout of its parameters.
struct TermSetup
{
    BodyDimensions body;
    BodyPose pose;
    PinholeCamera camera;
    ScenePlayerKeyframe marks;
    JointLimits limits;
    BodyParameters shape;
    Eigen::VectorXd x, p;  // the key-frame's and the body's parameters
    Mat3 world_R_pelvis;
};

TermSetup makeSetup(std::mt19937& rng)
{
    TermSetup s;
    s.body = BodyDimensions(uniform(rng, 1.6, 1.9));
    s.body.thigh *= uniform(rng, 0.9, 1.1);  // not the table's proportions
    s.body.upper_arm *= uniform(rng, 0.9, 1.1);
    s.pose = rigidTrunkPose(s.body, s.limits, rng, 0.8, 20 * CV_PI / 180);
    // The spine and neck bent too, so that every coordinate moves something.
    for (int j : {JOINT_LUMBAR, JOINT_THORACIC, JOINT_NECK, JOINT_HEAD, JOINT_L_CLAVICLE, JOINT_R_CLAVICLE})
        s.pose.setRotation(j, s.limits.joints[j].compose(Vec3d(uniform(rng, -0.1, 0.1), uniform(rng, -0.1, 0.1),
                                                                uniform(rng, -0.1, 0.1))));
    s.camera = cameraOnPlayer(s.pose.root_position, s.body.stature(), 300, rng);
    s.marks = markPlayer(s.body, s.pose, s.camera, 0, 3.0, 0.0, 0.05, rng);
    const PoseLayout layout(s.limits);
    s.x = layout.parametersOf(s.pose, s.limits);
    s.x.segment<3>(3) = Eigen::Vector3d(0.01, -0.02, 0.015);  // a root increment away from zero
    s.world_R_pelvis = toQuat(s.pose.rootOrientation()).toRotationMatrix();
    s.p.resize(s.shape.count());
    s.shape.fromBody(s.body, s.p.data());
    return s;
}

// A term's residuals at (x, p), and with `J`, `Jb` their analytic Jacobians.
void evaluateTerm(const TermSetup& s, const KeyframeTerm& term, const Eigen::VectorXd& x, const Eigen::VectorXd& p,
                  Eigen::VectorXd& r, Eigen::MatrixXd* J = nullptr, Eigen::MatrixXd* Jb = nullptr,
                  const std::vector<Vec3d>* held = nullptr)
{
    const PoseLayout layout(s.limits);
    const BodyDimensions body = s.shape.toBody(p.data());
    const BodyTable table(body);
    const BodyJacobian bj(s.shape, body);
    PosedBody posed;
    posed.compute(layout, s.limits, table, x, s.world_R_pelvis, toPoseQ(s.pose), &bj, J != nullptr);
    const KeyframeEvaluation e(posed, body, &bj, x, J != nullptr, held);
    r.setZero(term.rows());
    Eigen::MatrixXd J0 = Eigen::MatrixXd::Zero(term.rows(), layout.count());
    Eigen::MatrixXd Jb0 = Eigen::MatrixXd::Zero(term.rows(), bj.count);
    TermRows out{r.data(), J0, Jb0};
    term.evaluate(e, out);
    if (J)
        *J = J0, *Jb = Jb0;
}

// The analytic Jacobians against central differences; returns the number of rows that were active (non-zero).
int expectJacobianMatches(const TermSetup& s, const KeyframeTerm& term, const std::vector<Vec3d>* held = nullptr)
{
    Eigen::VectorXd r, r1, r2;
    Eigen::MatrixXd J, Jb;
    evaluateTerm(s, term, s.x, s.p, r, &J, &Jb, held);
    const double h = 1e-6;
    for (int c = 0; c < s.x.size(); ++c)
    {
        Eigen::VectorXd a = s.x, b = s.x;
        a[c] += h, b[c] -= h;
        evaluateTerm(s, term, a, s.p, r1, nullptr, nullptr, held);
        evaluateTerm(s, term, b, s.p, r2, nullptr, nullptr, held);
        const Eigen::VectorXd fd = (r1 - r2) / (2 * h);
        for (int i = 0; i < r.size(); ++i)
            EXPECT_NEAR(J(i, c), fd[i], 1e-4 * std::max(1.0, std::abs(fd[i]))) << "row " << i << ", parameter " << c;
    }
    for (int c = 0; c < s.p.size(); ++c)
    {
        Eigen::VectorXd a = s.p, b = s.p;
        a[c] += h, b[c] -= h;
        evaluateTerm(s, term, s.x, a, r1, nullptr, nullptr, held);
        evaluateTerm(s, term, s.x, b, r2, nullptr, nullptr, held);
        const Eigen::VectorXd fd = (r1 - r2) / (2 * h);
        for (int i = 0; i < r.size(); ++i)
            EXPECT_NEAR(Jb(i, c), fd[i], 1e-4 * std::max(1.0, std::abs(fd[i]))) << "row " << i << ", body " << c;
    }
    int active = 0;
    for (int i = 0; i < r.size(); ++i)
        active += r[i] != 0;
    return active;
}

const int kTrials = 4;

TEST(Sportpose_RefinementTerms, reprojectionJacobianMatchesFiniteDifferences)
{
    std::mt19937 rng(1);
    for (int t = 0; t < kTrials; ++t)
    {
        const TermSetup s = makeSetup(rng);
        const KeyframeView view(s.marks, s.camera);
        EXPECT_EQ(expectJacobianMatches(s, *makeReprojectionTerm(view, 2.0)), 2 * FEATURE_COUNT);
    }
}

// Marks 3 px off against a noise of 2 px and a threshold of 1: most points lie beyond it, on the linear part.
TEST(Sportpose_RefinementTerms, reprojectionUnderHuberJacobianMatchesFiniteDifferences)
{
    std::mt19937 rng(2);
    for (int t = 0; t < kTrials; ++t)
    {
        const TermSetup s = makeSetup(rng);
        const KeyframeView view(s.marks, s.camera);
        EXPECT_EQ(expectJacobianMatches(s, *makeReprojectionTerm(view, 2.0, 1.0)), 2 * FEATURE_COUNT);
    }
}

// Each point's two rows square to Huber's loss of its plain error: s up to the threshold's square, linear in the
// error's length beyond.
TEST(Sportpose_RefinementTerms, reprojectionUnderHuberCostsHubersLoss)
{
    std::mt19937 rng(3);
    const TermSetup s = makeSetup(rng);
    const KeyframeView view(s.marks, s.camera);
    const double h = 1.0;
    Eigen::VectorXd plain, robust;
    evaluateTerm(s, *makeReprojectionTerm(view, 2.0), s.x, s.p, plain);
    evaluateTerm(s, *makeReprojectionTerm(view, 2.0, h), s.x, s.p, robust);
    int beyond = 0;
    for (int i = 0; i < plain.size(); i += 2)
    {
        const double sq = plain.segment<2>(i).squaredNorm();
        const double loss = sq <= h * h ? sq : 2 * h * std::sqrt(sq) - h * h;
        beyond += sq > h * h;
        EXPECT_NEAR(robust.segment<2>(i).squaredNorm(), loss, 1e-9 * std::max(1.0, loss)) << "point " << i / 2;
        // The direction of the error is kept.
        EXPECT_NEAR(robust.segment<2>(i).normalized().dot(plain.segment<2>(i).normalized()), 1.0, 1e-12);
    }
    EXPECT_GT(beyond, 0);
    EXPECT_LT(beyond, plain.size() / 2);
}

TEST(Sportpose_RefinementTerms, depthHintJacobianMatchesFiniteDifferences)
{
    std::mt19937 rng(2);
    for (int t = 0; t < kTrials; ++t)
    {
        TermSetup s = makeSetup(rng);
        // Every hint turned round: each joint on the wrong side of its parent, the bound active.
        for (int f = 0; f < FEATURE_COUNT; ++f)
            s.marks.depth_hints[f] = -s.marks.depth_hints[f];
        const KeyframeView view(s.marks, s.camera);
        EXPECT_GT(expectJacobianMatches(s, *makeDepthHintTerm(view, 0.02)), 0);
    }
}

TEST(Sportpose_RefinementTerms, sameDepthJacobianMatchesFiniteDifferences)
{
    std::mt19937 rng(3);
    for (int t = 0; t < kTrials; ++t)
    {
        TermSetup s = makeSetup(rng);
        s.marks.same_depth.assign(FEATURE_COUNT, 0);
        for (int f = 0; f < FEATURE_COUNT; ++f)
            if (depthHintParent(f) >= 0)
                s.marks.depth_hints[f] = 0, s.marks.same_depth[f] = 1;
        const KeyframeView view(s.marks, s.camera);
        EXPECT_GT(expectJacobianMatches(s, *makeSameDepthTerm(view, 0.01)), 0);
    }
}

TEST(Sportpose_RefinementTerms, contactJacobianMatchesFiniteDifferences)
{
    std::mt19937 rng(4);
    for (int t = 0; t < kTrials; ++t)
    {
        TermSetup s = makeSetup(rng);
        s.x[2] += 0.2;  // lifted off its contacts
        for (int f = 0; f < FEATURE_COUNT; ++f)
            s.marks.contacts[f] = f == FEATURE_L_ANKLE || f == FEATURE_R_ANKLE || f == FEATURE_L_KNEE;
        const KeyframeView view(s.marks, s.camera);
        EXPECT_EQ(expectJacobianMatches(s, *makeContactTerm(view)), 3);
    }
}

TEST(Sportpose_RefinementTerms, floorJacobianMatchesFiniteDifferences)
{
    std::mt19937 rng(5);
    int active = 0;
    for (int t = 0; t < kTrials; ++t)
    {
        TermSetup s = makeSetup(rng);
        s.x[2] -= 0.6;  // sunk into the floor to the knees
        active += expectJacobianMatches(s, *makeFloorTerm(s.limits));
    }
    EXPECT_GT(active, 4 * kTrials);
}

TEST(Sportpose_RefinementTerms, jointLimitJacobianMatchesFiniteDifferences)
{
    std::mt19937 rng(6);
    const PoseLayout layout(JointLimits{});
    for (int t = 0; t < kTrials; ++t)
    {
        TermSetup s = makeSetup(rng);
        // Every coordinate pushed beyond its limits (a cone's edge and an interval's).
        for (const PoseLayout::Block& b : layout.blocks())
            for (int k = 0; k < b.size; ++k)
                s.x[b.offset + k] = (k % 2 ? -1 : 1) * uniform(rng, 2.0, 2.5);
        EXPECT_GT(expectJacobianMatches(s, *makeJointLimitTerm(layout, s.limits)), 10);
    }
}

TEST(Sportpose_RefinementTerms, uprightJacobianMatchesFiniteDifferences)
{
    std::mt19937 rng(7);
    for (int t = 0; t < kTrials; ++t)
    {
        const TermSetup s = makeSetup(rng);
        EXPECT_EQ(expectJacobianMatches(s, *makeUprightTerm(0.3)), 2);
    }
}

TEST(Sportpose_RefinementTerms, rotationPriorJacobianMatchesFiniteDifferences)
{
    std::mt19937 rng(8);
    const PoseLayout layout(JointLimits{});
    for (int t = 0; t < kTrials; ++t)
    {
        const TermSetup s = makeSetup(rng);
        Eigen::VectorXd start = s.x;
        start.tail(start.size() - 6).array() += 0.1;
        EXPECT_GT(expectJacobianMatches(s, *makeRotationPriorTerm(layout, start, 0.3, 0.4)), 10);
    }
}

TEST(Sportpose_RefinementTerms, posePriorJacobianMatchesFiniteDifferences)
{
    // A small mixture, trained on poses of the synthetic generator.
    std::mt19937 rng(9);
    std::vector<std::vector<Vec3d> > poses;
    const BodyDimensions body;
    const JointLimits limits;
    for (int i = 0; i < 400; ++i)
        poses.push_back(posingFeatures(body, rigidTrunkPose(body, limits, rng, 0.6, 0.2)));
    const Ptr<PosePrior> prior = PosePrior::create(4);
    prior->train(poses);
    int active = 0;
    for (int t = 0; t < kTrials; ++t)
    {
        TermSetup s = makeSetup(rng);
        for (int f = 0; f < FEATURE_COUNT; ++f)
            s.marks.depth_hints[f] = 0;  // every limb open
        // Judged against a trunk held a little off the pose's own.
        std::vector<Vec3d> held = posingFeatures(s.body, s.pose);
        for (Vec3d& v : held)
            v += Vec3d(0.01, -0.02, 0.01);
        held[FEATURE_R_SHOULDER] += Vec3d(0.02, 0.03, 0);
        active += expectJacobianMatches(s, *makePosePriorTerm(*prior, 0.5, s.marks), &held);
    }
    EXPECT_EQ(active, 4 * kTrials);
}

TEST(Sportpose_RefinementTerms, trunkMotionPointsJacobianMatchesFiniteDifferences)
{
    std::mt19937 rng(10);
    const TermSetup s = makeSetup(rng);
    const PoseLayout layout(s.limits);
    auto points = [&](const Eigen::VectorXd& x, const Eigen::VectorXd& p) {
        const BodyDimensions body = s.shape.toBody(p.data());
        const BodyTable table(body);
        PosedBody posed;
        posed.compute(layout, s.limits, table, x, s.world_R_pelvis, toPoseQ(s.pose), nullptr, false);
        return TrunkMotionTerm::Points(TrunkMotionTerm::pointsOf(posed));
    };
    const BodyTable table(s.body);
    const BodyJacobian bj(s.shape, s.body);
    PosedBody posed;
    posed.compute(layout, s.limits, table, s.x, s.world_R_pelvis, toPoseQ(s.pose), &bj, true);
    Eigen::MatrixXd D, Db;
    TrunkMotionTerm::jacobianOf(posed, layout.trunkCount(), D, Db);
    const double h = 1e-6;
    for (int c = 0; c < layout.trunkCount(); ++c)
    {
        Eigen::VectorXd a = s.x, b = s.x;
        a[c] += h, b[c] -= h;
        const Eigen::VectorXd fd = (points(a, s.p) - points(b, s.p)) / (2 * h);
        for (int i = 0; i < fd.size(); ++i)
            EXPECT_NEAR(D(i, c), fd[i], 1e-6) << "row " << i << ", parameter " << c;
    }
    for (int c = 0; c < s.p.size(); ++c)
    {
        Eigen::VectorXd a = s.p, b = s.p;
        a[c] += h, b[c] -= h;
        const Eigen::VectorXd fd = (points(s.x, a) - points(s.x, b)) / (2 * h);
        for (int i = 0; i < fd.size(); ++i)
            EXPECT_NEAR(Db(i, c), fd[i], 1e-6) << "row " << i << ", body " << c;
    }
}

TEST(Sportpose_RefinementTerms, bodyPriorJacobianMatchesFiniteDifferences)
{
    std::mt19937 rng(11);
    const TermSetup s = makeSetup(rng);
    const BodyPriorTerm term(1.75, 0.1, 0.08, 0.12, 0.2);
    auto residuals = [&](const Eigen::VectorXd& p) {
        Eigen::VectorXd r(term.rows());
        const BodyDimensions body = s.shape.toBody(p.data());
        term.evaluate(p, body, BodyJacobian(s.shape, body), r.data(), nullptr);
        return r;
    };
    Eigen::VectorXd r(term.rows());
    Eigen::MatrixXd J;
    term.evaluate(s.p, s.body, BodyJacobian(s.shape, s.body), r.data(), &J);
    const double h = 1e-6;
    for (int c = 0; c < s.p.size(); ++c)
    {
        Eigen::VectorXd a = s.p, b = s.p;
        a[c] += h, b[c] -= h;
        const Eigen::VectorXd fd = (residuals(a) - residuals(b)) / (2 * h);
        for (int i = 0; i < fd.size(); ++i)
            EXPECT_NEAR(J(i, c), fd[i], 1e-4 * std::max(1.0, std::abs(fd[i]))) << "row " << i << ", body " << c;
    }
}

}  // namespace
