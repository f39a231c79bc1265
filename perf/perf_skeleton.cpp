// This file is part of sportpose. ConstrainedIKSkeleton against a numerical full-body IK with NLopt (SLSQP) on the
// same model, the same targets and the same joint limits, both warm-started along a smooth trajectory.
#include <benchmark/benchmark.h>

#include <opencv2/sportpose/skeleton.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlopt.hpp>

#include <array>
#include <cmath>
#include <random>

using namespace cv;
using namespace cv::sportpose;

namespace {

const int kEndEffectors[] = {FEATURE_L_ANKLE, FEATURE_R_ANKLE, FEATURE_L_WRIST, FEATURE_R_WRIST};

// ------------------------------------------------------------------------------------- the shared trajectory

struct Trajectory
{
    BodyDimensions body;
    JointLimits limits;
    std::vector<BodyPose> poses;
    std::vector<std::vector<Vec3d>> features;
};

Vec4d randomFeasibleRotation(const JointLimit& l, std::mt19937& rng, double fraction)
{
    std::uniform_real_distribution<double> u(0.0, 1.0);
    if (l.type == JointLimit::HINGE)
        return l.compose(Vec3d(0, 0, l.twist[0] + 0.05 + fraction * (l.twist[1] - l.twist[0] - 0.05) * u(rng)));
    const double phi = 2 * CV_PI * u(rng), r = fraction * std::sqrt(u(rng));
    const double c = std::cos(phi), s = std::sin(phi);
    const double a1 = c >= 0 ? l.swing1[1] : -l.swing1[0], a2 = s >= 0 ? l.swing2[1] : -l.swing2[0];
    const double mid = 0.5 * (l.twist[0] + l.twist[1]), half = 0.5 * (l.twist[1] - l.twist[0]);
    return l.compose(Vec3d(r * a1 * c, r * a2 * s, mid + fraction * half * (2 * u(rng) - 1)));
}

// Key poses every 25 frames, smoothstep interpolation of every joint's swing-twist coordinates in between: a
// smooth path of feasible poses (the coordinates' feasible sets are star-shaped around the rest).
const Trajectory& trajectory()
{
    static const Trajectory t = [] {
        Trajectory tr;
        tr.body = BodyDimensions(1.80);
        std::mt19937 rng(2024);
        std::uniform_real_distribution<double> u(-1.0, 1.0);
        const int keys = 9, step = 25;
        std::vector<BodyPose> key(keys);
        for (int k = 0; k < keys; ++k)
        {
            for (int j = 1; j < JOINT_COUNT; ++j)
                key[k].setRotation(j, randomFeasibleRotation(tr.limits.joints[j], rng, 0.6));
            key[k].setRootOrientation(Vec4d(std::cos(0.5 * 0.4 * k), 0, 0, std::sin(0.5 * 0.4 * k)));
            key[k].root_position = Vec3d(0.3 * k, 0.1 * u(rng), 0.95 + 0.05 * u(rng));
        }
        for (int k = 0; k + 1 < keys; ++k)
            for (int i = 0; i < step; ++i)
            {
                const double a = i / double(step), w = a * a * (3 - 2 * a);
                BodyPose p;
                p.root_position = (1 - w) * key[k].root_position + w * key[k + 1].root_position;
                for (int j = 0; j < JOINT_COUNT; ++j)
                {
                    if (j == JOINT_PELVIS)
                    {
                        const double yaw = 0.4 * (k + w);
                        p.setRootOrientation(Vec4d(std::cos(0.5 * yaw), 0, 0, std::sin(0.5 * yaw)));
                        continue;
                    }
                    const JointLimit& l = tr.limits.joints[j];
                    p.setRotation(j, l.compose((1 - w) * l.decompose(key[k].rotation(j)) +
                                               w * l.decompose(key[k + 1].rotation(j))));
                }
                double low = 1e9;
                for (const Vec3d& q : forwardKinematics(tr.body, p).floor_points)
                    low = std::min(low, q[2]);
                p.root_position[2] += std::max(0.0, 0.005 - low);
                tr.poses.push_back(p);
                tr.features.push_back(posingFeatures(tr.body, p));
            }
        return tr;
    }();
    return t;
}

double endEffectorError(const std::vector<Vec3d>& solved, const std::vector<Vec3d>& target)
{
    double e = 0;
    for (int f : kEndEffectors)
        e = std::max(e, norm(solved[f] - target[f]));
    return e;
}

// ------------------------------------------------------------------------------------------------------- ours

// Solves the trajectory's frames in turn, each warm-started from the last (from the first pose at each wrap);
// reports the worst end-effector error against the noise-free features.
void solveAlongTrajectory(benchmark::State& state, const ConstrainedIKSkeleton& ik,
                          const std::vector<std::vector<Vec3d>>& targets)
{
    const Trajectory& tr = trajectory();
    BodyPose warm = tr.poses[0];
    double error_m = 0;
    size_t i = 0;
    for (auto _ : state)
    {
        const size_t k = i++ % tr.poses.size();
        if (k == 0)
            warm = tr.poses[0];
        warm = ik.solve(targets[k], noArray(), warm);
        state.PauseTiming();
        error_m = std::max(error_m, endEffectorError(posingFeatures(tr.body, warm), tr.features[k]));
        state.ResumeTiming();
    }
    state.counters["error_m"] = error_m;
}

void BM_ConstrainedIK_FullBody(benchmark::State& state)
{
    const Trajectory& tr = trajectory();
    solveAlongTrajectory(state, *ConstrainedIKSkeleton::create(tr.body, tr.limits), tr.features);
}
BENCHMARK(BM_ConstrainedIK_FullBody)->Unit(benchmark::kMicrosecond);
// The same over exactly four passes of the trajectory: the count to compare under callgrind, where the iterations
// Google Benchmark picks cover the trajectory unevenly (its poses do not cost alike).
BENCHMARK(BM_ConstrainedIK_FullBody)->Name("BM_ConstrainedIK_FullBody_800Solves")->Iterations(800)
    ->Unit(benchmark::kMicrosecond);

// The same trajectory with 1 cm of Gaussian noise on every target, as PlayerFitter's targets lifted from noisy
// marks are: no solve is exact, so with the default (Params::trunk_restart_above 0) every trunk solve restarts from
// the other starts; with 0.15 m only those that end decimetres off do.
void noisyTargets(benchmark::State& state, double restart_above)
{
    const Trajectory& tr = trajectory();
    ConstrainedIKSkeleton::Params params;
    params.trunk_restart_above = restart_above;
    std::mt19937 rng(7);
    std::normal_distribution<double> noise(0.0, 0.01);
    std::vector<std::vector<Vec3d>> targets = tr.features;
    for (std::vector<Vec3d>& frame : targets)
        for (Vec3d& p : frame)
            p += Vec3d(noise(rng), noise(rng), noise(rng));
    solveAlongTrajectory(state, *ConstrainedIKSkeleton::create(tr.body, tr.limits, params), targets);
}
void BM_ConstrainedIK_FullBody_NoisyTargets(benchmark::State& state) { noisyTargets(state, 0); }
void BM_ConstrainedIK_FullBody_NoisyTargets_RestartAbove15cm(benchmark::State& state) { noisyTargets(state, 0.15); }
BENCHMARK(BM_ConstrainedIK_FullBody_NoisyTargets)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ConstrainedIK_FullBody_NoisyTargets_RestartAbove15cm)->Unit(benchmark::kMicrosecond);

