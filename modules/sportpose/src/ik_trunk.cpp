// This file is part of sportpose, a module in the style of OpenCV contrib.
// The trunk chain of the constrained IK: root, spine and clavicles fitted to the hips, head and shoulders.
#include "precomp.hpp"

#include "ik_solvers.hpp"

#include <Eigen/Cholesky>

#include <algorithm>
#include <array>
#include <utility>

namespace cv {
namespace sportpose {
namespace detail {

namespace {

// The joints the trunk solve moves, and how strongly each resists moving (the Levenberg damping weights): the
// root is stiffer than the spine so that a head that moves bends the spine (rule 2) rather than the pelvis.
const int kTrunkJoints[] = {JOINT_PELVIS, JOINT_LUMBAR, JOINT_THORACIC, JOINT_NECK, JOINT_HEAD,
                            JOINT_L_CLAVICLE, JOINT_R_CLAVICLE};
const int kTrunkCount = 7;
const double kTrunkStiffness[] = {8.0, 1.0, 1.0, 1.5, 3.0, 1.0, 1.0};
const int kTrunkVars = 3 * kTrunkCount;
const int kTrunkFeatures[] = {FEATURE_HEAD, FEATURE_L_SHOULDER, FEATURE_R_SHOULDER, FEATURE_L_HIP, FEATURE_R_HIP};
// The joints whose world frames the trunk features depend on, in hierarchy order.
const int kTrunkFK[] = {JOINT_PELVIS, JOINT_LUMBAR, JOINT_THORACIC, JOINT_NECK, JOINT_HEAD, JOINT_L_CLAVICLE,
                        JOINT_L_SHOULDER, JOINT_R_CLAVICLE, JOINT_R_SHOULDER, JOINT_L_HIP, JOINT_R_HIP};

// Limit rows: weight (metres of feature error per squared unit of range overuse) and where they start (a fraction
// of the range; 1 is the boundary). Squared excess keeps the rows C1, so Gauss-Newton sees no kink.
const double kLimitWeight = 10.0;
const double kLimitStart = 0.98;
// Residual (m) below which a trunk that is not exact is solved again from other starts.
const double kRestartBelow = 0.05;
// Hip width and pelvis (m) within which targets look like a body (see bodyLike).
const double kBodyLike = 0.03;
// How many of the screened starts are finished at most.
const size_t kFinishedStarts = 3;
// Joint-limit avoidance in the damping: a joint stiffens as it uses up its range.
const double kAvoidance = 300.0;
// meetExactly(), Newton's method on targets a body meets exactly: steps at most (from a warm start on a smooth
// motion four or five reach trunk_tolerance); rounds of trunk joints put on their limits at most; the factor a step
// shrinks the squared error by short of which it counts as slow, and the slow steps let through (a weak direction,
// or targets no trunk meets); the damping of the first step, added to the diagonal of the rows' system J G J^T
// (m^2: 1e-5 is small beside that system's useful eigenvalues, 1e-3 to 1e-1, and tames the weak ones), divided by
// kExactDampingRaise after each step down to kExactDampingFloor and multiplied by it, at most kExactRetries times,
// for a step that does not lower the error.
const int kExactIterations = 12;
const int kExactRounds = 3;
const double kExactContraction = 0.05;
const int kExactSlowSteps = 4;
const double kExactDamping = 1e-5;
const double kExactDampingRaise = 100.0;
const double kExactDampingFloor = 1e-12;
const int kExactRetries = 2;

// Fixed-capacity Eigen types: no heap allocation inside the iterations.
const int kMaxRows = 3 * 5 + 2 * 6 + 2 * 4;
using Residual = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxRows, 1>;
using Jacobian = Eigen::Matrix<double, Eigen::Dynamic, kTrunkVars, 0, kMaxRows, kTrunkVars>;
using Normal = Eigen::Matrix<double, kTrunkVars, kTrunkVars>;
using Step = Eigen::Matrix<double, kTrunkVars, 1>;
// The features' rows alone (meetExactly()).
const int kMaxFeatureRows = 3 * 5;
using FeatureJacobian = Eigen::Matrix<double, Eigen::Dynamic, kTrunkVars, 0, kMaxFeatureRows, kTrunkVars>;
using FeatureNormal = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxFeatureRows, kMaxFeatureRows>;

// Which trunk joints a band of the Jacobian's rows (a feature's three, a limit's two) depends on: most blocks of the
// Jacobian are zero (a hip hangs from the pelvis alone), and the normal equations skip them.
struct RowBand
{
    int row;
    int rows;
    unsigned joints;  // bit v: the band has non-zero columns at kTrunkJoints[v]
};
// A band per trunk feature, per limited trunk joint and per implied limb at most.
using RowBands = std::array<RowBand, 5 + (kTrunkCount - 1) + 4>;

/* Where Eigen's dot product of two m-row columns puts row k (SSE2, the x86-64 default: packets of two doubles,
unrolled twice): the rows below 4 (m / 4) in four interleaved partial sums, the next two in two more, the last one
alone; total() adds them up in Eigen's order. The normal equations summed so over the non-zero blocks alone equal
the dense product's to the last bit (a zero product adds nothing): skipping the zero blocks changes no result. */
struct DotLanes
{
    explicit DotLanes(int m) : quads(m / 4 * 4), pairs(m / 2 * 2) {}
    int of(int k) const { return k < quads ? k % 4 : k < pairs ? 4 + k - quads : 6; }
    template <int N>
    static void total(const double (&lanes)[7][N], double (&sum)[N])
    {
        for (int i = 0; i < N; ++i)
            sum[i] = (((lanes[0][i] + lanes[2][i]) + lanes[4][i]) + ((lanes[1][i] + lanes[3][i]) + lanes[5][i])) +
                     lanes[6][i];
    }
    int quads, pairs;
};

// J^T J and J^T r from the bands' non-zero blocks (A's lower block triangle, then mirrored).
void normalEquations(const Jacobian& J, const Residual& r, const RowBands& bands, int band_count, Normal& A, Step& g)
{
    const DotLanes lanes((int)J.rows());
    for (int v = 0; v < kTrunkCount; ++v)
    {
        double g_lanes[7][3] = {};
        for (int w = v; w < kTrunkCount; ++w)
        {
            double A_lanes[7][9] = {};  // block (w, v), row-major
            const unsigned both = 1u << v | 1u << w;
            for (int b = 0; b < band_count; ++b)
            {
                if ((bands[b].joints & both) != both)
                    continue;
                for (int k = bands[b].row; k < bands[b].row + bands[b].rows; ++k)
                {
                    const int lane = lanes.of(k);
                    for (int i = 0; i < 3; ++i)
                        for (int j = 0; j < 3; ++j)
                            A_lanes[lane][3 * i + j] += J(k, 3 * w + i) * J(k, 3 * v + j);
                    if (w == v)
                        for (int j = 0; j < 3; ++j)
                            g_lanes[lane][j] += J(k, 3 * v + j) * r[k];
                }
            }
            double block[9];
            DotLanes::total(A_lanes, block);
            for (int i = 0; i < 3; ++i)
                for (int j = 0; j < 3; ++j)
                    A(3 * w + i, 3 * v + j) = block[3 * i + j];
        }
        double gv[3];
        DotLanes::total(g_lanes, gv);
        for (int j = 0; j < 3; ++j)
            g[3 * v + j] = gv[j];
    }
    A.triangularView<Eigen::StrictlyUpper>() = A.transpose();
}

void trunkForward(const BodyTable& table, const PoseQ& pose, Kin& kin)
{
    for (int j : kTrunkFK)
        forwardJoint(table, pose, j, kin);
}

bool isAncestorOrSelf(int ancestor, int joint)
{
    for (int k = joint; k >= 0; k = kJointParent[k])
        if (k == ancestor)
            return true;
    return false;
}

// Does feature f move with the rotation of joint j? A joint centre moves with its ancestors' rotations only; the
// head centre, an end site, also with the head joint's own.
bool dependsOn(int feature, int joint)
{
    const int at = posingFeatureJoint(feature);
    return isAncestorOrSelf(joint, feature == FEATURE_HEAD ? at : kJointParent[at]);
}

// How much of its range a rotation uses, (swing, twist): 0 at the rest direction and the middle of the twist
// interval, 1 on the boundary.
Eigen::Vector2d limitUse(const JointLimit& l, const Quat& q)
{
    if (l.type == JointLimit::FREE)
        return Eigen::Vector2d::Zero();
    const Vec3d c = l.decompose(fromQuat(q));
    const double mid = 0.5 * (l.twist[0] + l.twist[1]), half = 0.5 * (l.twist[1] - l.twist[0]);
    const double t = std::abs(c[2] - mid) / std::max(half, 1e-3);
    if (l.type == JointLimit::HINGE)
        return Eigen::Vector2d(c[0] / 1e-3, t);  // a hinge has no swing: any is overuse
    const double a1 = std::max(1e-3, c[0] >= 0 ? l.swing1[1] : -l.swing1[0]);
    const double a2 = std::max(1e-3, c[1] >= 0 ? l.swing2[1] : -l.swing2[0]);
    return Eigen::Vector2d(std::hypot(c[0] / a1, c[1] / a2), t);
}

Eigen::Vector2d limitRowsOfUse(const Eigen::Vector2d& u, bool with_twist, double start)
{
    const double e0 = std::max(0.0, u[0] - start), e1 = with_twist ? std::max(0.0, u[1] - start) : 0.0;
    return kLimitWeight * Eigen::Vector2d(e0 * e0, e1 * e1);
}

Eigen::Vector2d limitRows(const JointLimit& l, const Quat& q, bool with_twist, double start)
{
    return limitRowsOfUse(limitUse(l, q), with_twist, start);
}

// Each trunk joint's limitUse(), in kTrunkJoints order.
using Uses = std::array<Eigen::Vector2d, kTrunkCount>;

// The world-frame rotation delta of joint j as a new local rotation: parent_R_j' = exp(R_p^T d) parent_R_j.
Quat rotatedLocal(const Kin& kin, const PoseQ& pose, int j, const Vec3& world_delta)
{
    if (j == JOINT_PELVIS)
        return (expRotation(world_delta) * pose.q[j]).normalized();
    return (expRotation(kin.R[kJointParent[j]].transpose() * world_delta) * pose.q[j]).normalized();
}

// A limb whose three features are all marked: its root joint's world rotation is known from the targets alone,
// so its local rotation, hence its limits, depends on the trunk. Rows for it let the trunk choose the pelvis tilt
// and clavicle twist that leave the hips and shoulders feasible.
struct ImpliedLimb
{
    int root;
    int parent;
    Mat3 world_R_root;
    bool twist_defined;
};

struct TrunkProblem
{
    const IKModel& model;
    const Targets& targets;
    std::vector<int> rows;  // the trunk features that are present
    std::vector<ImpliedLimb> limbs;
    bool project;           // phase 3: every iterate projected into the limits

