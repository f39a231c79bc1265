// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "floor_feature_calibration.hpp"

#include "floor_extrinsics.hpp"
#include "floor_feature_homography.hpp"
#include "floor_homography.hpp"
#include "floor_single_view.hpp"
#include "floor_single_view_lm.hpp"

#include <Eigen/Dense>

namespace cv {
namespace sportpose {
namespace detail {

namespace {

// The camera of a view as the LM moves it: focal (pixels), rotation camera_R_world (Rodrigues) and centre (world).
struct ViewCamera
{
    double focal = 0;
    Vec3d rvec, centre;
};

PinholeCamera pinhole(const ViewCamera& v, const Point2d& pp)
{
    PinholeCamera c;
    c.fx = c.fy = v.focal;
    c.cx = pp.x;
    c.cy = pp.y;
    c.rvec = v.rvec;
    Matx33d R;
    Rodrigues(v.rvec, R);
    c.tvec = -(R * v.centre);
    return c;
}

ViewCamera viewCamera(const PinholeCamera& c)
{
    ViewCamera v;
    v.focal = c.fx;
    v.rvec = c.rvec;
    v.centre = c.position();
    return v;
}

// cameraFloorHomography(pinhole(v, pp), floor_y_sign) with the rotation built once and in closed form: two
// cv::Rodrigues calls through InputArray cost more than the residuals themselves.
void residuals(const FloorFeatures& f, int floor_y_sign, const ViewCamera& v, const Point2d& pp,
               std::vector<double>& out)
{
    const Eigen::Matrix3d R = rotationFromRvec(Eigen::Vector3d(v.rvec[0], v.rvec[1], v.rvec[2]));
    const Eigen::Vector3d t = -(R * Eigen::Vector3d(v.centre[0], v.centre[1], v.centre[2]));
    const Matx33d Rt(R(0, 0), floor_y_sign * R(0, 1), t(0), R(1, 0), floor_y_sign * R(1, 1), t(1), R(2, 0),
                     floor_y_sign * R(2, 1), t(2));
    const Matx33d K(v.focal, 0, pp.x, 0, v.focal, pp.y, 0, 0, 1);
    out.clear();
    homographyResiduals(f, K * Rt, out);
}

/* The joint problem. Parameters: [focal factors | centres (3 each) | rotations (3 each) | principal point (2)]; a
focal is focal_unit * factor and the principal point's offset from its prior's centre is in units of the prior's
standard deviation, so that every parameter is of order one. Which block a view uses depends on the model: one
centre for PTZ and STATIC, one rotation for STATIC, one focal unless per-view (none when fixed); the principal point,
when estimated, is one for all views (one lens), and two residuals after the views' hold it to its prior. Each
view's Jacobian block is taken by central differences over its camera numbers: the residuals of lines and circles
have no short closed-form derivative, and a view's block costs 14-18 evaluations of a few dozen residuals. */
class FeatureViewsCallback CV_FINAL : public LMSolver::Callback
{
public:
    /* pp_sigma_px: the principal point's prior standard deviation about `pp`, pixels (0: held at `pp`);
    noise_px: the marks' noise, which weighs the prior against them. */
    FeatureViewsCallback(const std::vector<FloorFeatures>& views, const std::vector<int>& signs, const Point2d& pp,
                         int model, int focal_mode, double focal_unit, double pp_sigma_px, double noise_px)
        : views_(views), signs_(signs), pp_(pp), model_(model), focal_mode_(focal_mode), focal_unit_(focal_unit),
          pp_sigma_px_(pp_sigma_px), noise_px_(noise_px)
    {
        const int n = (int)views.size();
        n_focals_ = focal_mode == kFixed ? 0 : (focal_mode == kShared ? 1 : n);
        n_centres_ = model == CAMERA_MODEL_FREE ? n : 1;
        n_rotations_ = model == CAMERA_MODEL_STATIC ? 1 : n;
        for (const FloorFeatures& v : views)
        {
            offsets_.push_back(n_residuals_);
            n_residuals_ += featureResidualCount(v);
        }
        if (estimatesPrincipalPoint())
            n_residuals_ += 2;
    }

    enum FocalMode
    {
        kFixed,
        kShared,
        kPerView
    };