// --------------------------------------------------------------------------------------------------- NLopt peer

using V3 = Eigen::Vector3d;
using M3 = Eigen::Matrix3d;

M3 skew(const V3& v)
{
    M3 m;
    m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
    return m;
}

M3 expSO3(const V3& v)
{
    const double a = v.norm();
    if (a < 1e-12)
        return M3::Identity() + skew(v);
    return Eigen::AngleAxisd(a, v / a).toRotationMatrix();
}

// Left Jacobian of SO(3): the world-frame angular velocity of exp(v) per unit change of v.
M3 leftJacobian(const V3& v)
{
    const double a = v.norm();
    const M3 K = skew(v);
    if (a < 1e-6)
        return M3::Identity() + 0.5 * K + K * K / 6.0;
    return M3::Identity() + (1 - std::cos(a)) / (a * a) * K + (a - std::sin(a)) / (a * a * a) * K * K;
}

/* The full-body pose as swing-twist coordinates, the limits as bounds plus one elliptic-cone inequality per ball
joint: x = [root position (3), root rotation vector about the warm start (3), per joint (s1, s2, twist) for a ball
joint or the angle for a hinge]. Objective: sum of squared feature errors, wrists and ankles weighted 10. */
class NloptIK
{
public:
    NloptIK(const BodyDimensions& body, const JointLimits& limits) : limits_(limits)
    {
        int n = 6;
        for (int j = 0; j < JOINT_COUNT; ++j)
        {
            parent_[j] = jointParent(j);
            const Vec3d o = jointRestOffset(body, j), e = endSiteOffset(body, j);
            offset_[j] = V3(o[0], o[1], o[2]);
            end_site_[j] = V3(e[0], e[1], e[2]);
            index_[j] = n;
            const int type = j == 0 ? JointLimit::FREE : limits.joints[j].type;
            n += type == JointLimit::BALL ? 3 : (type == JointLimit::HINGE ? 1 : 0);
            if (type == JointLimit::BALL)
                balls_.push_back(j);
        }
        n_ = n;
        for (int f = 0; f < FEATURE_COUNT; ++f)
            weight_[f] = 1.0;
        for (int f : kEndEffectors)
            weight_[f] = 10.0;
        lower_.assign(n_, -HUGE_VAL);
        upper_.assign(n_, HUGE_VAL);
        for (int j = 1; j < JOINT_COUNT; ++j)
        {
            const JointLimit& l = limits.joints[j];
            const int i = index_[j];
            if (l.type == JointLimit::BALL)
            {
                lower_[i] = l.swing1[0], upper_[i] = l.swing1[1];
                lower_[i + 1] = l.swing2[0], upper_[i + 1] = l.swing2[1];
                lower_[i + 2] = l.twist[0], upper_[i + 2] = l.twist[1];
            }
            else if (l.type == JointLimit::HINGE)
                lower_[i] = l.twist[0], upper_[i] = l.twist[1];
        }
    }