    // Where the limit rows start. Before the projection a margin inside the boundary steers the iterates away
    // from it; once projected only a true overuse counts, so that a pose that uses all of a range (a target on
    // the boundary of the feasible set) is still reached exactly.
    double limitStart() const { return project ? 1.0 : kLimitStart; }

    int featureRows() const { return 3 * (int)rows.size(); }
    int size() const { return featureRows() + 2 * (kTrunkCount - 1) + 2 * (int)limbs.size(); }

    Quat impliedLocal(const Kin& kin, const ImpliedLimb& l, const Vec3& world_delta) const
    {
        const Mat3 parent = expRotation(world_delta).toRotationMatrix() * kin.R[l.parent];
        return Quat(parent.transpose() * l.world_R_root).normalized();
    }

    //! The summed squared errors of the trunk's features alone (what "far from the targets" means).
    double featureCost(const Kin& kin) const
    {
        double c = 0;
        for (int f : rows)
            c += (featurePosition(model.table, kin, f) - targets.p[f]).squaredNorm();
        return c;
    }

    // The residuals at (pose, kin); @p uses receives each trunk joint's limitUse() (the pelvis's zero), which the
    // damping reads too.
    double residual(const PoseQ& pose, const Kin& kin, Residual& r, Uses& uses) const
    {
        r.resize(size());
        for (size_t i = 0; i < rows.size(); ++i)
            r.segment<3>(3 * (int)i) = featurePosition(model.table, kin, rows[i]) - targets.p[rows[i]];
        int row = featureRows();
        uses[0].setZero();
        for (int v = 1; v < kTrunkCount; ++v, row += 2)
        {
            uses[v] = limitUse(model.limits[kTrunkJoints[v]], pose.q[kTrunkJoints[v]]);
            r.segment<2>(row) = limitRowsOfUse(uses[v], true, limitStart());
        }
        for (const ImpliedLimb& l : limbs)
        {
            r.segment<2>(row) =
                limitRows(model.limits[l.root], impliedLocal(kin, l, Vec3::Zero()), l.twist_defined, limitStart());
            row += 2;
        }
        return r.squaredNorm();
    }

