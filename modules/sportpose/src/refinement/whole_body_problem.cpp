// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "precomp.hpp"
#include "refinement/whole_body_problem.hpp"
#include "refinement/normal_equations.hpp"
#include "fit/keyframe_parallel.hpp"

namespace cv {
namespace sportpose {
namespace detail {

namespace {

std::vector<int> framesOf(const std::vector<WholeBodyKeyframe>& kfs)
{
    std::vector<int> frames;
    for (const WholeBodyKeyframe& kf : kfs)
        frames.push_back(kf.marks->frame);
    return frames;
}

std::vector<double> anchorSigmas(const std::vector<WholeBodyKeyframe>& kfs)
{
    std::vector<double> s;
    for (const WholeBodyKeyframe& kf : kfs)
        s.push_back(kf.root_anchor_sigma);
    return s;
}

std::vector<Vec3> anchorPoints(const std::vector<WholeBodyKeyframe>& kfs)
{
    std::vector<Vec3> a;
    for (const WholeBodyKeyframe& kf : kfs)
        a.push_back(toVec(kf.root_anchor));
    return a;
}

Mat3 rotationOf(const Vec4d& q)
{
    return toQuat(q).toRotationMatrix();
}

}  // namespace

WholeBodyProblem::WholeBodyProblem(const std::vector<WholeBodyKeyframe>& kfs, const BodyDimensions& body,
                                   const JointLimits& limits, const WholeBodyOptions& o)
    : limits_(limits), options_(o), fixed_body_(body), layout_(limits),
      body_prior_(o.stature, o.stature_sigma, o.proportion_sigma, o.trunk_proportion_sigma, o.width_proportion_sigma),
      root_motion_(framesOf(kfs), o.fps, o.root_acceleration_sigma), root_anchors_(anchorSigmas(kfs), anchorPoints(kfs)),
      trunk_motion_(framesOf(kfs), o.fps, o.trunk_acceleration_sigma)
{
    for (const WholeBodyKeyframe& kf : kfs)
    {
        std::unique_ptr<Keyframe> k(new Keyframe(kf));
        k->base = toPoseQ(kf.pose);
        const KeyframeView& v = k->view;
        k->terms.push_back(
            kf.marks->proposed
                ? makeReprojectionTerm(v, o.point_sigma_px * o.proposed_sigma_scale, o.proposed_reprojection_huber)
                : makeReprojectionTerm(v, o.point_sigma_px, o.reprojection_huber));
        k->terms.push_back(makeDepthHintTerm(v, o.hint_margin));
        k->terms.push_back(makeSameDepthTerm(v, o.same_depth_tolerance));
        k->terms.push_back(makeContactTerm(v));
        k->terms.push_back(makeFloorTerm(limits));
        if (o.upright_sigma > 0)
            k->terms.push_back(makeUprightTerm(o.upright_sigma));
        if (o.pose_prior && o.pose_prior_weight > 0)
            k->terms.push_back(makePosePriorTerm(*o.pose_prior, o.pose_prior_weight, kf.told ? *kf.told : *kf.marks));
        k->terms.push_back(makeJointLimitTerm(layout_, limits));
        k->terms.push_back(makeRotationPriorTerm(layout_, layout_.parametersOf(kf.pose, limits), o.hip_twist_sigma,
                                                 o.shoulder_twist_sigma, o.prior_towards_start));
        for (const auto& t : k->terms)
            k->rows += t->rows();
        starts_.push_back(kf.pose);
        keyframes_.push_back(std::move(k));
    }
    stride_ = trunk_motion_.empty() ? 3 : layout_.trunkCount();
}

RefinementState WholeBodyProblem::start() const
{
    RefinementState s;
    for (const BodyPose& pose : starts_)
    {
        s.x.push_back(layout_.parametersOf(pose, limits_));
        s.world_R_pelvis.push_back(rotationOf(pose.rootOrientation()));
    }
    s.body.resize(body_prior_.shape().count());
    body_prior_.shape().fromBody(fixed_body_, s.body.data());
    return s;
}

BodyDimensions WholeBodyProblem::bodyOf(const Eigen::VectorXd& p) const
{
    return options_.fit_body ? body_prior_.shape().toBody(p.data()) : fixed_body_;
}

BodyPose WholeBodyProblem::poseOf(const RefinementState& s, size_t k) const
{
    return fromPoseQ(layout_.poseOf(s.x[k], s.world_R_pelvis[k], keyframes_[k]->base, limits_));
}

void WholeBodyProblem::holdPriorTrunk(RefinementState& s) const
{
    s.prior_trunk.clear();
    if (!options_.pose_prior || !(options_.pose_prior_weight > 0))
        return;
    const BodyDimensions body = bodyOf(s.body);
    for (size_t k = 0; k < keyframes_.size(); ++k)
        s.prior_trunk.push_back(posingFeatures(body, poseOf(s, k)));
}

void WholeBodyProblem::evaluate(const RefinementState& s, size_t k, const BodyTable& table, const BodyDimensions& body,
                                const BodyJacobian* bj, Eigen::VectorXd& r, Eigen::MatrixXd* J, Eigen::MatrixXd* Jb,
                                PosedBody& posed) const
{
    const Keyframe& kf = *keyframes_[k];
    const bool derivatives = J != nullptr;
    posed.compute(layout_, limits_, table, s.x[k], s.world_R_pelvis[k], kf.base, bj, derivatives);
    const KeyframeEvaluation e(posed, body, bj, s.x[k], derivatives, s.prior_trunk.size() > k ? &s.prior_trunk[k] : nullptr);
    const int n = layout_.count(), nb = bj ? bj->count : 0;
    r.resize(kf.rows);
    Eigen::MatrixXd no_J(0, n), no_Jb(0, nb);
    if (derivatives)
    {
        J->setZero(kf.rows, n);
        Jb->setZero(kf.rows, nb);
    }
    int row = 0;
    for (const auto& t : kf.terms)
    {
        const int m = t->rows();
        TermRows out{r.data() + row, derivatives ? J->middleRows(row, m) : no_J.middleRows(0, 0),
                     derivatives ? Jb->middleRows(row, m) : no_Jb.middleRows(0, 0)};
        t->evaluate(e, out);
        row += m;
    }
}

double WholeBodyProblem::cost(const RefinementState& s) const
{
    const BodyDimensions body = bodyOf(s.body);
    const BodyTable table(body);
    // The key-frames' rows are independent: evaluated on OpenCV's threads, summed in order.
    const size_t K = keyframes_.size();
    std::vector<double> squared(K);
    std::vector<TrunkMotionTerm::Points> points(trunk_motion_.empty() ? 0 : K);
    forEachKeyframe(K, [&](size_t k) {
        Eigen::VectorXd r;
        PosedBody posed;
        evaluate(s, k, table, body, nullptr, r, nullptr, nullptr, posed);
        squared[k] = r.squaredNorm();
        if (!trunk_motion_.empty())
            points[k] = TrunkMotionTerm::pointsOf(posed);
    });
    double c = 0;
    for (double q : squared)
        c += q;
    Eigen::VectorXd r;
    c += root_motion_.squaredNorm(s) + root_anchors_.squaredNorm(s);
    if (!trunk_motion_.empty())
        c += trunk_motion_.squaredNorm(points);
    if (options_.fit_body)
    {
        r.resize(body_prior_.rows());
        body_prior_.evaluate(s.body, body, BodyJacobian(), r.data(), nullptr);
        c += r.squaredNorm();
    }
    return 0.5 * c;
}

WholeBodyProblem::Linearisation WholeBodyProblem::linearise(const RefinementState& s) const
{
    const BodyDimensions body = bodyOf(s.body);
    const BodyTable table(body);
    const int nb = bodyCount();
    const BodyJacobian bj = nb > 0 ? BodyJacobian(body_prior_.shape(), body) : BodyJacobian();
    Linearisation L;
    L.C = Eigen::MatrixXd::Zero(nb, nb);
    L.g_body = Eigen::VectorXd::Zero(nb);
    // The key-frames' rows and own terms are independent: made on OpenCV's threads, the body's shares summed in
    // key-frame order.
    const size_t K = keyframes_.size();
    L.B.resize(K);
    L.g.resize(K);
    L.E.resize(K);
    L.W.resize(K);
    // With the trunk's motion prior: each key-frame's trunk points and their derivatives, for the shared system.
    TrunkLinearisation trunk;
    if (!trunk_motion_.empty())
    {
        trunk.P.resize(K);
        trunk.D.resize(K);
        trunk.Db.resize(K);
    }
    std::vector<Eigen::MatrixXd> Jbd(K);
    std::vector<Eigen::VectorXd> rd(K);
    forEachKeyframe(K, [&](size_t k) {
        Eigen::VectorXd rows;
        Eigen::MatrixXd J, Jb;
        PosedBody posed;
        evaluate(s, k, table, body, nb > 0 ? &bj : nullptr, rows, &J, &Jb, posed);
        const int n = (int)J.cols();
        L.B[k] = Eigen::MatrixXd::Zero(n, n);
        L.g[k] = Eigen::VectorXd::Zero(n);
        keyframeNormalEquations(rows, J, Jb, L.B[k], L.g[k], L.E[k], Jbd[k], rd[k]);
        // The shared unknowns are the body and the first stride_ of the key-frame's own.
        const int own = n - stride_;
        L.W[k].resize(own, nb + stride_);
        L.W[k] << L.E[k].bottomRows(own), L.B[k].bottomLeftCorner(own, stride_);
        if (!trunk_motion_.empty())
        {
            trunk.P[k] = TrunkMotionTerm::pointsOf(posed);
            TrunkMotionTerm::jacobianOf(posed, stride_, trunk.D[k], trunk.Db[k]);
        }
    });
    for (size_t k = 0; k < K; ++k)
        bodyNormalEquations(Jbd[k], rd[k], L.C, L.g_body);
    Eigen::VectorXd r;
    if (nb > 0)
    {
        r.resize(body_prior_.rows());
        Eigen::MatrixXd Jp;
        body_prior_.evaluate(s.body, body, bj, r.data(), &Jp);
        L.C.noalias() += Jp.transpose() * Jp;
        L.g_body.noalias() += Jp.transpose() * r;
    }
    L.shared = sharedNormalEquations(s, L, trunk);
    return L;
}

ReducedSystem WholeBodyProblem::sharedNormalEquations(const RefinementState& s, const Linearisation& L,
                                                      const TrunkLinearisation& trunk) const
{
    const int m = stride_, nb = (int)L.C.rows(), K = (int)keyframes_.size();
    ReducedSystem S(nb, m, K);
    Eigen::VectorXd& g = S.gradient();
    S.body() = L.C;
    g.head(nb) = L.g_body;
    for (int k = 0; k < K; ++k)
    {
        S.keyframe(k) = L.B[k].topLeftCorner(m, m);
        S.bodyKeyframe(k) = L.E[k].topRows(m).transpose();
        g.segment(S.at(k), m) = L.g[k].head(m);
    }
    root_motion_.addNormalEquations(s, S);
    root_anchors_.addNormalEquations(s, S);
    if (!trunk_motion_.empty())
        trunk_motion_.addNormalEquations(trunk.P, trunk.D, trunk.Db, S);
    return S;
}

bool WholeBodyProblem::step(const RefinementState& s, const Linearisation& L, double lambda,
                            RefinementState& next) const
{
    const int m = stride_, nb = (int)L.C.rows(), K = (int)keyframes_.size();
    ReducedSystem S = L.shared;
    Eigen::VectorXd& g = S.gradient();
    S.damp(lambda);
    // Eliminate each key-frame's own unknowns (their coupling to the shared ones: L.W): each key-frame's block on
    // OpenCV's threads, subtracted in order.
    std::vector<Eigen::LLT<Eigen::MatrixXd> > B_inv(K);
    std::vector<Eigen::MatrixXd> WtBiW_of(K);
    std::vector<Eigen::VectorXd> WtBig_of(K);
    std::vector<uchar> factored(K, 0);
    forEachKeyframe((size_t)K, [&](size_t k) {
        const int n = (int)L.B[k].rows() - m;
        Eigen::MatrixXd B = L.B[k].bottomRightCorner(n, n);
        ReducedSystem::dampDiagonal(B, lambda);
        B_inv[k].compute(B);
        if (B_inv[k].info() != Eigen::Success)
            return;
        factored[k] = 1;
        const Eigen::MatrixXd BiW = B_inv[k].solve(L.W[k]);
        const Eigen::VectorXd Big = B_inv[k].solve(L.g[k].tail(n));
        WtBiW_of[k] = L.W[k].transpose() * BiW;
        WtBig_of[k] = L.W[k].transpose() * Big;
    });
    for (int k = 0; k < K; ++k)
    {
        if (!factored[k])
            return false;
        const Eigen::MatrixXd& WtBiW = WtBiW_of[k];
        const Eigen::VectorXd& WtBig = WtBig_of[k];
        S.body() -= WtBiW.topLeftCorner(nb, nb);
        S.bodyKeyframe(k) -= WtBiW.topRightCorner(nb, m);
        S.keyframe(k) -= WtBiW.bottomRightCorner(m, m);
        g.head(nb) -= WtBig.head(nb);
        g.segment(S.at(k), m) -= WtBig.tail(m);
    }
    Eigen::VectorXd delta_shared;
    if (!S.solve(delta_shared))
        return false;
    const Eigen::VectorXd delta_body = delta_shared.head(nb);
    next = s;
    if (nb > 0)
        next.body += delta_body;
    for (int k = 0; k < K; ++k)
    {
        const int n = (int)L.B[k].rows() - m, at = S.at(k);
        Eigen::VectorXd shared_k(nb + m);
        shared_k << delta_body, delta_shared.segment(at, m);
        const Eigen::VectorXd delta_own = B_inv[k].solve(-L.g[k].tail(n) - L.W[k] * shared_k);
        if (!delta_own.allFinite())
            return false;
        next.x[k].head(m) += delta_shared.segment(at, m);
        next.x[k].tail(n) += delta_own;
        // The root's rotation increment folded into its orientation: zero again at the next linearisation.
        next.world_R_pelvis[k] = expRotation(next.x[k].segment<3>(3)).toRotationMatrix() * s.world_R_pelvis[k];
        next.x[k].segment<3>(3).setZero();
    }
    if (options_.fit_body)
    {
        try
        {
            bodyOf(next.body);
        }
        catch (const cv::Exception&)
        {
            return false;  // a length that is not finite and > 0
        }
    }
    return true;
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
