// This file is part of sportpose, a module in the style of OpenCV contrib.
#ifndef OPENCV_SPORTPOSE_JOINT_LIMITS_HPP
#define OPENCV_SPORTPOSE_JOINT_LIMITS_HPP

#include <opencv2/core.hpp>

#include "opencv2/sportpose/body_model.hpp"

#include <vector>

namespace cv {
namespace sportpose {

//! @addtogroup sportpose
//! @{

/** @brief The feasible set of one joint's local rotation.

- BALL: swing–twist. The local rotation is decomposed as \f$q = S\,T\f$ with \f$T\f$ a rotation about the bone
  axis `axis` (twist, angle in `twist`) and \f$S\f$ a rotation about an axis perpendicular to it (swing). The
  swing's rotation vector \f$s = s_1 e_1 + s_2 e_2\f$ (\f$e_1\f$ = `swing_axis`, \f$e_2\f$ = `axis` x \f$e_1\f$)
  must lie in the elliptic cone made of four quarter-ellipses with semi-axes `swing1[1]` (s1 > 0), `-swing1[0]`
  (s1 < 0), `swing2[1]`, `-swing2[0]`: \f$(s_1/a_1)^2 + (s_2/a_2)^2 \le 1\f$. This is the swing-twist model of
  @cite Baerlocher2001 with an elliptic swing cone around the rest direction of the bone.
- HINGE: a rotation about `axis` by an angle in `twist` (flexion), nothing else.
- FREE: no limit (the root).
Angles in radians, axes unit vectors in the joint's rest frame (the parent frame).
*/
struct CV_EXPORTS_W_SIMPLE JointLimit
{
    //! The kind of joint.
    enum Type
    {
        FREE = 0,   //!< unconstrained
        BALL = 1,   //!< swing inside an elliptic cone, twist inside an interval
        HINGE = 2   //!< rotation about one axis inside an interval
    };
    CV_WRAP JointLimit();
    CV_PROP_RW int type;          //!< JointLimit::Type
    CV_PROP_RW Vec3d axis;        //!< BALL: bone (twist) axis; HINGE: hinge axis
    CV_PROP_RW Vec3d swing_axis;  //!< BALL: first swing axis e1, perpendicular to `axis`
    CV_PROP_RW Vec2d swing1;      //!< BALL: [min <= 0, max >= 0] of the swing component on e1, radians
    CV_PROP_RW Vec2d swing2;      //!< BALL: [min <= 0, max >= 0] of the swing component on e2, radians
    CV_PROP_RW Vec2d twist;       //!< BALL: twist interval; HINGE: angle interval, radians within [-pi, pi]

    //! A ball joint; see the class description. Throws when the axes are not perpendicular or a range is invalid.
    static JointLimit ball(const Vec3d& bone_axis, const Vec3d& swing_axis, const Vec2d& swing1,
                           const Vec2d& swing2, const Vec2d& twist);
    //! A hinge about @p axis with the angle inside @p angle_range.
    static JointLimit hinge(const Vec3d& axis, const Vec2d& angle_range);

    /** @brief Swing–twist coordinates of a rotation: (s1, s2, twist) for BALL; (0, 0, angle) plus the norm of the
    off-axis part in `s1` for HINGE; zeros for FREE. */
    Vec3d decompose(const Vec4d& q) const;
    //! The rotation of swing–twist coordinates (s1, s2, twist) (BALL), or of the angle `twist` (HINGE).
    Vec4d compose(const Vec3d& coordinates) const;
    /** @brief True when @p q lies in the feasible set, up to @p tolerance (radians; relative for the cone). */
    bool isFeasible(const Vec4d& q, double tolerance = 1e-9) const;
    /** @brief A feasible rotation near @p q: the swing scaled radially onto the cone, the twist clamped to the
    nearer end of its interval (on the circle). Idempotent: a feasible rotation is returned unchanged (up to
    round-off and the sign of the quaternion, which is made w >= 0). */
    Vec4d project(const Vec4d& q) const;
    /** @brief The same limit for the other side of the body: mirrored through the sagittal plane X = 0, so that a
    rotation (w, x, y, z) feasible here gives (w, x, -y, -z) feasible in the result. */
    JointLimit mirrored() const;

    //! Writes the limit (type name, axes, ranges) into an open FileStorage map.
    void write(FileStorage& fs) const;
    //! Reads a limit written by write(); throws for a malformed limit.
    void read(const FileNode& node);
};

/** @brief The joint limits of the whole body, one JointLimit per Joint (JOINT_PELVIS is FREE).

Default values (defaults()) are the ranges of motion of the American Academy of Orthopaedic Surgeons
@cite AAOS1965 for the limb joints, of Neumann @cite Neumann2010 for the sterno-clavicular joints and of White & Panjabi
@cite White1990 for the spine, split between our spine joints; doc/skeleton.md lists every value.
*/
struct CV_EXPORTS_W_SIMPLE JointLimits
{
    //! The default limits (see the class description).
    CV_WRAP JointLimits();
    CV_PROP_RW std::vector<JointLimit> joints;  //!< JOINT_COUNT limits, indexed by Joint

    //! The default limits.
    CV_WRAP static JointLimits defaults();
    //! The limit of one joint.
    CV_WRAP JointLimit limit(int joint) const;
    //! Replaces the limit of one joint.
    CV_WRAP void setLimit(int joint, const JointLimit& limit);
    //! Every local rotation of @p pose projected into its feasible set (the root is left as it is).
    CV_WRAP BodyPose project(const BodyPose& pose) const;
    //! True when every local rotation of @p pose is feasible up to @p tolerance.
    CV_WRAP bool isFeasible(const BodyPose& pose, double tolerance = 1e-9) const;

    //! Writes every joint's limit under its joint name into an open FileStorage map.
    void write(FileStorage& fs) const;
    //! Reads limits written by write(); a joint that is missing keeps its default.
    void read(const FileNode& node);
};

//! @brief Writes @p limits as a map named @p name.
CV_EXPORTS void write(FileStorage& fs, const String& name, const JointLimits& limits);
//! @brief Reads limits written by write(); an empty node yields @p default_value.
CV_EXPORTS void read(const FileNode& node, JointLimits& limits, const JointLimits& default_value = JointLimits());

//! @}

}  // namespace sportpose
}  // namespace cv

#endif