    int size() const { return n_; }

    //! Parameters of a pose (the root rotation relative to the pose's own root orientation).
    std::vector<double> parameters(const BodyPose& pose) const
    {
        std::vector<double> x(n_, 0.0);
        for (int k = 0; k < 3; ++k)
            x[k] = pose.root_position[k];
        for (int j = 1; j < JOINT_COUNT; ++j)
        {
            const JointLimit& l = limits_.joints[j];
            const Vec3d c = l.decompose(pose.rotation(j));
            if (l.type == JointLimit::BALL)
                for (int k = 0; k < 3; ++k)
                    x[index_[j] + k] = std::min(std::max(c[k], lower_[index_[j] + k]), upper_[index_[j] + k]);
            else if (l.type == JointLimit::HINGE)
                x[index_[j]] = std::min(std::max(c[2], lower_[index_[j]]), upper_[index_[j]]);
        }
        return x;
    }

    //! Solves from the warm start; returns the feature positions of the solution.
    std::vector<Vec3d> solve(const std::vector<Vec3d>& targets, BodyPose& warm)
    {
        const Vec4d q = warm.rootOrientation();
        root0_ = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix();
        for (int f = 0; f < FEATURE_COUNT; ++f)
            target_[f] = V3(targets[f][0], targets[f][1], targets[f][2]);
        std::vector<double> x = parameters(warm);
        nlopt::opt opt(nlopt::LD_SLSQP, n_);
        opt.set_lower_bounds(lower_);
        opt.set_upper_bounds(upper_);
        opt.set_min_objective(&NloptIK::objective, this);
        opt.add_inequality_mconstraint(&NloptIK::cones, this, std::vector<double>(balls_.size(), 1e-10));
        opt.set_ftol_abs(1e-16);
        opt.set_xtol_rel(1e-10);
        opt.set_maxeval(300);
        double f = 0;
        try
        {
            opt.optimize(x, f);
        }
        catch (const nlopt::roundoff_limited&)
        {
        }
        catch (const std::runtime_error&)
        {
        }
        evaluate(x.data(), nullptr);
        // The next warm start: this solution as a pose.
        BodyPose out;
        out.root_position = Vec3d(x[0], x[1], x[2]);
        const Eigen::Quaterniond root(expSO3(V3(x[3], x[4], x[5])) * root0_);
        out.setRootOrientation(Vec4d(root.w(), root.x(), root.y(), root.z()));
        for (int j = 1; j < JOINT_COUNT; ++j)
        {
            const JointLimit& l = limits_.joints[j];
            if (l.type == JointLimit::BALL)
                out.setRotation(j, l.compose(Vec3d(x[index_[j]], x[index_[j] + 1], x[index_[j] + 2])));
            else if (l.type == JointLimit::HINGE)
                out.setRotation(j, l.compose(Vec3d(0, 0, x[index_[j]])));
        }
        warm = out;
        std::vector<Vec3d> features(FEATURE_COUNT);
        for (int f = 0; f < FEATURE_COUNT; ++f)
            features[f] = Vec3d(feature_[f].x(), feature_[f].y(), feature_[f].z());
        return features;
    }

private:
    static double objective(unsigned n, const double* x, double* grad, void* data)
    {
        return static_cast<NloptIK*>(data)->evaluate(x, grad ? grad : nullptr, n);
    }