    bool estimatesPrincipalPoint() const { return pp_sigma_px_ > 0; }
    int paramCount() const { return principalPointIndex() + (estimatesPrincipalPoint() ? 2 : 0); }
    int principalPointIndex() const { return n_focals_ + 3 * (n_centres_ + n_rotations_); }
    int residualCount() const { return n_residuals_; }
    int focalIndex(int v) const { return n_focals_ == 0 ? -1 : (n_focals_ == 1 ? 0 : v); }
    int centreIndex(int v) const { return n_focals_ + 3 * (n_centres_ == 1 ? 0 : v); }
    int rotationIndex(int v) const { return n_focals_ + 3 * n_centres_ + 3 * (n_rotations_ == 1 ? 0 : v); }
    int residualOffset(int v) const { return offsets_[v]; }

    /* The parameters view v alone moves, in this layout's order: its own focal, centre and rotation, where the
    model gives it one of its own. */
    std::vector<int> ownParameters(int v) const
    {
        const int n = (int)views_.size();
        std::vector<int> own;
        if (n > 1 && n_focals_ == n)
            own.push_back(focalIndex(v));
        for (int k = 0; n > 1 && n_centres_ == n && k < 3; ++k)
            own.push_back(centreIndex(v) + k);
        for (int k = 0; n > 1 && n_rotations_ == n && k < 3; ++k)
            own.push_back(rotationIndex(v) + k);
        return own;
    }

    //! View v's residuals at the parameters p (its rows of compute()).
    void viewResiduals(const double* p, int v, std::vector<double>& r) const
    {
        residuals(views_[v], signs_[v], camera(p, v), principalPoint(p), r);
    }

    //! The central-difference step of parameter i at p, as compute() takes it.
    double differenceStep(const double* p, int i) const
    {
        if (i < n_focals_)
            return 1e-6 * p[i];  // 1e-6 of the focal
        if (i < n_focals_ + 3 * n_centres_)
        {
            const int c = n_focals_ + 3 * ((i - n_focals_) / 3);
            return 1e-6 * std::max(1.0, std::sqrt(p[c] * p[c] + p[c + 1] * p[c + 1] + p[c + 2] * p[c + 2]));
        }
        if (i < principalPointIndex())
            return 1e-7;
        return 1e-3 / pp_sigma_px_;  // 1e-3 pixels
    }

    int viewCount() const { return (int)views_.size(); }
    double noisePx() const { return noise_px_; }

    Point2d principalPoint(const double* p) const
    {
        if (!estimatesPrincipalPoint())
            return pp_;
        const int i = principalPointIndex();
        return pp_ + pp_sigma_px_ * Point2d(p[i], p[i + 1]);
    }

    void storePrincipalPoint(const Point2d& pp, double* p) const
    {
        if (!estimatesPrincipalPoint())
            return;
        const int i = principalPointIndex();
        p[i] = (pp.x - pp_.x) / pp_sigma_px_;
        p[i + 1] = (pp.y - pp_.y) / pp_sigma_px_;
    }

    ViewCamera camera(const double* p, int v) const
    {
        ViewCamera c;
        const int fi = focalIndex(v);
        c.focal = fi >= 0 ? p[fi] * focal_unit_ : focal_unit_;
        const int ci = centreIndex(v), ri = rotationIndex(v);
        c.centre = Vec3d(p[ci], p[ci + 1], p[ci + 2]);
        c.rvec = Vec3d(p[ri], p[ri + 1], p[ri + 2]);
        return c;
    }

    void store(const ViewCamera& c, int v, double* p) const
    {
        const int fi = focalIndex(v);
        if (fi >= 0)
            p[fi] = c.focal / focal_unit_;
        const int ci = centreIndex(v), ri = rotationIndex(v);
        for (int k = 0; k < 3; ++k)
        {
            p[ci + k] = c.centre[k];
            p[ri + k] = c.rvec[k];
        }
    }

