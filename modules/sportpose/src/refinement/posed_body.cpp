// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "precomp.hpp"
#include "refinement/posed_body.hpp"

namespace cv {
namespace sportpose {
namespace detail {

const std::array<int, 14> kPosedJoints = {JOINT_LUMBAR,     JOINT_THORACIC,   JOINT_L_CLAVICLE, JOINT_R_CLAVICLE,
                                          JOINT_NECK,       JOINT_HEAD,       JOINT_L_SHOULDER, JOINT_L_ELBOW,
                                          JOINT_R_SHOULDER, JOINT_R_ELBOW,    JOINT_L_HIP,   JOINT_L_KNEE,
                                          JOINT_R_HIP,      JOINT_R_KNEE};

namespace {

Mat3 skew(const Vec3& v)
{
    Mat3 m;
    m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
    return m;
}

// Bit j of kAncestors[i]: joint j is joint i or one of its ancestors.
std::array<unsigned, JOINT_COUNT> ancestorMasks()
{
    std::array<unsigned, JOINT_COUNT> masks{};
    for (int j = 0; j < JOINT_COUNT; ++j)
        for (int k = j; k >= 0; k = kJointParent[k])
            masks[j] |= 1u << k;
    return masks;
}
const std::array<unsigned, JOINT_COUNT> kAncestors = ancestorMasks();

// The rest offsets as a function of the segment lengths are linear and homogeneous: their derivative by each length
// is the difference the length's unit step makes, the same at every body.
struct OffsetCoefficients
{
    std::vector<std::array<Vec3, JOINT_COUNT> > offset, end_site;  // per segment (segmentNames() order)
    std::vector<Vec3> heel;
    std::vector<double> stature, ankle_height;

