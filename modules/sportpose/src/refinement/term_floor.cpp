// This file is part of sportpose, a module in the style of OpenCV contrib.
// The floor as a lower bound for every point of the body that can touch it.
#include "precomp.hpp"
#include "refinement/whole_body_refinement.hpp"
#include "refinement/terms.hpp"

namespace cv {
namespace sportpose {
namespace detail {

namespace {

const double kFloorSlack = 0.005;  // m below the floor per unit of residual: stiff

Mat3 skew(const Vec3& v)
{
    Mat3 m;
    m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
    return m;
}

// The angular velocity (parent frame) of a ball joint's rotation by its swing-twist coordinates c: the columns
// J_l(s) e1, J_l(s) e2 and Exp(s) d (PosedBody's axes).
Mat3 coordinateAxes(const JointLimit& l, const Vec3d& c)
{
    const Vec3 d = toVec(l.axis).normalized(), e1 = toVec(l.swing_axis).normalized(), e2 = d.cross(e1);
    const Vec3 s = c[0] * e1 + c[1] * e2;
    const Mat3 Jl = leftJacobian(s);
    Mat3 A;
    A << Jl * e1, Jl * e2, expRotation(s) * d;
    return A;
}

/* The foot levelled (levelFootRotation(), then the ankle's limits) under the knee's frame, and T: the foot's world
angular velocity is T w when the knee's frame turns by w (world). False where the shank has no heading. */
bool levelledFoot(const JointLimit& limit, const Mat3& world_R_knee, Mat3& world_R_foot, Mat3& T)
{
    Matx33d knee;
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b)
            knee(a, b) = world_R_knee(a, b);
    Vec4d level;
    if (!levelFootRotation(knee, level))
        return false;
    world_R_foot = world_R_knee * toQuat(limit.project(level)).toRotationMatrix();
    // The heading h of the shank's forward axis f: dh = (f x g) . w, g = grad of atan2(-f_x, f_y).
    const Vec3 f = world_R_knee * Vec3::UnitY();
    const double h2 = f.x() * f.x() + f.y() * f.y();
    const Vec3 hw = f.cross(Vec3(-f.y() / h2, f.x() / h2, 0));
    const Mat3 turn = Vec3::UnitZ() * hw.transpose();  // the level foot's turn about the vertical
    if (limit.type != JointLimit::BALL || limit.isFeasible(level, 1e-12))
    {
        T = turn;
        return true;
    }
    // knee_R_level = R_knee^T Rz(h) turns by R_knee^T (turn - I) w in the knee's frame; its coordinates by
    // A(c)^-1 of that; the projection scales the swing onto the cone and clamps the twist; the foot turns by
    // A(c') of the projected coordinates' change, on top of the knee's own turn.
    const Vec3d c = limit.decompose(level), cp = limit.decompose(limit.project(level));
    Mat3 P = Mat3::Zero();
    if (c[2] >= limit.twist[0] && c[2] <= limit.twist[1])
        P(2, 2) = 1;
    const double a1 = c[0] >= 0 ? limit.swing1[1] : -limit.swing1[0];
    const double a2 = c[1] >= 0 ? limit.swing2[1] : -limit.swing2[0];
    const double r = (a1 > 0 && a2 > 0) ? std::hypot(c[0] / a1, c[1] / a2) : 0.0;
    if (r > 1)
    {
        const Eigen::Vector2d dr(c[0] / (a1 * a1 * r), c[1] / (a2 * a2 * r));
        P.topLeftCorner<2, 2>() = Eigen::Matrix2d::Identity() / r - Eigen::Vector2d(c[0], c[1]) * dr.transpose() / (r * r);
    }
    else if (a1 > 0 && a2 > 0)
        P.topLeftCorner<2, 2>().setIdentity();
    const Mat3 dM = world_R_knee.transpose() * (turn - Mat3::Identity());
    T = Mat3::Identity() + world_R_knee * coordinateAxes(limit, cp) * P * coordinateAxes(limit, c).inverse() * dM;
    return true;
}

class FloorTerm CV_FINAL : public KeyframeTerm
{
public:
    explicit FloorTerm(const JointLimits& limits) : limits_(limits) {}

    // Every joint centre, the head centre, two hand tips, two toes and two heels.
    int rows() const CV_OVERRIDE { return JOINT_COUNT + 1 + 2 + 4; }

