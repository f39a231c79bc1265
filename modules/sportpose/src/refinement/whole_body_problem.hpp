// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: the whole-body refinement's least-squares problem, assembled from its terms, and its damped
// Gauss-Newton step on the sparse structure (per-key-frame blocks, neighbours through the motion priors, the body).
#ifndef OPENCV_SPORTPOSE_FIT_WHOLE_BODY_PROBLEM_HPP
#define OPENCV_SPORTPOSE_FIT_WHOLE_BODY_PROBLEM_HPP

#include <memory>
#include <vector>

#include "refinement/whole_body_refinement.hpp"
#include "refinement/sequence_terms.hpp"
#include "refinement/terms.hpp"

namespace cv {
namespace sportpose {
namespace detail {

class WholeBodyProblem
{
public:
    WholeBodyProblem(const std::vector<WholeBodyKeyframe>& kfs, const BodyDimensions& body, const JointLimits& limits,
                     const WholeBodyOptions& options);

    //! The state of the key-frames' poses and the body as given.
    RefinementState start() const;
    //! The body of parameters @p p (the given body when it is held).
    BodyDimensions bodyOf(const Eigen::VectorXd& p) const;
    //! RefinementState::prior_trunk at @p s (nothing without a pose prior).
    void holdPriorTrunk(RefinementState& s) const;
    //! Key-frame @p k's pose at @p s.
    BodyPose poseOf(const RefinementState& s, size_t k) const;
    //! Half the sum of squared residuals at @p s.
    double cost(const RefinementState& s) const;

    /** The Gauss–Newton terms at a state: per key-frame its own residuals' J^T J, J^T J_body and J^T r, and the
    body's; and the shared unknowns' system they make with the motion priors. */
    struct Linearisation
    {
        std::vector<Eigen::MatrixXd> B, E;  // per key-frame: J_k^T J_k, J_k^T J_kb
        std::vector<Eigen::MatrixXd> W;     // per key-frame: its own unknowns' coupling to the shared ones
        std::vector<Eigen::VectorXd> g;     // per key-frame: J_k^T r_k
        Eigen::MatrixXd C;                  // body: sum J_kb^T J_kb + J_b^T J_b
        Eigen::VectorXd g_body;
        //! The normal equations of the shared unknowns before damping and before the own unknowns are eliminated:
        //! the same for every damped step from this state.
        ReducedSystem shared;
    };
    Linearisation linearise(const RefinementState& s) const;

    /** The state after the step damped by @p lambda; false when the damped system cannot be solved. Each key-frame's
    own unknowns are eliminated first (Schur complement): what is solved is the body and, per key-frame, the
    unknowns a motion prior shares with its neighbours (the root position; with the trunk's motion prior also the
    root's rotation and the spine's and clavicles' coordinates: PoseLayout::trunkCount()), a sparse system whose
    factorisation costs about linearly in the key-frames. */
    bool step(const RefinementState& s, const Linearisation& L, double lambda, RefinementState& next) const;

private:
    // The trunk motion prior's points of every key-frame and their derivatives (by the shared unknowns, the body).
    struct TrunkLinearisation
    {
        std::vector<TrunkMotionTerm::Points> P;
        std::vector<Eigen::MatrixXd> D, Db;
    };
    // Linearisation::shared at @p s, from the rest of @p L and the trunk's points.
    ReducedSystem sharedNormalEquations(const RefinementState& s, const Linearisation& L,
                                        const TrunkLinearisation& trunk) const;

    struct Keyframe
    {
        Keyframe(const WholeBodyKeyframe& kf) : view(*kf.marks, kf.camera) {}
        KeyframeView view;
        PoseQ base;  // the start: the rotations of the joints that are not posed
        std::vector<std::unique_ptr<KeyframeTerm> > terms;
        int rows = 0;
    };

    // Residuals of key-frame k at s.x[k] and @p body, and with @p J (rows x n) and @p Jb (rows x nb) their
    // derivatives; @p posed is left with the key-frame's kinematics.
    void evaluate(const RefinementState& s, size_t k, const BodyTable& table, const BodyDimensions& body,
                  const BodyJacobian* bj, Eigen::VectorXd& r, Eigen::MatrixXd* J, Eigen::MatrixXd* Jb,
                  PosedBody& posed) const;
    int bodyCount() const { return options_.fit_body ? body_prior_.shape().count() : 0; }

    const JointLimits& limits_;
    WholeBodyOptions options_;
    BodyDimensions fixed_body_;
    PoseLayout layout_;
    std::vector<std::unique_ptr<Keyframe> > keyframes_;
    std::vector<BodyPose> starts_;
    BodyPriorTerm body_prior_;
    RootMotionTerm root_motion_;
    RootAnchorTerm root_anchors_;
    TrunkMotionTerm trunk_motion_;
    int stride_ = 3;  // the shared unknowns of each key-frame in the reduced system
};

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