    //! The features' rows alone (what meetExactly() solves): @p r holds featureRows() values.
    double featureResidual(const Kin& kin, Residual& r) const
    {
        r.resize(featureRows());
        for (size_t i = 0; i < rows.size(); ++i)
            r.segment<3>(3 * (int)i) = featurePosition(model.table, kin, rows[i]) - targets.p[rows[i]];
        return r.squaredNorm();
    }

    //! Fills @p J and its non-zero bands; returns how many bands.
    int jacobian(const PoseQ& pose, const Kin& kin, const Residual& r, Jacobian& J, RowBands& bands) const
    {
        J.resize(size(), kTrunkVars);  // only the bands' blocks are written, and read
        int band_count = featureJacobian(kin, J, bands);
        limitJacobian(pose, kin, r, J, bands, band_count);
        return band_count;
    }

    //! The features' rows of @p J (sized by the caller) and their bands; returns how many bands.
    template <typename Matrix>
    int featureJacobian(const Kin& kin, Matrix& J, RowBands& bands) const
    {
        int band_count = 0;
        // d p / d(world rotation at joint j) = -[p - p_j]x, for every joint the feature hangs from.
        for (size_t i = 0; i < rows.size(); ++i)
        {
            const Vec3 p = featurePosition(model.table, kin, rows[i]);
            RowBand& band = bands[band_count++];
            band = {3 * (int)i, 3, 0u};
            for (int v = 0; v < kTrunkCount; ++v)
            {
                const int j = kTrunkJoints[v];
                if (!dependsOn(rows[i], j))
                    continue;
                band.joints |= 1u << v;
                const Vec3 l = p - kin.p[j];
                Mat3 cross;
                cross << 0, l.z(), -l.y(), -l.z(), 0, l.x(), l.y(), -l.x(), 0;
                J.template block<3, 3>(3 * (int)i, 3 * v) = cross;
            }
        }
        return band_count;
    }