    static void cones(unsigned m, double* result, unsigned n, const double* x, double* grad, void* data)
    {
        const NloptIK* self = static_cast<NloptIK*>(data);
        if (grad)
            std::fill(grad, grad + m * n, 0.0);
        for (unsigned b = 0; b < m; ++b)
        {
            const int j = self->balls_[b], i = self->index_[j];
            const JointLimit& l = self->limits_.joints[j];
            const double a1 = std::max(1e-6, x[i] >= 0 ? l.swing1[1] : -l.swing1[0]);
            const double a2 = std::max(1e-6, x[i + 1] >= 0 ? l.swing2[1] : -l.swing2[0]);
            result[b] = (x[i] / a1) * (x[i] / a1) + (x[i + 1] / a2) * (x[i + 1] / a2) - 1.0;
            if (grad)
            {
                grad[b * n + i] = 2 * x[i] / (a1 * a1);
                grad[b * n + i + 1] = 2 * x[i + 1] / (a2 * a2);
            }
        }
    }

    // Forward kinematics, the objective and, with grad, its analytic gradient.
    double evaluate(const double* x, double* grad, unsigned n = 0)
    {
        // axes_[j][k]: world-frame angular velocity of joint j per unit of its k-th parameter.
        for (int j = 0; j < JOINT_COUNT; ++j)
        {
            const int p = parent_[j];
            M3 local;
            if (j == 0)
            {
                const V3 w(x[3], x[4], x[5]);
                R_[0] = expSO3(w) * root0_;
                P_[0] = V3(x[0], x[1], x[2]);
                const M3 Jl = leftJacobian(w);
                for (int k = 0; k < 3; ++k)
                    axes_[0][k] = Jl.col(k);
                continue;
            }
            const JointLimit& l = limits_.joints[j];
            const int i = index_[j];
            const M3& Rp = R_[p];
            if (l.type == JointLimit::BALL)
            {
                const V3 d = V3(l.axis[0], l.axis[1], l.axis[2]).normalized();
                const V3 e1 = V3(l.swing_axis[0], l.swing_axis[1], l.swing_axis[2]).normalized();
                const V3 e2 = d.cross(e1);
                const V3 v = x[i] * e1 + x[i + 1] * e2;
                const M3 S = expSO3(v);
                local = S * Eigen::AngleAxisd(x[i + 2], d).toRotationMatrix();
                const M3 Jl = leftJacobian(v);
                axes_[j][0] = Rp * (Jl * e1);
                axes_[j][1] = Rp * (Jl * e2);
                axes_[j][2] = Rp * (S * d);
            }
            else if (l.type == JointLimit::HINGE)
            {
                const V3 a = V3(l.axis[0], l.axis[1], l.axis[2]).normalized();
                local = Eigen::AngleAxisd(x[i], a).toRotationMatrix();
                axes_[j][0] = Rp * a;
            }
            else
                local = M3::Identity();
            R_[j] = Rp * local;
            P_[j] = P_[p] + Rp * offset_[j];
        }
        double cost = 0;
        if (grad)
            std::fill(grad, grad + n, 0.0);
        for (int f = 0; f < FEATURE_COUNT; ++f)
        {
            const int joint = posingFeatureJoint(f);
            const V3 p = f == FEATURE_HEAD ? V3(P_[joint] + R_[joint] * end_site_[joint]) : P_[joint];
            feature_[f] = p;
            const V3 r = p - target_[f];
            cost += weight_[f] * r.squaredNorm();
            if (!grad)
                continue;
            const V3 g = 2 * weight_[f] * r;
            for (int k = 0; k < 3; ++k)
                grad[k] += g[k];
            // Every joint above the point moves it: d p = w x (p - p_j).
            for (int j = f == FEATURE_HEAD ? joint : parent_[joint]; j >= 0; j = parent_[j])
            {
                const V3 lever = p - P_[j];
                const int count = j == 0 ? 3 : (limits_.joints[j].type == JointLimit::BALL ? 3 : 1);
                const int i = j == 0 ? 3 : index_[j];
                for (int k = 0; k < count; ++k)
                    grad[i + k] += g.dot(axes_[j][k].cross(lever));
            }
        }
        return cost;
    }

