// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: the whole-body refinement's terms that tie key-frames together (the motion priors, the root anchors)
// or hold the body (its priors), and the state they read.
#ifndef OPENCV_SPORTPOSE_FIT_SEQUENCE_TERMS_HPP
#define OPENCV_SPORTPOSE_FIT_SEQUENCE_TERMS_HPP

#include <vector>

#include <Eigen/Core>

#include "refinement/body_parameters.hpp"
#include "refinement/reduced_system.hpp"
#include "refinement/posed_body.hpp"

namespace cv {
namespace sportpose {
namespace detail {

//! The refinement's unknowns: every key-frame's parameters (PoseLayout) and root orientation, and the body's.
struct RefinementState
{
    std::vector<Eigen::VectorXd> x;
    std::vector<Mat3> world_R_pelvis;
    Eigen::VectorXd body;  //!< BodyParameters
    /** Per key-frame, with a pose prior: the posing features at the last linearisation, the trunk the prior judges
    the limbs against (KeyframeEvaluation::held_trunk). */
    std::vector<std::vector<Vec3d> > prior_trunk;
};

/** A motion prior's term at one key-frame between two others (in time order): the second divided difference of a
quantity over their times, as the three weights of their values, over the spread. */
struct AccelerationWeights
{
    int k[3];
    double c[3];
};

/** The terms at every key-frame between two others, for key-frames at @p frames (any order) and @p fps. The
spread is @p sigma at key-frames 0.2 s apart and grows as 1 / sqrt(time) for closer ones, as the mean of a
white-noise acceleration over that time does: a footstrike's 15 m/s^2 is real over 0.04 s and averages out over
0.2 s. None for sigma 0, and none at a key-frame whose neighbour shares its frame. */
std::vector<AccelerationWeights> accelerationWeights(const std::vector<int>& frames, double fps, double sigma);

/** The root's acceleration at each key-frame between two others under a Gaussian
(PlayerFitter::Params::root_acceleration_sigma): linear in the root positions, so its Gauss–Newton terms are
exact. */
class RootMotionTerm
{
public:
    RootMotionTerm(const std::vector<int>& frames, double fps, double sigma);
    double squaredNorm(const RefinementState& s) const;
    //! Adds J^T J and J^T r to @p S, whose key-frames' shared unknowns begin with the root position.
    void addNormalEquations(const RefinementState& s, ReducedSystem& S) const;

private:
    std::vector<AccelerationWeights> terms_;
};

//! Each held key-frame's root near a given point, under an isotropic Gaussian (WholeBodyKeyframe::root_anchor).
class RootAnchorTerm
{
public:
    //! @p sigma[k] > 0: key-frame k's root is held near @p at[k]; 0: not held.
    RootAnchorTerm(const std::vector<double>& sigma, const std::vector<Vec3>& at);
    double squaredNorm(const RefinementState& s) const;
    void addNormalEquations(const RefinementState& s, ReducedSystem& S) const;

private:
    struct Anchor
    {
        int k;
        double c;  // 1 / spread
        Vec3 at;
    };
    std::vector<Anchor> anchors_;
};

/** The acceleration of the trunk's points relative to the pelvis (the shoulders and hips: the trunk's turn, lean
and bend) at each key-frame between two others (PlayerFitter::Params::trunk_acceleration_sigma). Not the head,
which its neck turns on its own. */
class TrunkMotionTerm
{
public:
    static const int kPoints = 4;
    //! The points, relative to the pelvis, that the term follows.
    static const int kFeatures[kPoints];
    using Points = Eigen::Matrix<double, 3 * kPoints, 1>;

    TrunkMotionTerm(const std::vector<int>& frames, double fps, double sigma);
    bool empty() const { return terms_.empty(); }
    //! Key-frame @p posed's points (relative to the pelvis).
    static Points pointsOf(const PosedBody& posed);
    /** Their derivatives by the key-frame's first @p shared parameters (the root and the trunk's joints, which
    alone move them) and by the body. */
    static void jacobianOf(const PosedBody& posed, int shared, Eigen::MatrixXd& D, Eigen::MatrixXd& Db);
    double squaredNorm(const std::vector<Points>& points) const;
    /** Adds its Gauss–Newton terms to @p S (shared unknowns: @p D's columns per key-frame; body: @p Db's) at the
    key-frames' @p points. */
    void addNormalEquations(const std::vector<Points>& points, const std::vector<Eigen::MatrixXd>& D,
                            const std::vector<Eigen::MatrixXd>& Db, ReducedSystem& S) const;

private:
    std::vector<AccelerationWeights> terms_;
};

/** The body's priors: each free segment against its share of the stature, the stature parameter against the
body's own stature, and against the prior (the given or typical stature). */
class BodyPriorTerm
{
public:
    BodyPriorTerm(double stature, double stature_sigma, double limb_sigma, double trunk_sigma, double width_sigma);
    const BodyParameters& shape() const { return shape_; }
    int rows() const { return (int)shape_.free.size() + 2; }
    //! Residuals at parameters @p p (whose body is @p body); with @p J (rows() x p.size()), their Jacobian.
    void evaluate(const Eigen::VectorXd& p, const BodyDimensions& body, const BodyJacobian& bj, double* r,
                  Eigen::MatrixXd* J) const;

private:
    BodyParameters shape_;
    double log_stature_prior_, stature_sigma_;
    std::vector<double> proportion_sigmas_;
};

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