    bool compute(InputArray param_in, OutputArray err_out, OutputArray J_out) const CV_OVERRIDE
    {
        const Mat param = param_in.getMat();
        CV_Assert(param.type() == CV_64F && (int)param.total() == paramCount());
        const double* p = param.ptr<double>();
        err_out.create(n_residuals_, 1, CV_64F);
        Mat err = err_out.getMat();
        Mat J;
        if (J_out.needed())
        {
            J_out.create(n_residuals_, paramCount(), CV_64F);
            J = J_out.getMat();
            J.setTo(0);
        }
        std::vector<double> r, r_plus, r_minus;
        const Point2d pp = principalPoint(p);
        if (estimatesPrincipalPoint())
        {
            // The prior, in the marks' units: an offset of one standard deviation costs as much as a mark one
            // noise off.
            const int row = n_residuals_ - 2, column = principalPointIndex();
            for (int k = 0; k < 2; ++k)
            {
                err.at<double>(row + k) = noise_px_ * p[column + k];
                if (!J.empty())
                    J.at<double>(row + k, column + k) = noise_px_;
            }
        }
        for (int v = 0; v < (int)views_.size(); ++v)
        {
            const ViewCamera c = camera(p, v);
            residuals(views_[v], signs_[v], c, pp, r);
            const int row0 = offsets_[v];
            for (size_t i = 0; i < r.size(); ++i)
                err.at<double>(row0 + (int)i) = r[i];
            if (J.empty())
                continue;
            // Local numbers: 0 focal (pixels), 1-3 centre, 4-6 rvec; their global columns and d(global)/d(local).
            const int fi = focalIndex(v), ci = centreIndex(v), ri = rotationIndex(v);
            for (int k = 0; k < 7; ++k)
            {
                if (k == 0 && fi < 0)
                    continue;
                ViewCamera plus = c, minus = c;
                double h;
                int column;
                double scale = 1;
                if (k == 0)
                {
                    h = 1e-6 * c.focal;
                    plus.focal += h;
                    minus.focal -= h;
                    column = fi;
                    scale = focal_unit_;  // d focal / d factor
                }
                else if (k <= 3)
                {
                    h = 1e-6 * std::max(1.0, norm(c.centre));
                    plus.centre[k - 1] += h;
                    minus.centre[k - 1] -= h;
                    column = ci + k - 1;
                }
                else
                {
                    h = 1e-7;
                    plus.rvec[k - 4] += h;
                    minus.rvec[k - 4] -= h;
                    column = ri + k - 4;
                }
                residuals(views_[v], signs_[v], plus, pp, r_plus);
                residuals(views_[v], signs_[v], minus, pp, r_minus);
                for (size_t i = 0; i < r.size(); ++i)
                    J.at<double>(row0 + (int)i, column) += scale * (r_plus[i] - r_minus[i]) / (2 * h);
            }
            if (!estimatesPrincipalPoint())
                continue;
            for (int k = 0; k < 2; ++k)
            {
                const double h = 1e-3;  // pixels
                const Point2d step(k == 0 ? h : 0.0, k == 1 ? h : 0.0);
                residuals(views_[v], signs_[v], c, pp + step, r_plus);
                residuals(views_[v], signs_[v], c, pp - step, r_minus);
                for (size_t i = 0; i < r.size(); ++i)
                    J.at<double>(row0 + (int)i, principalPointIndex() + k) +=
                        pp_sigma_px_ * (r_plus[i] - r_minus[i]) / (2 * h);
            }
        }
        return true;
    }

private:
    const std::vector<FloorFeatures>& views_;
    std::vector<int> signs_;
    Point2d pp_;
    int model_;
    int focal_mode_;
    double focal_unit_;
    double pp_sigma_px_, noise_px_;
    int n_focals_ = 0, n_centres_ = 0, n_rotations_ = 0, n_residuals_ = 0;
    std::vector<int> offsets_;
};

// sigma * sqrt([(J'J)^-1]_ii) for the requested columns; infinite where J'J is singular.
std::vector<double> parameterStd(const Mat& J, const std::vector<int>& columns, double sigma)
{
    CV_Assert(J.type() == CV_64F && J.isContinuous());
    const int n = J.cols;
    const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> J_map(
        J.ptr<double>(), J.rows, n);
    Eigen::MatrixXd JtJ(n, n);
    JtJ.setZero();
    JtJ.selfadjointView<Eigen::Lower>().rankUpdate(J_map.transpose());
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(JtJ.selfadjointView<Eigen::Lower>());
    std::vector<double> out;
    for (int c : columns)
    {
        double var = std::numeric_limits<double>::infinity();
        if (ldlt.info() == Eigen::Success && ldlt.isPositive())
        {
            Eigen::VectorXd e = Eigen::VectorXd::Zero(n);
            e(c) = 1;
            const double v = ldlt.solve(e)(c);
            if (v > 0 && std::isfinite(v))
                var = v;
        }
        out.push_back(sigma * std::sqrt(var));
    }
    return out;
}

// The element at size / 2 of @p v sorted (the median of an odd count, the upper one of an even count).
double upperMedian(std::vector<double> v)
{
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
}

double rms(const std::vector<double>& r, int marks)
{
    double s = 0;
    for (double x : r)
        s += x * x;
    return std::sqrt(s / std::max(marks, 1));
}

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

// The LM of refineFeatureViews: one view by the fixed-size LM; several by variable projection where the views' own
// parameters are a block of a size it has; else cv::LMSolver on the whole problem at once.
int runJointLM(const Ptr<FeatureViewsCallback>& cb, Mat& param, int max_iterations)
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

}  // namespace

std::vector<FloorCalibration> refineFeatureViews(const std::vector<FloorFeatures>& views,
                                                 const std::vector<FloorCalibration>& starts, int model,
                                                 const FloorCalibrator::Params& params, const Point2d& pp,
                                                 const char* what)
{
    CV_Assert(!views.empty() && views.size() == starts.size());
    CV_Assert(model == CAMERA_MODEL_FREE || model == CAMERA_MODEL_PTZ || model == CAMERA_MODEL_STATIC);
    const int n = (int)views.size();
    const bool fixed = params.focal > 0;
    const int focal_mode = fixed ? FeatureViewsCallback::kFixed
                                 : (params.per_view_focal && model != CAMERA_MODEL_STATIC && n > 1
                                        ? FeatureViewsCallback::kPerView
                                        : FeatureViewsCallback::kShared);
    std::vector<int> signs;
    std::vector<double> log_focals;
    for (const FloorCalibration& s : starts)
    {
        signs.push_back(s.floor_y_sign);
        log_focals.push_back(std::log(s.camera.fx));
    }
    const double focal_unit = fixed ? params.focal : std::exp(upperMedian(log_focals));
    const double pp_sigma_px = params.principal_point_sigma * params.image_size.width;
    const Ptr<FeatureViewsCallback> cb = makePtr<FeatureViewsCallback>(views, signs, pp, model, focal_mode, focal_unit,
                                                                       pp_sigma_px, params.point_noise_px);

    // The start: each view's own camera; a shared block (centre, principal point) takes the views' median
    // (rotations: the first view's).
    Mat param(cb->paramCount(), 1, CV_64F, Scalar(0));
    double* p = param.ptr<double>();
    std::vector<std::vector<double>> centres(3);
    std::vector<double> pp_x, pp_y;
    for (int v = n - 1; v >= 0; --v)
    {
        ViewCamera c = viewCamera(starts[v].camera);
        if (focal_mode == FeatureViewsCallback::kShared)
            c.focal = focal_unit;
        cb->store(c, v, p);
        for (int k = 0; k < 3; ++k)
            centres[k].push_back(c.centre[k]);
        pp_x.push_back(starts[v].camera.cx);
        pp_y.push_back(starts[v].camera.cy);
    }
    if (model != CAMERA_MODEL_FREE)
        for (int k = 0; k < 3; ++k)
            p[cb->centreIndex(0) + k] = upperMedian(centres[k]);
    cb->storePrincipalPoint(Point2d(upperMedian(pp_x), upperMedian(pp_y)), p);

    const int it = runJointLM(cb, param, params.max_iterations);
    if (!checkRange(param))
        CV_Error_(ERROR_UNSOLVABLE_GEOMETRY, ("%s: the camera refinement diverged", what));
    Mat err, J;
    cb->compute(param, err, J);

    std::vector<int> focal_columns;
    for (int v = 0; v < n; ++v)
        if (cb->focalIndex(v) >= 0)
            focal_columns.push_back(cb->focalIndex(v));
    std::vector<double> focal_std(n, std::numeric_limits<double>::quiet_NaN());
    if (!focal_columns.empty())
    {
        const std::vector<double> s = parameterStd(J, focal_columns, params.point_noise_px);
        for (int v = 0; v < n; ++v)
            focal_std[v] = s[v < (int)s.size() ? v : 0] * focal_unit;
    }

    std::vector<FloorCalibration> out(n);
    for (int v = 0; v < n; ++v)
    {
        const ViewCamera c = cb->camera(p, v);
        const std::string view = n > 1 ? format("%s, view %d", what, v) : std::string(what);
        if (!(c.focal > 0))
            CV_Error_(ERROR_UNSOLVABLE_GEOMETRY,
                      ("%s: the refined focal length is not positive: the focal cannot be observed; give it",
                       view.c_str()));
        FloorCalibration& r = out[v];
        r.camera = pinhole(c, cb->principalPoint(p));
        r.floor_y_sign = signs[v];
        const int row0 = cb->residualOffset(v), rows = featureResidualCount(views[v]);
        r.rms_px = rms(std::vector<double>(err.ptr<double>(row0), err.ptr<double>(row0) + rows), views[v].markCount());
        r.focal_std_px = focal_std[v];
        r.iterations = std::abs(it);
        r.converged = it > 0;
        if (!fixed && !(r.focal_std_px <= params.max_relative_focal_std * c.focal))
            CV_Error_(ERROR_UNSOLVABLE_GEOMETRY,
                      ("%s: the focal length is not observable from these features (%.0f px +- %.0f px at %g px "
                       "point noise); give the focal", view.c_str(), c.focal, r.focal_std_px, params.point_noise_px));
        if (!featuresInFront(views[v], r.camera, r.floor_y_sign))
            CV_Error_(ERROR_UNSOLVABLE_GEOMETRY,
                      ("%s: after refinement a marked point lies behind the camera or above the horizon",
                       view.c_str()));
    }
    return out;
}

std::vector<FloorCalibration> calibrateFeatureViewsFrom(const std::vector<FloorFeatures>& views,
                                                        std::vector<FloorCalibration> alone,
                                                        const std::vector<bool>& observed, int model,
                                                        const FloorCalibrator::Params& params, const Point2d& pp)
{
    CV_Assert(!views.empty() && alone.size() == views.size() && observed.size() == views.size());
    const int n = (int)views.size();
    std::vector<double> focals;
    for (int v = 0; v < n; ++v)
        if (observed[v])
            focals.push_back(alone[v].camera.fx);
    if (focals.empty())
        CV_Error(ERROR_UNSOLVABLE_GEOMETRY, "views: the focal length is observable in none of the views; give it");
    std::sort(focals.begin(), focals.end());
    for (int v = 0; v < n; ++v)
        if (!observed[v])
            alone[v] = calibrateFeatureView(views[v], params, pp, format("view %d", v).c_str(),
                                            focals[focals.size() / 2]);
    for (int v = 1; v < n; ++v)
        if (alone[v].floor_y_sign != alone[0].floor_y_sign)
            CV_Error_(Error::StsBadArg, ("view %d: the floor is seen from the other side than in view 0 (its floor "
                                         "coordinates turn the other way round)", v));
    if (n == 1 && observed[0])
        return alone;
    return refineFeatureViews(views, alone, model, params, pp, "views");
}

FloorCalibration calibrateFeatureView(const FloorFeatures& features, const FloorCalibrator::Params& params,
                                      const Point2d& pp, const char* what, double focal_hint)
{
    checkFloorFeatures(features, what);
    const Matx33d image_H_floor = featureHomography(features, what, params.floor_y_sign);
    // The floor point of the first mark, which must be in front: it fixes the homography's sign.
    const Point2d first_image = !features.points.empty()
                                    ? features.points[0].image
                                    : (!features.lines.empty() ? features.lines[0].image[0] : features.circles[0].image[0]);
    const Vec3d q = image_H_floor.inv() * Vec3d(first_image.x, first_image.y, 1.0);
    const Point2d first_floor(q[0] / q[2], q[1] / q[2]);

    const bool fixed = params.focal > 0;
    const double pixel_scale = std::max(params.image_size.width, params.image_size.height);
    std::vector<double> focals;
    if (fixed)
        focals.push_back(params.focal);
    else if (focal_hint > 0)
        focals.push_back(focal_hint);
    else
    {
        const double f = closedFormFocal(image_H_floor, pp, pixel_scale);
        if (f > 0)
            focals.push_back(f);
        // The closed form can fail, or mislead, on the noise of a few marks where the refinement still observes
        // the focal: starts over the range of broadcast lenses too, the cheapest end wins.
        for (double k : {0.7, 1.4, 2.8, 5.6})
            focals.push_back(k * pixel_scale);
    }

    FloorCalibration best;
    double best_cost = std::numeric_limits<double>::infinity();
    std::string failure;
    int failure_code = ERROR_UNSOLVABLE_GEOMETRY;
    for (double f0 : focals)
    {
        FloorCalibration start;
        const Matx33d K(f0, 0, pp.x, 0, f0, pp.y, 0, 0, 1);
        start.floor_y_sign = extrinsicsFromHomography(image_H_floor, K, first_floor, start.camera.rvec,
                                                      start.camera.tvec);
        start.camera.fx = start.camera.fy = f0;
        start.camera.cx = pp.x;
        start.camera.cy = pp.y;
        FloorCalibrator::Params p = params;
        if (!fixed && focal_hint > 0)
            p.focal = focal_hint;  // placed at the hint; the joint refinement frees it
        try
        {
            const FloorCalibration c = refineFeatureViews({features}, {start}, CAMERA_MODEL_FREE, p, pp, what)[0];
            const double cost = c.rms_px;
            if (cost < best_cost)
            {
                best_cost = cost;
                best = c;
            }
        }
        catch (const cv::Exception& e)
        {
            failure = e.err;
            failure_code = e.code;
        }
    }
    if (!std::isfinite(best_cost))
        CV_Error(failure_code, failure);
    return best;
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