    // The limit rows of @p J, with their bands appended after @p band_count.
    void limitJacobian(const PoseQ& pose, const Kin& kin, const Residual& r, Jacobian& J, RowBands& bands,
                       int& band_count) const
    {
        // Limit rows by forward differences. A trunk joint's rows depend on its own rotation only; an implied
        // limb's on the world rotation of its parent, which a world-frame delta at any ancestor turns alike.
        const double h = 1e-7;
        int row = featureRows();
        for (int v = 1; v < kTrunkCount; ++v, row += 2)
        {
            if (r.segment<2>(row).isZero())
                continue;
            bands[band_count++] = {row, 2, 1u << v};
            const int j = kTrunkJoints[v];
            for (int k = 0; k < 3; ++k)
                J.block<2, 1>(row, 3 * v + k) =
                    (limitRows(model.limits[j], rotatedLocal(kin, pose, j, h * Vec3::Unit(k)), true,
                               limitStart()) - r.segment<2>(row)) / h;
        }
        for (const ImpliedLimb& l : limbs)
        {
            if (!r.segment<2>(row).isZero())
            {
                Eigen::Matrix<double, 2, 3> d;
                for (int k = 0; k < 3; ++k)
                    d.col(k) = (limitRows(model.limits[l.root], impliedLocal(kin, l, h * Vec3::Unit(k)),
                                          l.twist_defined, limitStart()) - r.segment<2>(row)) / h;
                RowBand& band = bands[band_count++];
                band = {row, 2, 0u};
                for (int v = 0; v < kTrunkCount; ++v)
                    if (isAncestorOrSelf(kTrunkJoints[v], l.parent))
                    {
                        J.block<2, 3>(row, 3 * v) = d;
                        band.joints |= 1u << v;
                    }
            }
            row += 2;
        }
    }

