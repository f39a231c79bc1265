// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: a term of the whole-body refinement's least squares over one key-frame, and what it is evaluated on.
#ifndef OPENCV_SPORTPOSE_FIT_KEYFRAME_TERM_HPP
#define OPENCV_SPORTPOSE_FIT_KEYFRAME_TERM_HPP

#include <array>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "opencv2/sportpose/camera.hpp"
#include "opencv2/sportpose/scene.hpp"
#include "refinement/posed_body.hpp"

namespace cv {
namespace sportpose {
namespace detail {

//! What a key-frame's terms read that does not change while it is refined: its marks and its camera.
struct KeyframeView
{
    KeyframeView(const ScenePlayerKeyframe& marks, const PinholeCamera& camera);

    const ScenePlayerKeyframe& marks;
    PinholeCamera camera;
    Mat3 camera_R_world;
    Vec3 camera_t;
    Vec3 eye;                                //!< the camera centre, world
    std::array<Vec3, FEATURE_COUNT> rays;    //!< unit line of sight of each marked key-point (zero elsewhere)
};

/** One evaluation of a key-frame: its kinematics at the current parameters and body, the posing features and,
when derivatives are wanted, each feature's Jacobians (by the key-frame's parameters and by the body's). */
struct KeyframePoint
{
    Vec3 position;
    PointJacobian J;
    PointBodyJacobian Jb;
};

struct KeyframeEvaluation
{
    const PosedBody& posed;
    const BodyDimensions& body;
    const BodyJacobian* body_jacobian;  //!< null: the body is held
    const Eigen::VectorXd& x;           //!< the key-frame's parameters (PoseLayout)
    bool derivatives;
    /** The posing features of the trunk the pose prior judges the limbs against (the pose at the last
    linearisation); null or empty: the pose's own. */
    const std::vector<Vec3d>* held_trunk = nullptr;
    std::array<KeyframePoint, FEATURE_COUNT> features;  //!< Jacobians only with `derivatives`

    KeyframeEvaluation(const PosedBody& posed, const BodyDimensions& body, const BodyJacobian* body_jacobian,
                       const Eigen::VectorXd& x, bool derivatives, const std::vector<Vec3d>* held_trunk = nullptr);
    int parameterCount() const { return posed.parameterCount(); }
    int bodyParameterCount() const { return posed.bodyParameterCount(); }
};

/** Where a term writes: its residuals and, with derivatives, their rows of the key-frame's Jacobians by its own
parameters (J) and by the body's (Jb). The rows come zeroed. */
struct TermRows
{
    double* r;
    Eigen::Ref<Eigen::MatrixXd> J;
    Eigen::Ref<Eigen::MatrixXd> Jb;
};

/** A term of one key-frame: a fixed number of residual rows (declared when it is made, from the marks), their
values and analytic derivatives. */
class KeyframeTerm
{
public:
    virtual ~KeyframeTerm() = default;
    virtual int rows() const = 0;
    //! Writes rows() residuals into @p out.r, and with e.derivatives their Jacobian rows.
    virtual void evaluate(const KeyframeEvaluation& e, TermRows& out) const = 0;
};

//! Hinge: x where positive, else 0 (a one-sided bound as a residual).
inline double hinge(double x) { return x > 0 ? x : 0.0; }

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