    JointLimits limits_;
    std::array<int, JOINT_COUNT> parent_{}, index_{};
    std::array<V3, JOINT_COUNT> offset_, end_site_, P_;
    std::array<M3, JOINT_COUNT> R_;
    std::array<std::array<V3, 3>, JOINT_COUNT> axes_;
    std::array<V3, FEATURE_COUNT> target_, feature_;
    std::array<double, FEATURE_COUNT> weight_{};
    std::vector<int> balls_;
    std::vector<double> lower_, upper_;
    M3 root0_ = M3::Identity();
    int n_ = 0;
};

void BM_Peer_NLoptIK_FullBody(benchmark::State& state)
{
    const Trajectory& tr = trajectory();
    NloptIK ik(tr.body, tr.limits);
    BodyPose warm = tr.poses[0];
    double error_m = 0;
    size_t i = 0;
    for (auto _ : state)
    {
        const size_t k = i++ % tr.poses.size();
        if (k == 0)
            warm = tr.poses[0];
        const std::vector<Vec3d> solved = ik.solve(tr.features[k], warm);
        state.PauseTiming();
        error_m = std::max(error_m, endEffectorError(solved, tr.features[k]));
        state.ResumeTiming();
    }
    state.counters["error_m"] = error_m;
    state.counters["params"] = ik.size();
}
BENCHMARK(BM_Peer_NLoptIK_FullBody)->Unit(benchmark::kMicrosecond);

}  // namespace
