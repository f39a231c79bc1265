// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "floor_feature_lm.hpp"

#include "floor_single_view.hpp"
#include "floor_single_view_lm.hpp"

#include <algorithm>

namespace cv {
namespace sportpose {
namespace detail {

namespace {

// Columns of view v's residuals by central differences over the parameters `columns` at p (restored after).
void viewColumns(const FeatureViewsCallback& cb, std::vector<double>& p, int v, const std::vector<int>& columns,
                 Eigen::MatrixXd& J)
{
    std::vector<double> r_plus, r_minus;
    for (size_t k = 0; k < columns.size(); ++k)
    {
        const int i = columns[k];
        const double x = p[i], h = cb.differenceStep(p.data(), i);
        p[i] = x + h;
        cb.viewResiduals(p.data(), v, r_plus);
        p[i] = x - h;
        cb.viewResiduals(p.data(), v, r_minus);
        p[i] = x;
        if (k == 0)
            J.resize((int)r_plus.size(), (int)columns.size());
        for (size_t row = 0; row < r_plus.size(); ++row)
            J((int)row, (int)k) = (r_plus[row] - r_minus[row]) / (2 * h);
    }
}

/* One view's own parameters (FeatureViewsCallback::ownParameters) with every other held, for runFixedSizeLM:
the inner problem of the variable projection below. `p` is the whole parameter vector, written in place. */
template <int N>
class OwnParametersProblem
{
public:
    static constexpr int kParams = N;
    using Vector = Eigen::Matrix<double, N, 1>;

    OwnParametersProblem(const FeatureViewsCallback& cb, std::vector<double>& p, int v, const std::vector<int>& own)
        : cb_(cb), p_(p), v_(v), own_(own)
    {
        CV_Assert((int)own.size() == N);
    }

    double cost(const Vector& x, double* max_abs_residual) const
    {
        set(x);
        cb_.viewResiduals(p_.data(), v_, r_);
        double c = 0, m = 0;
        for (double e : r_)
        {
            c += e * e;
            m = std::max(m, std::abs(e));
        }
        if (max_abs_residual)
            *max_abs_residual = m;
        return c;
    }

    void normalEquations(const Vector& x, NormalEquations<N>& ne) const
    {
        ne.cost = cost(x, &ne.max_abs_residual);
        const Eigen::Map<const Eigen::VectorXd> r(r_.data(), (Eigen::Index)r_.size());
        viewColumns(cb_, p_, v_, own_, J_);
        ne.JtJ = J_.transpose() * J_;
        ne.Jtr = J_.transpose() * r;
    }

    Vector get() const
    {
        Vector x;
        for (int k = 0; k < N; ++k)
            x(k) = p_[own_[k]];
        return x;
    }

    void set(const Vector& x) const
    {
        for (int k = 0; k < N; ++k)
            p_[own_[k]] = x(k);
    }

private:
    const FeatureViewsCallback& cb_;
    std::vector<double>& p_;
    int v_;
    const std::vector<int>& own_;
    mutable std::vector<double> r_;
    mutable Eigen::MatrixXd J_;
};

/* The joint problem by variable projection (Kaufman): cv::LMSolver moves the parameters the views share (the
centre of "ptz", the focal unless per view, the principal point); at each trial every view's own parameters are
refined alone (N of them, warm-started), and the Jacobian is the shared columns with each view's own directions
projected out, J_s - J_o (J_o'J_o)^-1 J_o' J_s. The minimum is the joint one and the cost linear in the views,
where the joint LM's dense normal equations of 3 n + 6 unknowns cost n^3 (0.6 s for 50 views). */
template <int N>
class SharedParametersCallback CV_FINAL : public LMSolver::Callback
{
public:
    SharedParametersCallback(const FeatureViewsCallback& cb, const std::vector<double>& start, int max_iterations)
        : cb_(cb), p_(start), max_iterations_(max_iterations)
    {
        std::vector<bool> owned(start.size(), false);
        for (int v = 0; v < cb.viewCount(); ++v)
        {
            own_.push_back(cb.ownParameters(v));
            for (int i : own_.back())
                owned[i] = true;
        }
        for (int i = 0; i < (int)start.size(); ++i)
            if (!owned[i])
                shared_.push_back(i);
    }