    OffsetCoefficients()
    {
        const BodyDimensions base(1.0);
        const BodyTable table(base);
        const std::vector<double> lengths = base.toVector();
        for (size_t i = 0; i < lengths.size(); ++i)
        {
            std::vector<double> stepped = lengths;
            stepped[i] += 1.0;
            const BodyDimensions b = BodyDimensions::fromVector(stepped);
            const BodyTable t(b);
            std::array<Vec3, JOINT_COUNT> o, e;
            for (int j = 0; j < JOINT_COUNT; ++j)
            {
                o[j] = t.offset[j] - table.offset[j];
                e[j] = t.end_site[j] - table.end_site[j];
            }
            offset.push_back(o);
            end_site.push_back(e);
            heel.push_back(t.l_heel - table.l_heel);
            stature.push_back(b.stature() - base.stature());
            ankle_height.push_back(b.ankle_height - base.ankle_height);
        }
    }
};

const OffsetCoefficients& offsetCoefficients()
{
    static const OffsetCoefficients c;
    return c;
}

}  // namespace

Mat3 leftJacobian(const Vec3& w)
{
    const double a = w.norm();
    const Mat3 W = skew(w);
    if (a < 1e-6)
        return Mat3::Identity() + 0.5 * W + (1.0 / 6.0) * W * W;
    return Mat3::Identity() + ((1 - std::cos(a)) / (a * a)) * W + ((a - std::sin(a)) / (a * a * a)) * W * W;
}

PoseLayout::PoseLayout(const JointLimits& limits)
{
    CV_Assert(limits.joints.size() == (size_t)JOINT_COUNT);
    block_of_.fill(-1);
    int offset = 6;
    for (size_t i = 0; i < kPosedJoints.size(); ++i)
    {
        const int j = kPosedJoints[i];
        const int type = limits.joints[j].type;
        CV_Assert(type == JointLimit::BALL || type == JointLimit::HINGE);
        const int size = type == JointLimit::BALL ? 3 : 1;
        block_of_[j] = (int)blocks_.size();
        blocks_.push_back({j, type, offset, size});
        offset += size;
        if ((int)i + 1 == kPosedShoulderJoints)
            trunk_count_ = offset;
    }
    count_ = offset;
    CV_Assert(count_ <= kMaxPoseParameters);
}

Eigen::VectorXd PoseLayout::parametersOf(const BodyPose& pose, const JointLimits& limits) const
{
    Eigen::VectorXd x(count_);
    for (int i = 0; i < 3; ++i)
        x[i] = pose.root_position[i], x[3 + i] = 0;
    for (const Block& b : blocks_)
    {
        const Vec3d c = limits.joints[b.joint].decompose(pose.rotation(b.joint));
        if (b.type == JointLimit::BALL)
            x[b.offset] = c[0], x[b.offset + 1] = c[1], x[b.offset + 2] = c[2];
        else
            x[b.offset] = c[2];
    }
    return x;
}

PoseQ PoseLayout::poseOf(const Eigen::VectorXd& x, const Mat3& world_R_pelvis, const PoseQ& base,
                         const JointLimits& limits) const
{
    PoseQ pose = base;
    pose.root = x.head<3>();
    pose.q[JOINT_PELVIS] = Quat(expRotation(x.segment<3>(3)).toRotationMatrix() * world_R_pelvis).normalized();
    for (const Block& b : blocks_)
    {
        const Vec3d c = b.type == JointLimit::BALL ? Vec3d(x[b.offset], x[b.offset + 1], x[b.offset + 2])
                                                   : Vec3d(0, 0, x[b.offset]);
        pose.q[b.joint] = toQuat(limits.joints[b.joint].compose(c));
    }
    return pose;
}

BodyJacobian::BodyJacobian(const BodyParameters& shape, const BodyDimensions& body) : count(shape.count())
{
    CV_Assert(count <= kMaxBodyParameters);
    const OffsetCoefficients& c = offsetCoefficients();
    const std::vector<double> lengths = body.toVector();
    // d length / d parameter: a free segment is the exponential of its own parameter; the others follow the stature.
    std::vector<int> parameter_of(lengths.size(), count - 1);
    for (size_t i = 0; i < shape.free.size(); ++i)
        parameter_of[shape.free[i]] = (int)i;
    for (int j = 0; j < JOINT_COUNT; ++j)
    {
        offset[j].setZero(3, count);
        end_site[j].setZero(3, count);
    }
    heel.setZero(3, count);
    ankle_height.setZero(count);
    log_stature.setZero(count);
    for (size_t s = 0; s < lengths.size(); ++s)
    {
        const int p = parameter_of[s];
        const double dl = lengths[s];  // d exp(q) / dq
        for (int j = 0; j < JOINT_COUNT; ++j)
        {
            offset[j].col(p) += dl * c.offset[s][j];
            end_site[j].col(p) += dl * c.end_site[s][j];
        }
        heel.col(p) += dl * c.heel[s];
        ankle_height[p] += dl * c.ankle_height[s];
        log_stature[p] += dl * c.stature[s] / body.stature();
    }
}

void PosedBody::compute(const PoseLayout& layout, const JointLimits& limits, const BodyTable& table,
                        const Eigen::VectorXd& x, const Mat3& world_R_pelvis, const PoseQ& base,
                        const BodyJacobian* body_jacobian, bool derivatives)
{
    table_ = &table;
    body_jacobian_ = body_jacobian;
    n_ = layout.count();
    nb_ = body_jacobian ? body_jacobian->count : 0;
    const PoseQ pose = layout.poseOf(x, world_R_pelvis, base, limits);
    forward(table, pose, kin_);
    if (!derivatives)
        return;
    axes_.setZero(3, n_);
    // The root's rotation Exp(d) R0: the world axes of d are the left Jacobian's columns.
    const Mat3 Jl_root = leftJacobian(x.segment<3>(3));
    for (int i = 0; i < 3; ++i)
    {
        axes_.col(3 + i) = Jl_root.col(i);
        pivot_[3 + i] = JOINT_PELVIS;
    }
    for (const PoseLayout::Block& b : layout.blocks())
    {
        const JointLimit& l = limits.joints[b.joint];
        const Mat3& world_R_parent = kin_.R[kJointParent[b.joint]];
        const Vec3 d = toVec(l.axis).normalized();
        if (b.type == JointLimit::HINGE)
            axes_.col(b.offset) = world_R_parent * d;
        else
        {
            // C = Exp(s) Exp(t d), s = c1 e1 + c2 e2: dC C^T is [J_l(s) e_i]x for the swing, [Exp(s) d]x for the twist.
            const Vec3 e1 = toVec(l.swing_axis).normalized(), e2 = d.cross(e1);
            const Vec3 s = x[b.offset] * e1 + x[b.offset + 1] * e2;
            const Mat3 Jl = leftJacobian(s);
            axes_.col(b.offset) = world_R_parent * (Jl * e1);
            axes_.col(b.offset + 1) = world_R_parent * (Jl * e2);
            axes_.col(b.offset + 2) = world_R_parent * (expRotation(s) * d);
        }
        for (int k = 0; k < b.size; ++k)
            pivot_[b.offset + k] = b.joint;
    }
    if (nb_ > 0)
    {
        centre_body_[JOINT_PELVIS].setZero(3, nb_);
        for (int j = 1; j < JOINT_COUNT; ++j)
        {
            const int parent = kJointParent[j];
            centre_body_[j] = centre_body_[parent] + kin_.R[parent] * body_jacobian->offset[j];
        }
    }
}

Vec3 PosedBody::feature(int f) const
{
    return featurePosition(*table_, kin_, f);
}

void PosedBody::pointJacobian(int joint, const Vec3& point, const PointBodyJacobian* local_body, PointJacobian& J,
                              PointBodyJacobian& Jb) const
{
    J.setZero(3, n_);
    J.leftCols<3>().setIdentity();
    const unsigned ancestors = kAncestors[joint];
    for (int k = 3; k < n_; ++k)
    {
        const int pivot = pivot_[k];
        if (!(ancestors >> pivot & 1u))
            continue;
        J.col(k) = axes_.col(k).cross(point - kin_.p[pivot]);
    }
    if (nb_ > 0)
    {
        Jb = centre_body_[joint];
        if (local_body)
            Jb.noalias() += kin_.R[joint] * *local_body;
    }
    else
        Jb.resize(3, 0);
}

void PosedBody::frameJacobian(int joint, PointJacobian& W) const
{
    W.setZero(3, n_);
    const unsigned ancestors = kAncestors[joint];
    for (int k = 3; k < n_; ++k)
        if (ancestors >> pivot_[k] & 1u)
            W.col(k) = axes_.col(k);
}

void PosedBody::featureJacobian(int f, PointJacobian& J, PointBodyJacobian& Jb) const
{
    if (f == FEATURE_HEAD)
        pointJacobian(JOINT_HEAD, feature(f), body_jacobian_ ? &body_jacobian_->end_site[JOINT_HEAD] : nullptr, J, Jb);
    else
        pointJacobian(posingFeatureJoint(f), feature(f), nullptr, J, Jb);
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