    void apply(const Step& delta, const Kin& kin, PoseQ& pose) const
    {
        const PoseQ before = pose;
        for (int v = 0; v < kTrunkCount; ++v)
        {
            const int j = kTrunkJoints[v];
            pose.q[j] = rotatedLocal(kin, before, j, delta.segment<3>(3 * v));
            if (project && j != JOINT_PELVIS)
                pose.q[j] = toQuat(model.limits[j].project(fromQuat(pose.q[j])));
        }
    }
};

// Levenberg-Marquardt over the trunk's world-frame rotation increments; returns the final squared residual.
double levenbergMarquardt(const TrunkProblem& problem, int max_iterations, PoseQ& pose, Kin& kin)
{
    const BodyTable& table = problem.model.table;
    Residual r, candidate_r;
    Uses uses, candidate_uses;
    Step damping;
    Jacobian J;
    RowBands bands;
    double cost = problem.residual(pose, kin, r, uses);
    const double tol2 = problem.model.params.trunk_tolerance * problem.model.params.trunk_tolerance;
    double mu = 1e-3;
    PoseQ candidate;
    Kin candidate_kin = kin;
    for (int it = 0; it < max_iterations && cost > tol2; ++it)
    {
        const int band_count = problem.jacobian(pose, kin, r, J, bands);
        // With small damping the step tends to the damping-weighted least-norm step: joints that have used up
        // their range move least (joint-limit avoidance).
        for (int v = 0; v < kTrunkCount; ++v)
            damping.segment<3>(3 * v).setConstant(kTrunkStiffness[v] *
                                                  (1.0 + kAvoidance * std::pow(uses[v].maxCoeff(), 8)));
        Normal A;
        Step g;
        normalEquations(J, r, bands, band_count, A, g);
        bool accepted = false;
        for (int attempt = 0; !accepted && attempt < 6; ++attempt)
        {
            Normal Ad = A;
            Ad.diagonal() += mu * damping;
            const Eigen::LLT<Normal> llt(Ad);  // damped, hence positive definite unless mu underflows
            const Step delta = -llt.solve(g);
            if (llt.info() != Eigen::Success || !delta.allFinite())
            {
                mu *= 10;
                continue;
            }
            // The gain the linear model promises; next to nothing means converged (or a non-zero minimum).
            const double predicted = -(2.0 * g.dot(delta) + delta.dot(A * delta));
            if (!(predicted > 1e-6 * cost))
                return cost;
            candidate = pose;
            problem.apply(delta, kin, candidate);
            trunkForward(table, candidate, candidate_kin);
            const double c = problem.residual(candidate, candidate_kin, candidate_r, candidate_uses);
            if (c < cost)
            {
                accepted = true;
                // Stop when an accepted step gains next to nothing: converged, or at a minimum that is not zero
                // (targets no body can match).
                const bool stalled = cost - c < 1e-30 || cost - c < 1e-6 * cost;
                pose = candidate;
                kin = candidate_kin;
                r = candidate_r;
                uses = candidate_uses;
                cost = c;
                mu = std::max(mu * 0.2, 1e-12);
                if (stalled)
                    return cost;
            }
            else
                mu *= 10;
        }
        if (!accepted)
            break;
    }
    return cost;
}

// Newton's method for the under-determined features, from (pose, kin): each step the least-norm one in the metric
// of the LM's damping weights (@p give: per joint a 3x3 block, the inverse of its stiffness; zero holds a joint where
// it is), damped a little. It converges in four or five steps where the LM's damping, decaying from 1e-3, takes ten.
// False when the steps do not reach trunk_tolerance (see the kExact constants).
bool newtonSteps(const TrunkProblem& problem, const std::array<Mat3, kTrunkCount>& give, PoseQ& pose, Kin& kin)
{
    const double tol2 = problem.model.params.trunk_tolerance * problem.model.params.trunk_tolerance;
    Residual r;
    FeatureJacobian J;
    RowBands bands;
    double cost = problem.featureResidual(kin, r);
    double damping = kExactDamping;
    int slow_steps = 0;
    for (int it = 0; cost > tol2; ++it)
    {
        if (it == kExactIterations)
            return false;
        J.resize(problem.featureRows(), kTrunkVars);
        const int features = problem.featureJacobian(kin, J, bands);
        // delta = -G J^T (J G J^T + damping)^-1 r, G = diag(give): the least-norm form of the damped normal
        // equations (J^T J + damping G^-1) delta = -J^T r, through a system as small as the features' rows, its
        // blocks summed from the Jacobian's non-zero 3x3 blocks alone.
        FeatureNormal M(3 * features, 3 * features);
        for (int a = 0; a < features; ++a)
        {
            for (int b = a; b < features; ++b)
            {
                Mat3 block = Mat3::Zero();
                const unsigned both = bands[a].joints & bands[b].joints;
                for (int v = 0; v < kTrunkCount; ++v)
                    if (both >> v & 1u)
                        block += J.block<3, 3>(3 * a, 3 * v) * give[v] * J.block<3, 3>(3 * b, 3 * v).transpose();
                M.block<3, 3>(3 * a, 3 * b) = block;
                M.block<3, 3>(3 * b, 3 * a) = block.transpose();
            }
        }
        // A step that does not lower the error went far along a weak direction: tried again from where it
        // started with more damping, a few times before giving up.
        for (int attempt = 0;; ++attempt)
        {
            FeatureNormal Md = M;
            Md.diagonal().array() += damping;
            const Eigen::LLT<FeatureNormal> llt(Md);
            if (llt.info() != Eigen::Success)
                return false;
            const Residual y = llt.solve(r);
            Step delta = Step::Zero();
            for (int a = 0; a < features; ++a)
                for (int v = 0; v < kTrunkCount; ++v)
                    if (bands[a].joints >> v & 1u)
                        delta.segment<3>(3 * v) -=
                            give[v] * J.block<3, 3>(3 * a, 3 * v).transpose() * y.segment<3>(3 * a);
            if (!delta.allFinite())
                return false;
            PoseQ candidate = pose;
            problem.apply(delta, kin, candidate);
            Kin candidate_kin = kin;
            trunkForward(problem.model.table, candidate, candidate_kin);
            Residual candidate_r;
            const double c = problem.featureResidual(candidate_kin, candidate_r);
            if (c < cost)
            {
                // A step that shrinks the error but little is along a weak direction, or a sign of targets no
                // trunk meets exactly: a few are let through.
                if (!(c < kExactContraction * cost) && ++slow_steps > kExactSlowSteps)
                    return false;
                pose = candidate;
                kin = candidate_kin;
                r = candidate_r;
                cost = c;
                damping = std::max(damping / kExactDampingRaise, kExactDampingFloor);
                break;
            }
            if (attempt == kExactRetries)
                return false;
            damping *= kExactDampingRaise;
        }
    }
    return true;
}

// Is a limb root the marked limbs imply within its limits (its twist only where the limb's bend defines it)? The
// test of the LM's projected phase, whose rows count a true overuse alone.
bool impliedWithinLimit(const JointLimit& limit, const Quat& q, bool with_twist)
{
    return limitRows(limit, q, with_twist, 1.0).isZero();
}

/* Targets a body meets exactly (the features of a posed skeleton, as retargeting, a round trip or a user's own
skeleton give), by newtonSteps() from the warm start; a trunk joint the answer takes past its limits is then put on
them and held there (an active set), and the others meet the targets again. Returns false, leaving @p pose and
@p kin wherever it stopped, when the hips are not met, the steps do not converge, more joints than kExactRounds allow
need holding, or a limb root the marked limbs imply is left outside its limits; solveTrunk() then solves from the
warm start as if this had not run. */
bool meetExactly(const TrunkProblem& problem, const std::vector<ImpliedLimb>& limbs, PoseQ& pose, Kin& kin)
{
    const std::vector<JointLimit>& limits = problem.model.limits;
    const Targets& targets = problem.targets;
    const double tol2 = problem.model.params.trunk_tolerance * problem.model.params.trunk_tolerance;
    std::array<Mat3, kTrunkCount> give;
    for (int v = 0; v < kTrunkCount; ++v)
        give[v] = Mat3::Identity() / kTrunkStiffness[v];
    // Both hips fix the pelvis but for its tilt about them, and solveTrunk() turned the hip axis onto theirs: hips
    // met so leave the steps the head and shoulders, the pelvis turning about the hip axis alone (its offsets to
    // the hips lie on that axis); hips not met are targets no trunk meets exactly.
    TrunkProblem upper = problem;
    if (targets.has[FEATURE_L_HIP] && targets.has[FEATURE_R_HIP])
    {
        double hips = 0;
        for (int f : {FEATURE_L_HIP, FEATURE_R_HIP})
            hips += (featurePosition(problem.model.table, kin, f) - targets.p[f]).squaredNorm();
        if (hips > tol2)
            return false;
        const Vec3 across = targets.p[FEATURE_R_HIP] - targets.p[FEATURE_L_HIP];
        if (across.norm() < 1e-9)
            return false;
        const Vec3 axis = across.normalized();
        give[0] = axis * axis.transpose() / kTrunkStiffness[0];
        upper.rows.clear();
        for (int f : problem.rows)
            if (f != FEATURE_L_HIP && f != FEATURE_R_HIP)
                upper.rows.push_back(f);
    }
    for (int round = 0; round < kExactRounds; ++round)
    {
        if (!newtonSteps(upper, give, pose, kin))
            return false;
        bool held_more = false;
        for (int v = 1; v < kTrunkCount; ++v)
        {
            const int j = kTrunkJoints[v];
            // The test project() makes: a joint it would move is put on its limits, one it leaves is kept.
            if (!limits[j].isFeasible(fromQuat(pose.q[j]), 1e-12))
            {
                pose.q[j] = toQuat(limits[j].project(fromQuat(pose.q[j])));
                give[v].setZero();
                held_more = true;
            }
        }
        if (!held_more)
        {
            for (const ImpliedLimb& l : limbs)
                if (!impliedWithinLimit(limits[l.root], problem.impliedLocal(kin, l, Vec3::Zero()), l.twist_defined))
                    return false;
            return problem.featureCost(kin) <= tol2;
        }
        trunkForward(problem.model.table, pose, kin);
    }
    return false;
}

// The starts other than the warm start `pose` (with `kin` its forward kinematics): the thorax turned in closed form
// towards the shoulders (the spine twist and bend the warm start may lack), the turn shared by the lumbar and
// thoracic joints. Built only when a solve restarts: most solves end on their targets, or too far off to try.
std::vector<PoseQ> otherStarts(const IKModel& model, const Targets& targets, const PoseQ& pose, const Kin& kin)
{
    const BodyTable& table = model.table;
    std::vector<PoseQ> starts;
    // The same from the pelvis tilted forwards and backwards about the hip axis (the tilt the hips leave free and
    // a cold start knows nothing of): a lean of the trunk may be the pelvis's rather than the spine's.
    // And the thorax raised towards the head rather than the shoulders' midpoint (which raised clavicles lift).
    const std::pair<double, bool> variants[] = {{0.0, false}, {0.4, false}, {-0.4, false}, {0.0, true}};
    for (const auto& variant : variants)
    {
        const double tilt = variant.first;
        const bool towards_head = variant.second;
        if (towards_head && !targets.has[FEATURE_HEAD])
            continue;
        PoseQ base = pose;
        Kin base_kin = kin;
        if (tilt != 0.0)
        {
            if (!targets.has[FEATURE_L_HIP] || !targets.has[FEATURE_R_HIP])
                continue;
            const Vec3 axis = targets.p[FEATURE_R_HIP] - targets.p[FEATURE_L_HIP];
            if (axis.norm() < 1e-9)
                continue;
            base.q[JOINT_PELVIS] = (expRotation(tilt * axis.normalized()) * base.q[JOINT_PELVIS]).normalized();
            trunkForward(table, base, base_kin);
        }
        if (targets.has[FEATURE_L_SHOULDER] && targets.has[FEATURE_R_SHOULDER])
        {
            const Vec3 across = targets.p[FEATURE_R_SHOULDER] - targets.p[FEATURE_L_SHOULDER];
            const Vec3 up = (towards_head ? targets.p[FEATURE_HEAD]
                                      : Vec3(0.5 * (targets.p[FEATURE_R_SHOULDER] + targets.p[FEATURE_L_SHOULDER]))) -
                        base_kin.p[JOINT_LUMBAR];
            if (across.norm() > 1e-9)
            {
                const Vec3 x = across.normalized();
                const Vec3 z = up - up.dot(x) * x;
                if (z.norm() > 1e-9)
                {
                    Mat3 world_R_thorax;
                    world_R_thorax.col(0) = x;
                    world_R_thorax.col(2) = z.normalized();
                    world_R_thorax.col(1) = world_R_thorax.col(2).cross(x);
                    const Quat pelvis_R_thorax0(base_kin.R[JOINT_PELVIS].transpose() * world_R_thorax);
                    // The clavicles move the shoulders too, so the thorax may be bent or turned from this estimate:
                    // a few bent and turned variants as further starts.
                    const Vec3 tweaks[] = {Vec3::Zero(),     Vec3(0.3, 0, 0),  Vec3(-0.3, 0, 0), Vec3(0, 0, 0.3),
                                           Vec3(0, 0.3, 0),  Vec3(0, -0.3, 0), Vec3(-0.6, 0, 0), Vec3(0, 0, -0.3)};
                    for (const Vec3& tweak : tweaks)
                    {
                    if ((tilt != 0.0 || towards_head) && !tweak.isZero())
                        break;
                    const Quat pelvis_R_thorax = pelvis_R_thorax0 * expRotation(tweak);
                    // Two ways to share the turn between the lumbar and thoracic joints: in proportion to their
                    // ranges (per swing-twist component), and half each.
                    for (int split = 0; split < 2; ++split)
                    {
                        PoseQ turned = base;
                        Quat lumbar_q = Quat::Identity().slerp(0.5, pelvis_R_thorax);
                        const JointLimit& ll = model.limits[JOINT_LUMBAR];
                        const JointLimit& lt = model.limits[JOINT_THORACIC];
                        if (split == 0 && ll.type == JointLimit::BALL && lt.type == JointLimit::BALL)
                        {
                            const Vec3d c = ll.decompose(fromQuat(pelvis_R_thorax));
                            Vec3d share;
                            for (int k = 0; k < 3; ++k)
                            {
                                const Vec2d& rl = k == 0 ? ll.swing1 : (k == 1 ? ll.swing2 : ll.twist);
                                const Vec2d& rt = k == 0 ? lt.swing1 : (k == 1 ? lt.swing2 : lt.twist);
                                const double a = std::abs(c[k] >= 0 ? rl[1] : rl[0]);
                                const double b = std::abs(c[k] >= 0 ? rt[1] : rt[0]);
                                share[k] = a + b > 1e-9 ? c[k] * a / (a + b) : 0.5 * c[k];
                            }
                            lumbar_q = toQuat(ll.compose(share));
                        }
                        turned.q[JOINT_LUMBAR] = toQuat(ll.project(fromQuat(lumbar_q)));
                        turned.q[JOINT_THORACIC] =
                            toQuat(lt.project(fromQuat(turned.q[JOINT_LUMBAR].conjugate() * pelvis_R_thorax)));
                        turned.q[JOINT_NECK] = turned.q[JOINT_HEAD] = Quat::Identity();
                        // Each clavicle points at its shoulder.
                        Kin k = base_kin;
                        trunkForward(table, turned, k);
                        for (int side = 0; side < 2; ++side)
                        {
                            const int clav = side == 0 ? JOINT_L_CLAVICLE : JOINT_R_CLAVICLE;
                            const Vec3 to = targets.p[side == 0 ? FEATURE_L_SHOULDER : FEATURE_R_SHOULDER] - k.p[clav];
                            if (to.norm() < 1e-9)
                                continue;
                            const Vec3 local = k.R[JOINT_THORACIC].transpose() * to.normalized();
                            turned.q[clav] = toQuat(model.limits[clav].project(
                                fromQuat(minimalRotation(table.offset[clav + 1].normalized(), local))));
                        }
                        // The neck points the head at its target: a neck that uses much of its range is otherwise
                        // mimicked by a spine bent the other way (a local minimum).
                        if (targets.has[FEATURE_HEAD])
                        {
                            const Mat3& world_R_parent = k.R[kJointParent[JOINT_NECK]];
                            const Vec3 now = featurePosition(table, k, FEATURE_HEAD) - k.p[JOINT_NECK];
                            const Vec3 want = targets.p[FEATURE_HEAD] - k.p[JOINT_NECK];
                            if (now.norm() > 1e-9 && want.norm() > 1e-9)
                                turned.q[JOINT_NECK] = toQuat(model.limits[JOINT_NECK].project(fromQuat(
                                    (minimalRotation(world_R_parent.transpose() * now.normalized(),
                                                     world_R_parent.transpose() * want.normalized()) *
                                     turned.q[JOINT_NECK]).normalized())));
                        }
                        starts.push_back(turned);
                        if (!tweak.isZero())
                            break;
                    }
                    }
                }
            }
        }
    }
    return starts;
}

}  // namespace

void solveTrunk(const IKModel& model, const Targets& targets, PoseQ& pose, Kin& kin)
{
    const BodyTable& table = model.table;
    // Rule 1: the pelvis feature is the root. Without it, the midpoint of the hips (the pelvis by definition).
    if (targets.has[FEATURE_PELVIS])
        pose.root = targets.p[FEATURE_PELVIS];
    else if (targets.has[FEATURE_L_HIP] && targets.has[FEATURE_R_HIP])
        pose.root = 0.5 * (targets.p[FEATURE_L_HIP] + targets.p[FEATURE_R_HIP]);
    // The hip axis turns the pelvis (yaw and roll) in closed form, keeping the warm start's tilt about it: the
    // least-squares iterations below then start near the answer even after a half turn.
    if (targets.has[FEATURE_L_HIP] && targets.has[FEATURE_R_HIP])
    {
        const Vec3 axis = targets.p[FEATURE_R_HIP] - targets.p[FEATURE_L_HIP];
        if (axis.norm() > 1e-9)
        {
            const Vec3 current = pose.q[JOINT_PELVIS] * Vec3::UnitX();
            pose.q[JOINT_PELVIS] = (minimalRotation(current, axis.normalized()) * pose.q[JOINT_PELVIS]).normalized();
        }
    }
    for (int j = 1; j < JOINT_COUNT; ++j)
        pose.q[j] = toQuat(model.limits[j].project(fromQuat(pose.q[j])));
    trunkForward(table, pose, kin);

    TrunkProblem problem{model, targets, {}, {}, false};
    std::vector<ImpliedLimb> limbs;
    for (int f : kTrunkFeatures)
        if (targets.has[f])
            problem.rows.push_back(f);
    if (problem.rows.empty())
        return;
    for (const LimbChain& limb : kLimbs)
    {
        if (!targets.has[limb.f_root] || !targets.has[limb.f_mid] || !targets.has[limb.f_end])
            continue;
        const Vec3 upper = targets.p[limb.f_mid] - targets.p[limb.f_root];
        const Vec3 lower = targets.p[limb.f_end] - targets.p[limb.f_mid];
        if (upper.norm() < 1e-9 || lower.norm() < 1e-9)
            continue;
        const Vec3 t = upper.normalized(), s = lower.normalized();
        const Vec3 b1 = table.offset[limb.mid].normalized(), b2 = table.offset[limb.end].normalized();
        const Vec3 hinge = toVec(model.limits[limb.mid].axis).normalized();
        ImpliedLimb l{limb.root, kJointParent[limb.root], Mat3::Identity(), true};
        const double theta = std::atan2(t.cross(s).norm(), t.dot(s));
        if (model.limits[limb.mid].type != JointLimit::HINGE ||
            !limbRootFromDirections(b1, b2, hinge, theta, t, s, l.world_R_root))
        {
            l.world_R_root = minimalRotation(b1, t).toRotationMatrix();  // straight limb: the swing alone
            l.twist_defined = false;
        }
        limbs.push_back(l);
    }
    // Targets a body meets exactly are met by Newton's steps; the others (targets lifted from noisy marks: the hips
    // farther apart or closer than the body's), and those on which the steps stall, by the phases below from the
    // warm start, as if this had not run.
    {
        PoseQ exact = pose;
        Kin exact_kin = kin;
        if (meetExactly(problem, limbs, exact, exact_kin))
        {
            pose = exact;
            kin = exact_kin;
            return;
        }
    }
    const double tol2 = model.params.trunk_tolerance * model.params.trunk_tolerance;
    // The three phases from one start; returns the final squared residual.
    auto solveFrom = [&](PoseQ& p, Kin& k, int iterations) {
        trunkForward(table, p, k);
        problem.project = false;
        problem.limbs.clear();
        // Phase 1: limits as rows, so that the iterates may cross a limit on the way to a feasible answer
        // (projecting every iterate stalls on the boundary).
        levenbergMarquardt(problem, iterations, p, k);
        // Phase 2: the limbs' roots join in: from a trunk that fits, the iterations slide along the trunk's
        // redundancy (pelvis tilt, spine, clavicle twist) to where the hips and shoulders the limbs imply are
        // feasible.
        if (!limbs.empty())
        {
            problem.limbs = limbs;
            levenbergMarquardt(problem, iterations, p, k);
        }
        // Phase 3: projected into the limits and polished.
        for (int v = 1; v < kTrunkCount; ++v)
            p.q[kTrunkJoints[v]] = toQuat(model.limits[kTrunkJoints[v]].project(fromQuat(p.q[kTrunkJoints[v]])));
        trunkForward(table, p, k);
        problem.project = true;
        return levenbergMarquardt(problem, iterations, p, k);
    };
    const int iterations = model.params.max_trunk_iterations;
    Kin k0 = kin;
    PoseQ p0 = pose;
    double best = solveFrom(p0, k0, iterations);
    // Targets that look like a body (the hips as far apart as the body's, the pelvis feature between them) are
    // solved again from the other starts however far the first solve ended: a far miss of such targets is a local
    // minimum, not targets no body can match. Others only when close.
    bool body_like = targets.has[FEATURE_L_HIP] && targets.has[FEATURE_R_HIP];
    if (body_like)
    {
        const double width = (table.offset[JOINT_L_HIP] - table.offset[JOINT_R_HIP]).norm();
        const Vec3 mid = 0.5 * (targets.p[FEATURE_L_HIP] + targets.p[FEATURE_R_HIP]);
        body_like = std::abs((targets.p[FEATURE_L_HIP] - targets.p[FEATURE_R_HIP]).norm() - width) < kBodyLike &&
                    (!targets.has[FEATURE_PELVIS] || (targets.p[FEATURE_PELVIS] - mid).norm() < kBodyLike);
    }
    // Far from the targets means the trunk's features, not the limits' rows: targets the limits keep a body from
    // (an implied limb that no trunk makes feasible) are not a local minimum another start would escape.
    const double restart_above = model.params.trunk_restart_above;
    const double miss = problem.featureCost(k0);
    if (miss > std::max(tol2, restart_above * restart_above) && (body_like || miss < kRestartBelow * kRestartBelow))
    {
        // The warm start ended close to the targets but not on them: likely a local minimum on a limit. Screen
        // the other starts with a few iterations and finish the most promising one. (Far from the targets they
        // cannot be matched anyway, and the extra starts would only cost time.)
        const int screening = std::min(iterations, 8);
        std::vector<std::pair<double, size_t>> order;
        std::vector<PoseQ> screened = otherStarts(model, targets, pose, kin);
        for (size_t i = 0; i < screened.size(); ++i)
        {
            Kin k = kin;
            order.emplace_back(solveFrom(screened[i], k, screening), i);
        }
        // The most promising few are finished, best first, until one is exact: the best after a few iterations
        // is not always the one that ends on the targets.
        std::sort(order.begin(), order.end());
        const size_t finished = std::min<size_t>(order.size(), kFinishedStarts);
        for (size_t n = 0; n < finished && best > tol2; ++n)
        {
            PoseQ p = screened[order[n].second];
            Kin k = kin;
            const double c = solveFrom(p, k, iterations);
            if (c < best)
            {
                best = c;
                p0 = p;
                k0 = k;
            }
        }
    }
    pose = p0;
    kin = k0;
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