    const std::vector<int>& shared() const { return shared_; }
    //! The whole parameter vector at the last shared parameters computed.
    const std::vector<double>& parameters() const { return p_; }

    bool compute(InputArray param_in, OutputArray err_out, OutputArray J_out) const CV_OVERRIDE
    {
        const Mat s = param_in.getMat();
        CV_Assert(s.type() == CV_64F && (int)s.total() == (int)shared_.size());
        for (size_t k = 0; k < shared_.size(); ++k)
            p_[shared_[k]] = s.at<double>((int)k);
        err_out.create(cb_.residualCount(), 1, CV_64F);
        Mat err = err_out.getMat();
        Mat J;
        if (J_out.needed())
        {
            J_out.create(cb_.residualCount(), (int)shared_.size(), CV_64F);
            J = J_out.getMat();
            J.setTo(0);
        }
        std::vector<double> r;
        Eigen::MatrixXd J_own, J_shared;
        for (int v = 0; v < cb_.viewCount(); ++v)
        {
            const OwnParametersProblem<N> inner(cb_, p_, v, own_[v]);
            const typename OwnParametersProblem<N>::Vector warm = inner.get();
            typename OwnParametersProblem<N>::Vector x = warm;
            NormalEquations<N> at_x;
            runFixedSizeLM(inner, x, max_iterations_, 1e-12, at_x);
            // A trial far off may throw the view away: keep warm starts finite.
            inner.set(x.allFinite() ? x : warm);
            cb_.viewResiduals(p_.data(), v, r);
            const int row0 = cb_.residualOffset(v);
            for (size_t i = 0; i < r.size(); ++i)
                err.at<double>(row0 + (int)i) = r[i];
            if (J.empty())
                continue;
            viewColumns(cb_, p_, v, own_[v], J_own);
            viewColumns(cb_, p_, v, shared_, J_shared);
            const Eigen::Matrix<double, N, N> JtJ = J_own.transpose() * J_own;
            const Eigen::MatrixXd Jts = J_own.transpose() * J_shared;
            Eigen::MatrixXd coef(N, J_shared.cols());
            for (int c = 0; c < J_shared.cols(); ++c)
                coef.col(c) = solveSymmetric<N>(JtJ, Jts.col(c));
            const Eigen::MatrixXd reduced = J_shared - J_own * coef;
            for (int i = 0; i < reduced.rows(); ++i)
                for (int c = 0; c < reduced.cols(); ++c)
                    J.at<double>(row0 + i, c) = reduced(i, c);
        }
        if (cb_.estimatesPrincipalPoint())
        {
            // The prior rows, as FeatureViewsCallback has them: they see the shared principal point alone.
            const int row = cb_.residualCount() - 2, column = cb_.principalPointIndex();
            for (int k = 0; k < 2; ++k)
            {
                err.at<double>(row + k) = cb_.noisePx() * p_[column + k];
                if (!J.empty())
                {
                    const int c = (int)(std::find(shared_.begin(), shared_.end(), column + k) - shared_.begin());
                    J.at<double>(row + k, c) = cb_.noisePx();
                }
            }
        }
        return true;
    }

private:
    const FeatureViewsCallback& cb_;
    mutable std::vector<double> p_;
    int max_iterations_;
    std::vector<std::vector<int>> own_;
    std::vector<int> shared_;
};

// The joint LM by variable projection, N own parameters per view; returns cv::LMSolver::run's count for the
// shared parameters, `param` (the whole vector) in place.
template <int N>
int runProjected(const Ptr<FeatureViewsCallback>& cb, Mat& param, int max_iterations)
{
    const std::vector<double> start(param.ptr<double>(), param.ptr<double>() + param.total());
    const Ptr<SharedParametersCallback<N>> outer = makePtr<SharedParametersCallback<N>>(*cb, start, max_iterations);
    Mat s((int)outer->shared().size(), 1, CV_64F);
    for (size_t k = 0; k < outer->shared().size(); ++k)
        s.at<double>((int)k) = start[outer->shared()[k]];
    const int it = LMSolver::create(outer, max_iterations, kFloorStepTolerance)->run(s);
    // The views' own parameters at the shared ones the LM settled on (its last call may have been a rejected
    // trial).
    Mat err;
    outer->compute(s, err, noArray());
    std::copy(outer->parameters().begin(), outer->parameters().end(), param.ptr<double>());
    return it;
}

/* One view's N parameters (and the principal point's prior rows) as FeatureViewsCallback gives them, for
runFixedSizeLM: the same residuals and Jacobian as cv::LMSolver would see, its rules, fixed-size damped solves. */
template <int N>
class SingleViewProblem
{
public:
    static constexpr int kParams = N;
    using Vector = Eigen::Matrix<double, N, 1>;

