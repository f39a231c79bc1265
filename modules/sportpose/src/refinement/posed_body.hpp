// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: one key-frame's pose as least-squares parameters, its forward kinematics, and the analytic
// derivatives of any point of the body by those parameters and by the body's dimensions.
#ifndef OPENCV_SPORTPOSE_FIT_POSED_BODY_HPP
#define OPENCV_SPORTPOSE_FIT_POSED_BODY_HPP

#include <array>
#include <vector>

#include <Eigen/Core>

#include "opencv2/sportpose/body_model.hpp"
#include "opencv2/sportpose/joint_limits.hpp"
#include "refinement/body_parameters.hpp"
#include "skeleton_internal.hpp"

namespace cv {
namespace sportpose {
namespace detail {

//! Parameters of one key-frame at most: root position and rotation, 10 ball joints and 4 hinges.
const int kMaxPoseParameters = 6 + 3 * 10 + 4;
//! Body parameters at most (BodyParameters::count()).
const int kMaxBodyParameters = 20;

using PointJacobian = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxPoseParameters>;
using PointBodyJacobian = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxBodyParameters>;

/** Where a key-frame's parameters sit: the root position (3), a rotation of the root applied on the left of its
orientation (3, zero at every linearisation), then the swing–twist coordinates of each posed joint (3 for a ball
joint, 1 for a hinge; JointLimit::decompose()). The posed joints are those whose rotation moves a posing feature,
the trunk's first (kPosedJoints): the wrists and ankles move only the hands and feet, which no feature sees. */
class PoseLayout
{
public:
    struct Block
    {
        int joint;
        int type;    //!< JointLimit::BALL or HINGE
        int offset;  //!< of its first coordinate among the key-frame's parameters
        int size;    //!< 3 or 1
    };

    explicit PoseLayout(const JointLimits& limits);

    const std::vector<Block>& blocks() const { return blocks_; }
    int count() const { return count_; }
    //! The root's 6 and the spine's and clavicles' coordinates: the parameters that move the trunk's shoulders and
    //! hips (TrunkMotionTerm's points), first.
    int trunkCount() const { return trunk_count_; }
    //! The block of @p joint, or -1 when it is not posed.
    int blockOf(int joint) const { return block_of_[joint]; }

    //! The parameters of @p pose (root rotation increment zero).
    Eigen::VectorXd parametersOf(const BodyPose& pose, const JointLimits& limits) const;
    //! The internal pose of parameters @p x about @p world_R_pelvis; the joints not posed from @p base.
    PoseQ poseOf(const Eigen::VectorXd& x, const Mat3& world_R_pelvis, const PoseQ& base,
                 const JointLimits& limits) const;

private:
    std::vector<Block> blocks_;
    std::array<int, JOINT_COUNT> block_of_;
    int count_ = 0, trunk_count_ = 0;
};

//! The posed joints (PoseLayout): the spine and clavicles first, then the neck and head, then the limbs.
extern const std::array<int, 14> kPosedJoints;
/** How many of kPosedJoints move the shoulders and hips relative to the pelvis (the spine and the clavicles; the
neck and head hang beside them): the trunk motion prior's unknowns, shared between neighbouring key-frames. */
const int kPosedShoulderJoints = 4;

/** The derivatives of the body's rest offsets by the body parameters (BodyParameters: free log-lengths, then the
log-stature) at a body. The offsets are linear in the lengths, and each length the exponential of its parameter
(the hand and foot follow the stature), so these are exact. */
struct BodyJacobian
{
    BodyJacobian() = default;
    BodyJacobian(const BodyParameters& shape, const BodyDimensions& body);

    int count = 0;  //!< body parameters (0: the body is held)
    std::array<PointBodyJacobian, JOINT_COUNT> offset;    //!< of BodyTable::offset
    std::array<PointBodyJacobian, JOINT_COUNT> end_site;  //!< of BodyTable::end_site
    PointBodyJacobian heel;                               //!< of BodyTable::l_heel (and r_heel)
    Eigen::Matrix<double, 1, Eigen::Dynamic, Eigen::RowMajor, 1, kMaxBodyParameters> ankle_height;
    //! d log(BodyDimensions::stature()) by each parameter
    Eigen::Matrix<double, 1, Eigen::Dynamic, Eigen::RowMajor, 1, kMaxBodyParameters> log_stature;
};

/** A key-frame's forward kinematics at its parameters, with what the derivatives need: for each rotation
parameter its world axis and the joint it turns about; for each joint the derivative of its centre by the body
parameters. */
class PosedBody
{
public:
    /** Forward kinematics of parameters @p x (PoseLayout) about @p world_R_pelvis, the joints not posed from
    @p base. @p body_jacobian: the body's derivatives, or null where none are wanted (the pose's are then still
    made when @p derivatives). */
    void compute(const PoseLayout& layout, const JointLimits& limits, const BodyTable& table,
                 const Eigen::VectorXd& x, const Mat3& world_R_pelvis, const PoseQ& base,
                 const BodyJacobian* body_jacobian, bool derivatives);

    const Vec3& position(int joint) const { return kin_.p[joint]; }
    const Mat3& rotation(int joint) const { return kin_.R[joint]; }
    const Kin& kinematics() const { return kin_; }
    //! The body's rest offsets the kinematics were computed with.
    const BodyTable& table() const { return *table_; }
    //! The world position of a posing feature.
    Vec3 feature(int f) const;
    int parameterCount() const { return n_; }
    int bodyParameterCount() const { return nb_; }

    /** The derivatives of world point @p point, fixed to @p joint's frame, by the key-frame's parameters (3 x
    parameterCount()) and by the body's (3 x bodyParameterCount()). @p local_body: the derivative of the point's
    offset in the joint's frame by the body parameters (null: the joint centre or an offset the body does not
    scale). Only after compute() with derivatives. */
    void pointJacobian(int joint, const Vec3& point, const PointBodyJacobian* local_body, PointJacobian& J,
                       PointBodyJacobian& Jb) const;
    //! The same for posing feature @p f.
    void featureJacobian(int f, PointJacobian& J, PointBodyJacobian& Jb) const;
    /** The world angular velocity of @p joint's frame by each of the key-frame's parameters (3 x
    parameterCount(): zero for the root position and for the rotations that do not turn it). */
    void frameJacobian(int joint, PointJacobian& W) const;

private:
    const BodyJacobian* body_jacobian_ = nullptr;
    const BodyTable* table_ = nullptr;
    Kin kin_;
    int n_ = 0, nb_ = 0;
    // Per parameter from the 4th: its world rotation axis and the joint it turns about.
    Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxPoseParameters> axes_;
    std::array<int, kMaxPoseParameters> pivot_{};
    std::array<PointBodyJacobian, JOINT_COUNT> centre_body_;  // d position(j) / d body
};

//! The left Jacobian of SO(3) at rotation vector @p w: d Exp(w + e) = Exp(J_l(w) e) Exp(w) to first order.
Mat3 leftJacobian(const Vec3& w);

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