    void evaluate(const KeyframeEvaluation& e, TermRows& out) const CV_OVERRIDE
    {
        const PosedBody& posed = e.posed;
        const bool body = out.Jb.cols() > 0;
        int row = 0;
        PointJacobian J;
        PointBodyJacobian Jb;
        // One row: the point at height z above which it must stay (lowest), with its Jacobians when active.
        auto bound = [&](double z, double lowest, const PointJacobian* Jp, const PointBodyJacobian* Jbp,
                         bool lowest_is_ankle_height) {
            const double v = lowest - z;
            out.r[row] = hinge(v) / kFloorSlack;
            if (e.derivatives && v > 0)
            {
                out.J.row(row) = -Jp->row(2) / kFloorSlack;
                if (body)
                {
                    out.Jb.row(row) = -Jbp->row(2) / kFloorSlack;
                    if (lowest_is_ankle_height)
                        out.Jb.row(row) += e.body_jacobian->ankle_height / kFloorSlack;
                }
            }
            ++row;
        };
        for (int j = 0; j < JOINT_COUNT; ++j)
        {
            // A level foot has its sole on the floor when the ankle is at its height.
            const bool ankle = j == JOINT_L_ANKLE || j == JOINT_R_ANKLE;
            const double lowest = ankle ? e.body.ankle_height : 0.0;
            const bool active = posed.position(j).z() < lowest;
            if (e.derivatives && active)
                posed.pointJacobian(j, posed.position(j), nullptr, J, Jb);
            bound(posed.position(j).z(), lowest, &J, &Jb, ankle);
        }
        const KeyframePoint& head = e.features[FEATURE_HEAD];
        bound(head.position.z(), 0.0, &head.J, &head.Jb, false);
        const BodyTable& table = posedTable(e);
        for (int wrist : {JOINT_L_WRIST, JOINT_R_WRIST})
        {
            const Vec3 tip = posed.position(wrist) + posed.rotation(wrist) * table.end_site[wrist];
            if (e.derivatives && tip.z() < 0)
                posed.pointJacobian(wrist, tip, body ? &e.body_jacobian->end_site[wrist] : nullptr, J, Jb);
            bound(tip.z(), 0.0, &J, &Jb, false);
        }
        for (int side = 0; side < 2; ++side)
        {
            // The foot as it will be levelled: where the ankle's limits do not let it be level, toe or heel dips.
            const int knee = side ? JOINT_R_KNEE : JOINT_L_KNEE, ankle = side ? JOINT_R_ANKLE : JOINT_L_ANKLE;
            Mat3 world_R_foot, T;
            const bool levelled = levelledFoot(limits_.joints[ankle], posed.rotation(knee), world_R_foot, T);
            if (!levelled)
                world_R_foot = posed.rotation(ankle);  // no heading: the foot keeps its own rotation
            const Vec3 offsets[2] = {table.end_site[ankle], side ? table.r_heel : table.l_heel};
            const PointBodyJacobian* local[2] = {body ? &e.body_jacobian->end_site[ankle] : nullptr,
                                                 body ? &e.body_jacobian->heel : nullptr};
            for (int i = 0; i < 2; ++i)
            {
                const Vec3 arm = world_R_foot * offsets[i];
                const Vec3 point = posed.position(ankle) + arm;
                if (e.derivatives && point.z() < 0)
                {
                    posed.pointJacobian(ankle, posed.position(ankle), nullptr, J, Jb);
                    if (levelled)
                    {
                        // The foot turns as the knee's frame does, through the levelling: T of its turn.
                        PointJacobian W;
                        posed.frameJacobian(knee, W);
                        J.noalias() += skew(arm).transpose() * (T * W);
                    }
                    else
                    {
                        PointBodyJacobian unused;
                        PointJacobian Ja;
                        posed.pointJacobian(ankle, point, nullptr, Ja, unused);
                        J = Ja;
                    }
                    if (body)
                        Jb.noalias() += world_R_foot * *local[i];
                }
                bound(point.z(), 0.0, &J, &Jb, false);
            }
        }
        CV_DbgAssert(row == rows());
    }

private:
    static const BodyTable& posedTable(const KeyframeEvaluation& e) { return e.posed.table(); }

    const JointLimits& limits_;
};

}  // namespace

std::unique_ptr<KeyframeTerm> makeFloorTerm(const JointLimits& limits)
{
    return std::unique_ptr<KeyframeTerm>(new FloorTerm(limits));
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