    explicit SingleViewProblem(const FeatureViewsCallback& cb) : cb_(cb) { CV_Assert(cb.paramCount() == N); }

    double cost(const Vector& x, double* max_abs_residual) const
    {
        cb_.compute(asMat(x), err_, noArray());
        return sum(err_, max_abs_residual);
    }

    void normalEquations(const Vector& x, NormalEquations<N>& ne) const
    {
        cb_.compute(asMat(x), err_, J_);
        ne.cost = sum(err_, &ne.max_abs_residual);
        const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, N, Eigen::RowMajor>> J(J_.ptr<double>(), J_.rows,
                                                                                            N);
        const Eigen::Map<const Eigen::VectorXd> e(err_.ptr<double>(), err_.rows);
        ne.JtJ = J.transpose() * J;
        ne.Jtr = J.transpose() * e;
    }

private:
    static Mat asMat(const Vector& x)
    {
        Mat p(N, 1, CV_64F);
        for (int k = 0; k < N; ++k)
            p.at<double>(k) = x(k);
        return p;
    }

    static double sum(const Mat& err, double* max_abs_residual)
    {
        double c = 0, m = 0;
        for (int i = 0; i < err.rows; ++i)
        {
            const double e = err.at<double>(i);
            c += e * e;
            m = std::max(m, std::abs(e));
        }
        if (max_abs_residual)
            *max_abs_residual = m;
        return c;
    }

    const FeatureViewsCallback& cb_;
    mutable Mat err_, J_;
};

// One view by the fixed-size LM; returns what cv::LMSolver::run would (iterations, or -max_iterations when it
// stopped on the cap), `param` in place.
template <int N>
int runSingleView(const Ptr<FeatureViewsCallback>& cb, Mat& param, int max_iterations)
{
    const SingleViewProblem<N> problem(*cb);
    Eigen::Matrix<double, N, 1> x;
    for (int k = 0; k < N; ++k)
        x(k) = param.at<double>(k);
    NormalEquations<N> at_x;
    const LMOutcome outcome = runFixedSizeLM(problem, x, max_iterations, kFloorStepTolerance, at_x);
    for (int k = 0; k < N; ++k)
        param.at<double>(k) = x(k);
    return outcome.converged ? outcome.iterations : -max_iterations;
}

}  // namespace

int runFeatureViewsLM(const Ptr<FeatureViewsCallback>& cb, Mat& param, int max_iterations)
{
    if (cb->viewCount() == 1)
        switch (cb->paramCount())
        {
        case 6: return runSingleView<6>(cb, param, max_iterations);  // focal given
        case 7: return runSingleView<7>(cb, param, max_iterations);
        case 8: return runSingleView<8>(cb, param, max_iterations);  // focal given, principal point estimated
        case 9: return runSingleView<9>(cb, param, max_iterations);
        default: break;
        }
    switch (cb->viewCount() > 1 ? (int)cb->ownParameters(0).size() : 0)
    {
    case 3: return runProjected<3>(cb, param, max_iterations);  // "ptz": a rotation each
    case 4: return runProjected<4>(cb, param, max_iterations);  // "ptz", a zoom: and a focal each
    case 6: return runProjected<6>(cb, param, max_iterations);  // "free": a centre and a rotation each
    case 7: return runProjected<7>(cb, param, max_iterations);  // "free", a zoom
    default: return LMSolver::create(cb, max_iterations, kFloorStepTolerance)->run(param);
    }
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
