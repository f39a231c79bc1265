// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "precomp.hpp"
#include "whole_body_refinement.hpp"
#include "body_parameters.hpp"
#include "contact_stance.hpp"
#include "player_marks.hpp"
#include "reduced_system.hpp"
#include "upright_prior.hpp"

#include <Eigen/Dense>

#include "opencv2/sportpose/interpolation.hpp"

namespace cv {
namespace sportpose {
namespace detail {

bool levelFootRotation(const Matx33d& world_R_knee, Vec4d& knee_R_ankle)
{
    const Vec3d forward = world_R_knee * Vec3d(0, 1, 0);
    if (std::hypot(forward[0], forward[1]) < 1e-6)
        return false;
    const double heading = std::atan2(-forward[0], forward[1]);
    Matx33d world_R_foot;
    Rodrigues(Vec3d(0, 0, heading), world_R_foot);
    Vec3d local;
    Rodrigues(Matx33d(world_R_knee.t() * world_R_foot), local);
    knee_R_ankle = quaternionFromRvec(local);
    return true;
}

namespace {

// The joints whose rotation moves a posing feature. The wrists and ankles move only the hands and feet, which
// nothing sees (the feet are levelled after). The trunk's joints come first (kTrunkJointCount): with the trunk's
// motion prior their coordinates are shared between key-frames in the normal equations.
const int kPosedJoints[] = {JOINT_LUMBAR,     JOINT_THORACIC, JOINT_NECK,       JOINT_HEAD,       JOINT_L_CLAVICLE,
                            JOINT_R_CLAVICLE, JOINT_L_SHOULDER, JOINT_L_ELBOW,  JOINT_R_SHOULDER, JOINT_R_ELBOW,
                            JOINT_L_HIP,      JOINT_L_KNEE,   JOINT_R_HIP,      JOINT_R_KNEE};
const int kTrunkJointCount = 6;
// The trunk's points that its motion prior follows, relative to the pelvis (what the trunk's turn, lean and bend
// move). Not the head, which its neck turns on its own: with it, CMU subject 13's jumps came out up to 9 mm worse
// (rr-MPJPE of three seeds 55.7 against 54.8 mm without; doc/accuracy.md, session 14).
const int kTrunkPoints[] = {FEATURE_L_SHOULDER, FEATURE_R_SHOULDER, FEATURE_L_HIP, FEATURE_R_HIP};
const int kTrunkPointCount = 4;

const int kPriorEnds[4] = {FEATURE_L_WRIST, FEATURE_R_WRIST, FEATURE_L_ANKLE, FEATURE_R_ANKLE};
const int kPriorMids[4] = {FEATURE_L_ELBOW, FEATURE_R_ELBOW, FEATURE_L_KNEE, FEATURE_R_KNEE};
const int kPriorRoots[4] = {FEATURE_L_SHOULDER, FEATURE_R_SHOULDER, FEATURE_L_HIP, FEATURE_R_HIP};

// Scales of the penalties: how far a one-sided bound may be overstepped for one unit of residual. The band and
// the priors were chosen on six clips of the motion-capture evaluation (doc/accuracy.md, "Whole-body refinement").
const double kHintSlack = 0.02;        // m along the line of sight
const double kContactBand = 0.03;      // m above the contact height
const double kContactSlack = 0.01;     // m
const double kFloorSlack = 0.005;      // m
const double kLimitSlack = 0.01;       // rad (twist, hinge), relative (swing cone)
const double kSpinePriorSigma = 0.2;   // rad, lumbar, thoracic and clavicles, towards the start
const double kNeckPriorSigma = 0.2;    // rad, neck and head
const double kLimbPriorSigma = 0.8;    // rad, shoulders, elbows, hips and knees
const double kBehindCamera = 1e3;      // the residual of a mark whose joint is behind the camera

double hinge(double x) { return x > 0 ? x : 0.0; }

// The parameters of one key-frame: root position, a rotation increment of the root (applied on the left of its
// current orientation, so it is zero at every linearisation), then each posed joint's limit coordinates.
struct Block
{
    int joint;
    int type;    // JointLimit::BALL or HINGE
    int offset;  // into the key-frame's parameters
};

class KeyframeModel
{
public:
    KeyframeModel(const WholeBodyKeyframe& kf, const JointLimits& limits, const WholeBodyOptions& o)
        : kf_(kf), limits_(limits), hint_margin_(o.hint_margin), same_depth_tolerance_(o.same_depth_tolerance),
          sin_upright_sigma_(o.upright_sigma > 0 ? std::sin(o.upright_sigma) : 0.0),
          hip_twist_sigma_(o.hip_twist_sigma), shoulder_twist_sigma_(o.shoulder_twist_sigma),
          pose_prior_(o.pose_prior_weight > 0 ? o.pose_prior : nullptr), pose_prior_weight_(o.pose_prior_weight)
    {
        int offset = 6;
        for (int j : kPosedJoints)
        {
            const int type = limits.joints[j].type;
            CV_Assert(type == JointLimit::BALL || type == JointLimit::HINGE);
            blocks_.push_back({j, type, offset});
            offset += type == JointLimit::BALL ? 3 : 1;
        }
        n_params_ = offset;
        n_trunk_params_ = blocks_[kTrunkJointCount].offset;
        const ScenePlayerKeyframe& m = *kf.marks;
        for (int f = 0; f < FEATURE_COUNT; ++f)
        {
            if (!m.marked[f])
                continue;
            n_residuals_ += 2;
            if (m.depth_hints[f] != 0 && depthHintParent(f) >= 0)
                ++n_residuals_;
            if (m.isSameDepth(f) && depthHintParent(f) >= 0)
                ++n_residuals_;
            if (m.contacts[f])
                ++n_residuals_;
        }
        prior_row_ = n_residuals_ + JOINT_COUNT + 1 + (sin_upright_sigma_ > 0 ? 2 : 0);  // see residuals()
        n_residuals_ += JOINT_COUNT + 3 + 4;  // the floor: every joint, the head centre, hand tips, toes and heels
        if (sin_upright_sigma_ > 0)
            n_residuals_ += 2;
        if (pose_prior_)
            n_residuals_ += 4;
        else
            prior_row_ = -1;
        for (const Block& b : blocks_)
            n_residuals_ += b.type == JointLimit::BALL ? 2 + 3 : 1 + 1;  // limits, then the priors
        eye_ = kf.camera.position();
        camera_R_world_ = kf.camera.R();  // PinholeCamera::project() would rebuild it from rvec for every point
        // The prior pulls towards the start (the paper's sequential fit): where the marks do not tell, the pose
        // stays as that fit left it; exact marks keep an exact start.
        prior_centre_ = parametersOf(kf.pose);
        for (int f = 0; f < FEATURE_COUNT; ++f)
            rays_[f] = m.marked[f] ? kf.camera.rayDirection(m.keypoints[f]) : Vec3d();
        // The pose prior weighs a limb only where one of its joints is open (no depth hint, no same-depth mark), as
        // in the choice of roots: where the user told every side, the term only bends the limb off the marks
        // (goal setting, seed 1: rr-MPJPE 46.4 -> 48.9 mm with it on every limb, unchanged so).
        // A hint the pose prior guessed (PlayerFitter::Params::pose_prior_hints) leaves its joint open: the term
        // judges the limb again as it moves (WholeBodyKeyframe::told).
        const ScenePlayerKeyframe& told = kf.told ? *kf.told : m;
        for (int l = 0; l < 4; ++l)
            prior_open_[l] = sideLeftOpen(told, kPriorMids[l]) || sideLeftOpen(told, kPriorEnds[l]);
    }

    int parameterCount() const { return n_params_; }
    //! The root's 6 and the trunk joints' coordinates: the parameters that move the trunk's points (the first).
    int trunkParameterCount() const { return n_trunk_params_; }
    int residualCount() const { return n_residuals_; }

    //! The parameters of a pose: root position, zero increment, limit coordinates.
    Eigen::VectorXd parametersOf(const BodyPose& pose) const
    {
        Eigen::VectorXd x(n_params_);
        for (int i = 0; i < 3; ++i)
            x[i] = pose.root_position[i], x[3 + i] = 0;
        for (const Block& b : blocks_)
        {
            const Vec3d c = limits_.joints[b.joint].decompose(pose.rotation(b.joint));
            if (b.type == JointLimit::BALL)
                x[b.offset] = c[0], x[b.offset + 1] = c[1], x[b.offset + 2] = c[2];
            else
                x[b.offset] = c[2];
        }
        return x;
    }

    //! The pose of parameters @p x about the root orientation @p world_R_pelvis; other joints from @p base.
    BodyPose poseOf(const Eigen::VectorXd& x, const Matx33d& world_R_pelvis, const BodyPose& base) const
    {
        BodyPose pose = base;
        if (pose.rotations.empty())
            pose.setRotation(JOINT_PELVIS, Vec4d(1, 0, 0, 0));
        pose.root_position = Vec3d(x[0], x[1], x[2]);
        Matx33d increment;
        Rodrigues(Vec3d(x[3], x[4], x[5]), increment);
        Vec3d rvec;
        Rodrigues(Matx33d(increment * world_R_pelvis), rvec);
        pose.setRootOrientation(quaternionFromRvec(rvec));
        for (const Block& b : blocks_)
        {
            const Vec3d c = b.type == JointLimit::BALL ? Vec3d(x[b.offset], x[b.offset + 1], x[b.offset + 2])
                                                       : Vec3d(0, 0, x[b.offset]);
            pose.setRotation(b.joint, limits_.joints[b.joint].compose(c));
        }
        return pose;
    }

    /** All residuals of this key-frame for @p pose (its coordinates @p x) and @p body. @p prior_trunk: the posing
    features whose trunk (pelvis, hips, shoulders) the pose prior judges the limbs' directions against (State::
    prior_trunk); null or empty: the pose's own. */
    void residuals(const Eigen::VectorXd& x, const BodyPose& pose, const BodyDimensions& body, double sigma_px,
                   double* r, const std::vector<Vec3d>* prior_trunk = nullptr) const
    {
        const ScenePlayerKeyframe& m = *kf_.marks;
        const BodyKinematics kin = forwardKinematics(body, pose);
        int row = 0;
        for (int f = 0; f < FEATURE_COUNT; ++f)
        {
            if (!m.marked[f])
                continue;
            const Vec3d& p = kin.features[f];
            const Vec3d in_camera = camera_R_world_ * p + kf_.camera.tvec;
            if (in_camera[2] > 1e-3)
            {
                const PinholeCamera& c = kf_.camera;
                r[row++] = (c.fx * in_camera[0] / in_camera[2] + c.cx - m.keypoints[f].x) / sigma_px;
                r[row++] = (c.fy * in_camera[1] / in_camera[2] + c.cy - m.keypoints[f].y) / sigma_px;
            }
            else
            {
                r[row++] = kBehindCamera;
                r[row++] = kBehindCamera;
            }
            const int parent = depthHintParent(f);
            // The joint's and its parent's depth along the joint's line of sight, as the hints are read.
            auto depthAlongRay = [&](const Vec3d& x) { return rays_[f].dot(x - eye_); };
            if (m.depth_hints[f] != 0 && parent >= 0)
            {
                // +1: nearer than the point of the joint's line of sight closest to the parent (the solver's
                // meaning of a hint, doc/multibody_fit.md), by the margin. Without one, a joint level with its
                // parent (a bone too short to reach any depth: the ray misses its sphere) satisfies every hint,
                // and the body fit keeps the bones short: on the 19 clips of doc/accuracy.md 14 % of the hinted
                // depth signs came out wrong that way, 1.4 % with 2 cm.
                const double depth = depthAlongRay(p), parent_depth = depthAlongRay(kin.features[parent]);
                const double wrong_side = m.depth_hints[f] > 0 ? depth - parent_depth : parent_depth - depth;
                r[row++] = hinge(wrong_side + hint_margin_) / kHintSlack;
            }
            if (m.isSameDepth(f) && parent >= 0)
            {
                // Read as the hints are, along the joint's line of sight: a bone seen at its full length. Where a
                // bone is nearly across the line of sight a small error in its length moves its far end most in
                // depth (+-sqrt(L^2 - l^2)); this mark pins both that depth and the length.
                const double gap = depthAlongRay(p) - depthAlongRay(kin.features[parent]);
                r[row++] = hinge(std::abs(gap) - same_depth_tolerance_) / kHintSlack;
            }
            if (m.contacts[f])
            {
                r[row++] = hinge(p[2] - contactHeight(f, body) - kContactBand) / kContactSlack;
            }
        }
        for (int j = 0; j < JOINT_COUNT; ++j)
        {
            // A level foot has its sole on the floor when the ankle is at its height.
            const double lowest = (j == JOINT_L_ANKLE || j == JOINT_R_ANKLE) ? body.ankle_height : 0.0;
            r[row++] = hinge(lowest - kin.positions[j][2]) / kFloorSlack;
        }
        r[row++] = hinge(-kin.features[FEATURE_HEAD][2]) / kFloorSlack;
        if (sin_upright_sigma_ > 0)
        {
            uprightResiduals(kin.positions[JOINT_PELVIS], kin.positions[JOINT_NECK], sin_upright_sigma_, r + row);
            row += 2;
        }
        CV_DbgAssert(!pose_prior_ || row == prior_row_);
        if (pose_prior_)
        {
            // The limbs' segments as they point now, hung from that trunk.
            std::vector<Vec3d> hung;
            if (prior_trunk && !prior_trunk->empty())
            {
                hung = *prior_trunk;
                for (int l = 0; l < 4; ++l)
                {
                    const int a = kPriorRoots[l], b = kPriorMids[l], c = kPriorEnds[l];
                    hung[b] = hung[a] + (kin.features[b] - kin.features[a]);
                    hung[c] = hung[b] + (kin.features[c] - kin.features[b]);
                }
            }
            const std::vector<Vec3d>& judged = hung.empty() ? kin.features : hung;
            for (int l = 0; l < 4; ++l)
                r[row++] = prior_open_[l]
                               ? std::sqrt(2 * pose_prior_weight_ * (pose_prior_->limbCost(kPriorEnds[l], judged) + 1))
                               : 0.0;
        }
        for (int wrist : {JOINT_L_WRIST, JOINT_R_WRIST})
        {
            Matx33d world_R_hand;
            Rodrigues(rvecFromQuaternion(kin.orientations[wrist]), world_R_hand);
            const Vec3d tip = kin.positions[wrist] + world_R_hand * endSiteOffset(body, wrist);
            r[row++] = hinge(-tip[2]) / kFloorSlack;
        }
        for (int side = 0; side < 2; ++side)
        {
            // The foot as it will be levelled: where the ankle's limits do not let it be level, toe or heel dips.
            const int knee = side ? JOINT_R_KNEE : JOINT_L_KNEE, ankle = side ? JOINT_R_ANKLE : JOINT_L_ANKLE;
            Matx33d world_R_knee, knee_R_ankle, world_R_foot;
            Rodrigues(rvecFromQuaternion(kin.orientations[knee]), world_R_knee);
            Vec4d level;
            if (levelFootRotation(world_R_knee, level))
            {
                Rodrigues(rvecFromQuaternion(limits_.joints[ankle].project(level)), knee_R_ankle);
                world_R_foot = world_R_knee * knee_R_ankle;
            }
            else
                Rodrigues(rvecFromQuaternion(kin.orientations[ankle]), world_R_foot);
            const Vec3d toe = kin.positions[ankle] + world_R_foot * endSiteOffset(body, ankle);
            const Vec3d heel = kin.positions[ankle] + world_R_foot * Vec3d(0, -body.heel, -body.ankle_height);
            r[row++] = hinge(-toe[2]) / kFloorSlack;
            r[row++] = hinge(-heel[2]) / kFloorSlack;
        }
        for (const Block& b : blocks_)
        {
            const JointLimit& l = limits_.joints[b.joint];
            const bool spine = b.joint == JOINT_LUMBAR || b.joint == JOINT_THORACIC ||
                               b.joint == JOINT_L_CLAVICLE || b.joint == JOINT_R_CLAVICLE;
            const bool neck = b.joint == JOINT_NECK || b.joint == JOINT_HEAD;
            const double prior = spine ? kSpinePriorSigma : neck ? kNeckPriorSigma : kLimbPriorSigma;
            if (b.type == JointLimit::BALL)
            {
                // A hip's or shoulder's twist (internal/external rotation) about neutral rather than the start:
                // see WholeBodyOptions::hip_twist_sigma.
                const bool hip = b.joint == JOINT_L_HIP || b.joint == JOINT_R_HIP;
                const bool shoulder = b.joint == JOINT_L_SHOULDER || b.joint == JOINT_R_SHOULDER;
                const double twist_sigma = hip ? hip_twist_sigma_ : shoulder ? shoulder_twist_sigma_ : 0.0;
                const double s1 = x[b.offset], s2 = x[b.offset + 1], twist = x[b.offset + 2];
                const double a1 = std::max(s1 >= 0 ? l.swing1[1] : -l.swing1[0], 1e-3);
                const double a2 = std::max(s2 >= 0 ? l.swing2[1] : -l.swing2[0], 1e-3);
                r[row++] = hinge(std::hypot(s1 / a1, s2 / a2) - 1) / kLimitSlack;
                r[row++] = (hinge(twist - l.twist[1]) + hinge(l.twist[0] - twist)) / kLimitSlack;
                r[row++] = (s1 - prior_centre_[b.offset]) / prior;
                r[row++] = (s2 - prior_centre_[b.offset + 1]) / prior;
                r[row++] = twist_sigma > 0 ? twist / twist_sigma : (twist - prior_centre_[b.offset + 2]) / prior;
            }
            else
            {
                const double angle = x[b.offset];
                r[row++] = (hinge(angle - l.twist[1]) + hinge(l.twist[0] - angle)) / kLimitSlack;
                r[row++] = (angle - prior_centre_[b.offset]) / prior;
            }
        }
        CV_DbgAssert(row == n_residuals_);
    }

private:
    const WholeBodyKeyframe& kf_;
    const JointLimits& limits_;
    std::vector<Block> blocks_;
    int n_params_ = 0, n_trunk_params_ = 0, n_residuals_ = 0;
    int prior_row_ = -1;
    bool prior_open_[4] = {true, true, true, true};
    double hint_margin_;
    double same_depth_tolerance_;
    double sin_upright_sigma_;  // 0: no upright prior
    double hip_twist_sigma_;       // 0: the hips' twist held towards the start as the other limbs' coordinates
    double shoulder_twist_sigma_;  // the same for the shoulders'
    const PosePrior* pose_prior_;  // null: no prior on the limbs' poses
    double pose_prior_weight_;
    Vec3d eye_;
    Matx33d camera_R_world_;
    Vec3d rays_[FEATURE_COUNT];
    Eigen::VectorXd prior_centre_;  // the coordinates the prior pulls towards
};

// The body's own residuals: each free segment against its share of the stature, the stature parameter against the
// body's stature, and against its prior (PlayerFitter's body fit).
struct BodyPrior
{
    BodyParameters shape;
    double log_stature_prior = 0, stature_sigma = 0.1;
    std::vector<double> proportion_sigmas;  // of each free segment

    int residualCount() const { return (int)shape.free.size() + 2; }
    void residuals(const Eigen::VectorXd& p, const BodyDimensions& body, double* r) const
    {
        int row = 0;
        for (size_t i = 0; i < shape.free.size(); ++i)
            r[row++] = shape.proportion(p.data(), (int)i) / proportion_sigmas[i];
        const double log_stature = p[shape.count() - 1];
        r[row++] = (std::log(body.stature()) - log_stature) / 0.005;
        r[row++] = (log_stature - log_stature_prior) / stature_sigma;
    }
};

// The state of the LM: every key-frame's parameters and root orientation, and the body parameters.
struct State
{
    std::vector<Eigen::VectorXd> x;
    std::vector<Matx33d> world_R_pelvis;
    Eigen::VectorXd body;
    /* Per key-frame, with a pose prior: the posing features at the last linearisation. The prior judges where the
    limbs point against this trunk, not the moving one: judged against the trunk being solved, a limb is made
    likelier as well by turning the trunk under it and the limb back, which leaves the marks as they were, and
    the trunk leans where its marks do not see (Bandai punch 1: the head 26 -> 117 mm off; 65 so). Against a trunk
    held still, turning the trunk turns the limbs with it, as the marks see. */
    std::vector<std::vector<Vec3d> > prior_trunk;
};

// The reference spacing of the motion priors: key-frames 0.2 s apart, where a spread is its option's.
const double kReferenceSpacing = 0.2;  // s

// A motion prior's term: the second divided difference of a quantity over the times of three key-frames (in time
// order), as the three weights of their values, over the spread.
struct AccelerationTerm
{
    int k[3];
    double c[3];
};

// The terms at every key-frame between two others. The spread is @p sigma at key-frames 0.2 s apart and grows as
// 1 / sqrt(time) for closer ones, as the mean of a white-noise acceleration over that time does: a footstrike's
// 15 m/s^2 is real over 0.04 s and averages out over 0.2 s. (One spread for every spacing cost 14 mm rr-MPJPE with a
// key-frame on every frame; doc/accuracy.md, session 8.) None for sigma 0.
std::vector<AccelerationTerm> accelerationTerms(const std::vector<WholeBodyKeyframe>& kfs, double fps, double sigma)
{
    std::vector<AccelerationTerm> terms;
    if (!(sigma > 0) || !(fps > 0) || kfs.size() < 3)
        return terms;
    std::vector<int> order(kfs.size());
    for (size_t k = 0; k < kfs.size(); ++k)
        order[k] = (int)k;
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return kfs[a].marks->frame < kfs[b].marks->frame; });
    for (size_t i = 1; i + 1 < order.size(); ++i)
    {
        const int k0 = order[i - 1], k1 = order[i], k2 = order[i + 1];
        const double d1 = (kfs[k1].marks->frame - kfs[k0].marks->frame) / fps;
        const double d2 = (kfs[k2].marks->frame - kfs[k1].marks->frame) / fps;
        if (!(d1 > 0) || !(d2 > 0))
            continue;  // two key-frames of one frame: no time between them
        const double spread = sigma * std::sqrt(kReferenceSpacing / (0.5 * (d1 + d2)));
        terms.push_back({{k0, k1, k2},
                         {2 / (d1 * (d1 + d2) * spread), -2 / (d1 * d2 * spread), 2 / (d2 * (d1 + d2) * spread)}});
    }
    return terms;
}

// WholeBodyOptions::root_acceleration_sigma: the root's acceleration at each key-frame between two others (the
// second divided difference of the root positions over the key-frames' times) under a Gaussian. A linear residual:
// its Gauss-Newton terms are exact.
class RootMotionPrior
{
public:
    RootMotionPrior(const std::vector<WholeBodyKeyframe>& kfs, double fps, double sigma)
        : terms_(accelerationTerms(kfs, fps, sigma))
    {
    }

    double squaredNorm(const State& s) const
    {
        double c = 0;
        for (const AccelerationTerm& t : terms_)
            c += residual(s, t).squaredNorm();
        return c;
    }

    // Adds J^T J and J^T r to the reduced system, whose key-frames' shared unknowns begin with the root position.
    void addNormalEquations(const State& s, ReducedSystem& S) const
    {
        for (const AccelerationTerm& t : terms_)
        {
            const Eigen::Vector3d r = residual(s, t);
            for (int a = 0; a < 3; ++a)
            {
                S.gradient().segment(S.at(t.k[a]), 3) += t.c[a] * r;
                for (int b = a; b < 3; ++b)  // S(b, a) is S(a, b)'s transpose
                    S.addKeyframes(t.k[a], t.k[b], t.c[a] * t.c[b] * Eigen::MatrixXd::Identity(3, 3));
            }
        }
    }

private:
    static Eigen::Vector3d residual(const State& s, const AccelerationTerm& t)
    {
        Eigen::Vector3d r = Eigen::Vector3d::Zero();
        for (int a = 0; a < 3; ++a)
            r += t.c[a] * s.x[t.k[a]].head<3>();
        return r;
    }

    std::vector<AccelerationTerm> terms_;
};

// WholeBodyKeyframe::root_anchor: each held key-frame's root near a given point, under an isotropic Gaussian.
// Linear too, and it touches only its own key-frame's root position.
class RootAnchors
{
public:
    explicit RootAnchors(const std::vector<WholeBodyKeyframe>& kfs)
    {
        for (size_t k = 0; k < kfs.size(); ++k)
            if (kfs[k].root_anchor_sigma > 0)
            {
                const Vec3d& at = kfs[k].root_anchor;
                CV_Assert(std::isfinite(at[0]) && std::isfinite(at[1]) && std::isfinite(at[2]));
                anchors_.push_back({(int)k, 1 / kfs[k].root_anchor_sigma, Eigen::Vector3d(at[0], at[1], at[2])});
            }
    }

    double squaredNorm(const State& s) const
    {
        double c = 0;
        for (const Anchor& a : anchors_)
            c += residual(s, a).squaredNorm();
        return c;
    }

    // Adds J^T J and J^T r to the reduced system, as RootMotionPrior does.
    void addNormalEquations(const State& s, ReducedSystem& S) const
    {
        for (const Anchor& a : anchors_)
        {
            S.gradient().segment(S.at(a.k), 3) += a.c * residual(s, a);
            S.addKeyframes(a.k, a.k, a.c * a.c * Eigen::MatrixXd::Identity(3, 3));
        }
    }

private:
    struct Anchor
    {
        int k;
        double c;  // 1 / spread
        Eigen::Vector3d at;
    };

    static Eigen::Vector3d residual(const State& s, const Anchor& a)
    {
        return a.c * (s.x[a.k].head<3>() - a.at);
    }

    std::vector<Anchor> anchors_;
};

class Problem
{
public:
    Problem(std::vector<WholeBodyKeyframe>& kfs, const BodyDimensions& body, const JointLimits& limits,
            const WholeBodyOptions& o)
        : kfs_(kfs), options_(o), fixed_body_(body), motion_(kfs, o.fps, o.root_acceleration_sigma), anchors_(kfs),
          trunk_terms_(accelerationTerms(kfs, o.fps, o.trunk_acceleration_sigma))
    {
        for (const WholeBodyKeyframe& kf : kfs)
            models_.emplace_back(kf, limits, o);
        // The unknowns each key-frame shares in the reduced system: the root position (the root's motion prior
        // couples neighbouring key-frames'), and with the trunk's motion prior every coordinate that moves the trunk.
        stride_ = trunk_terms_.empty() ? 3 : models_[0].trunkParameterCount();
        prior_.log_stature_prior = std::log(o.stature);
        prior_.stature_sigma = o.stature_sigma;
        prior_.proportion_sigmas = prior_.shape.proportionSigmas(o.proportion_sigma, o.trunk_proportion_sigma,
                                                                  o.width_proportion_sigma);
    }

    State start() const
    {
        State s;
        for (size_t k = 0; k < kfs_.size(); ++k)
        {
            s.x.push_back(models_[k].parametersOf(kfs_[k].pose));
            Matx33d R;
            Rodrigues(rvecFromQuaternion(kfs_[k].pose.rootOrientation()), R);
            s.world_R_pelvis.push_back(R);
        }
        s.body.resize(prior_.shape.count());
        prior_.shape.fromBody(fixed_body_, s.body.data());
        return s;
    }

    BodyDimensions bodyOf(const Eigen::VectorXd& p) const
    {
        return options_.fit_body ? prior_.shape.toBody(p.data()) : fixed_body_;
    }

    // State::prior_trunk at @p s (nothing without a pose prior).
    void holdPriorTrunk(State& s) const
    {
        s.prior_trunk.clear();
        if (!options_.pose_prior || !(options_.pose_prior_weight > 0))
            return;
        const BodyDimensions body = bodyOf(s.body);
        for (size_t k = 0; k < kfs_.size(); ++k)
            s.prior_trunk.push_back(posingFeatures(body, poseOf(s, k)));
    }

    BodyPose poseOf(const State& s, size_t k) const
    {
        return models_[k].poseOf(s.x[k], s.world_R_pelvis[k], kfs_[k].pose);
    }

    // Residuals of key-frame k for its parameters @p x and @p body.
    void keyframeResiduals(const State& s, size_t k, const Eigen::VectorXd& x, const BodyDimensions& body,
                           Eigen::VectorXd& r) const
    {
        r.resize(models_[k].residualCount());
        const BodyPose pose = models_[k].poseOf(x, s.world_R_pelvis[k], kfs_[k].pose);
        models_[k].residuals(x, pose, body, options_.point_sigma_px, r.data(),
                             s.prior_trunk.size() > k ? &s.prior_trunk[k] : nullptr);
    }

    // The trunk's points of key-frame k relative to its pelvis (kTrunkPoints, world frame) for its parameters @p x.
    Eigen::VectorXd trunkPoints(const State& s, size_t k, const Eigen::VectorXd& x, const BodyDimensions& body) const
    {
        const std::vector<Vec3d> f = posingFeatures(body, models_[k].poseOf(x, s.world_R_pelvis[k], kfs_[k].pose));
        Eigen::VectorXd p(3 * kTrunkPointCount);
        for (int i = 0; i < kTrunkPointCount; ++i)
            for (int c = 0; c < 3; ++c)
                p[3 * i + c] = f[kTrunkPoints[i]][c] - f[FEATURE_PELVIS][c];
        return p;
    }

    // WholeBodyOptions::trunk_acceleration_sigma: a term's residual from its key-frames' trunk points (the spread
    // is in the term's weights). Not linear in the parameters: its Gauss-Newton terms use the derivatives of the
    // trunk points by each key-frame's shared unknowns (Linearisation::D, Db).
    static Eigen::VectorXd trunkResidual(const AccelerationTerm& t, const std::vector<Eigen::VectorXd>& points)
    {
        Eigen::VectorXd r = Eigen::VectorXd::Zero(3 * kTrunkPointCount);
        for (int a = 0; a < 3; ++a)
            r += t.c[a] * points[t.k[a]];
        return r;
    }

    double cost(const State& s) const
    {
        const BodyDimensions body = bodyOf(s.body);
        double c = 0;
        Eigen::VectorXd r;
        for (size_t k = 0; k < kfs_.size(); ++k)
        {
            keyframeResiduals(s, k, s.x[k], body, r);
            c += r.squaredNorm();
        }
        c += motion_.squaredNorm(s);
        c += anchors_.squaredNorm(s);
        if (!trunk_terms_.empty())
        {
            std::vector<Eigen::VectorXd> points;
            for (size_t k = 0; k < kfs_.size(); ++k)
                points.push_back(trunkPoints(s, k, s.x[k], body));
            for (const AccelerationTerm& t : trunk_terms_)
                c += trunkResidual(t, points).squaredNorm();
        }
        if (options_.fit_body)
        {
            r.resize(prior_.residualCount());
            prior_.residuals(s.body, body, r.data());
            c += r.squaredNorm();
        }
        return 0.5 * c;
    }

    // The Gauss-Newton terms of every key-frame's own residuals and of the body's priors (the motion prior, linear,
    // is added in step()); the normal equations are block-arrow shaped but for the roots, which step() shares.
    struct Linearisation
    {
        std::vector<Eigen::MatrixXd> B, E;  // per key-frame: J_k^T J_k, J_k^T J_kb
        std::vector<Eigen::MatrixXd> W;     // per key-frame: its own unknowns' coupling to the shared ones
        std::vector<Eigen::VectorXd> g;     // per key-frame: J_k^T r_k
        Eigen::MatrixXd C;                  // body: sum J_kb^T J_kb + J_b^T J_b
        Eigen::VectorXd g_body;
        // With the trunk's motion prior, per key-frame: its trunk points, and their derivatives by its shared
        // unknowns and by the body.
        std::vector<Eigen::VectorXd> P;
        std::vector<Eigen::MatrixXd> D, Db;
    };

    Linearisation linearise(const State& s) const
    {
        const double h = 1e-6;
        const BodyDimensions body = bodyOf(s.body);
        const int nb = options_.fit_body ? (int)s.body.size() : 0;
        Linearisation L;
        L.C = Eigen::MatrixXd::Zero(nb, nb);
        L.g_body = Eigen::VectorXd::Zero(nb);
        std::vector<BodyDimensions> shifted_bodies;
        for (int j = 0; j < nb; ++j)
        {
            Eigen::VectorXd p = s.body;
            p[j] += h;
            shifted_bodies.push_back(bodyOf(p));
        }
        for (size_t k = 0; k < kfs_.size(); ++k)
        {
            Eigen::VectorXd r0, r1;
            keyframeResiduals(s, k, s.x[k], body, r0);
            const int n = models_[k].parameterCount(), m = (int)r0.size();
            Eigen::MatrixXd J(m, n), Jb(m, nb);
            for (int j = 0; j < n; ++j)
            {
                Eigen::VectorXd x = s.x[k];
                x[j] += h;
                keyframeResiduals(s, k, x, body, r1);
                J.col(j) = (r1 - r0) / h;
            }
            for (int j = 0; j < nb; ++j)
            {
                keyframeResiduals(s, k, s.x[k], shifted_bodies[j], r1);
                Jb.col(j) = (r1 - r0) / h;
            }
            L.B.push_back(J.transpose() * J);
            L.E.push_back(J.transpose() * Jb);
            // The shared unknowns are the body and the first stride_ of the key-frame's own.
            const int own = n - stride_;
            L.W.emplace_back(own, nb + stride_);
            L.W.back() << L.E.back().bottomRows(own), L.B.back().bottomLeftCorner(own, stride_);
            if (!trunk_terms_.empty())
            {
                const Eigen::VectorXd p0 = trunkPoints(s, k, s.x[k], body);
                Eigen::MatrixXd D = Eigen::MatrixXd::Zero(p0.size(), stride_), Db(p0.size(), nb);
                for (int j = 3; j < stride_; ++j)  // the root position does not move them
                {
                    Eigen::VectorXd x = s.x[k];
                    x[j] += h;
                    D.col(j) = (trunkPoints(s, k, x, body) - p0) / h;
                }
                for (int j = 0; j < nb; ++j)
                    Db.col(j) = (trunkPoints(s, k, s.x[k], shifted_bodies[j]) - p0) / h;
                L.P.push_back(p0);
                L.D.push_back(D);
                L.Db.push_back(Db);
            }
            L.g.push_back(J.transpose() * r0);
            L.C += Jb.transpose() * Jb;
            L.g_body += Jb.transpose() * r0;
        }
        if (nb > 0)
        {
            Eigen::VectorXd r0(prior_.residualCount()), r1(prior_.residualCount());
            prior_.residuals(s.body, body, r0.data());
            Eigen::MatrixXd Jp(r0.size(), nb);
            for (int j = 0; j < nb; ++j)
            {
                Eigen::VectorXd p = s.body;
                p[j] += h;
                prior_.residuals(p, shifted_bodies[j], r1.data());
                Jp.col(j) = (r1 - r0) / h;
            }
            L.C += Jp.transpose() * Jp;
            L.g_body += Jp.transpose() * r0;
        }
        return L;
    }

    // The state after the damped step; false when a damped system cannot be solved. The shared unknowns are the
    // body and every key-frame's first stride_ (the root position, which the root's motion prior couples between
    // neighbouring key-frames, and with the trunk's motion prior the trunk's coordinates); each key-frame's other
    // coordinates are eliminated first (Schur complement), so the system solved is as small as the body plus
    // stride_ per key-frame.
    bool step(const State& s, const Linearisation& L, double lambda, State& next) const
    {
        const int m = stride_, nb = (int)L.C.rows(), K = (int)kfs_.size();
        ReducedSystem S(nb, m, K);
        Eigen::VectorXd& g = S.gradient();
        S.body() = L.C;
        g.head(nb) = L.g_body;
        for (int k = 0; k < K; ++k)
        {
            S.keyframe(k) = L.B[k].topLeftCorner(m, m);
            S.bodyKeyframe(k) = L.E[k].topRows(m).transpose();
            g.segment(S.at(k), m) = L.g[k].head(m);
        }
        motion_.addNormalEquations(s, S);
        anchors_.addNormalEquations(s, S);
        for (const AccelerationTerm& t : trunk_terms_)
        {
            // J = [J_body, c_a D_a for the term's three key-frames]: its normal equations block by block.
            const Eigen::VectorXd r = trunkResidual(t, L.P);
            Eigen::MatrixXd J_body = Eigen::MatrixXd::Zero(r.size(), nb);
            for (int a = 0; a < 3 && nb > 0; ++a)
                J_body += t.c[a] * L.Db[t.k[a]];
            S.body().noalias() += J_body.transpose() * J_body;
            g.head(nb).noalias() += J_body.transpose() * r;
            for (int a = 0; a < 3; ++a)
            {
                const Eigen::MatrixXd J_a = t.c[a] * L.D[t.k[a]];
                S.bodyKeyframe(t.k[a]).noalias() += J_body.transpose() * J_a;
                g.segment(S.at(t.k[a]), m).noalias() += J_a.transpose() * r;
                for (int b = a; b < 3; ++b)  // S(b, a) is S(a, b)'s transpose
                    S.addKeyframes(t.k[a], t.k[b], J_a.transpose() * (t.c[b] * L.D[t.k[b]]));
            }
        }
        S.damp(lambda);
        // Eliminate each key-frame's own unknowns (their coupling to the shared ones: L.W).
        std::vector<Eigen::LLT<Eigen::MatrixXd> > B_inv(K);
        for (int k = 0; k < K; ++k)
        {
            const int n = (int)L.B[k].rows() - m;
            Eigen::MatrixXd B = L.B[k].bottomRightCorner(n, n);
            ReducedSystem::dampDiagonal(B, lambda);
            B_inv[k].compute(B);
            if (B_inv[k].info() != Eigen::Success)
                return false;
            const Eigen::MatrixXd BiW = B_inv[k].solve(L.W[k]);
            const Eigen::VectorXd Big = B_inv[k].solve(L.g[k].tail(n));
            const Eigen::MatrixXd WtBiW = L.W[k].transpose() * BiW;
            const Eigen::VectorXd WtBig = L.W[k].transpose() * Big;
            S.body() -= WtBiW.topLeftCorner(nb, nb);
            S.bodyKeyframe(k) -= WtBiW.topRightCorner(nb, m);
            S.keyframe(k) -= WtBiW.bottomRightCorner(m, m);
            g.head(nb) -= WtBig.head(nb);
            g.segment(S.at(k), m) -= WtBig.tail(m);
        }
        Eigen::VectorXd delta_shared;
        if (!S.solve(delta_shared))
            return false;
        const Eigen::VectorXd delta_body = delta_shared.head(nb);
        next = s;
        if (nb > 0)
            next.body += delta_body;
        for (int k = 0; k < K; ++k)
        {
            const int n = (int)L.B[k].rows() - m, at = S.at(k);
            Eigen::VectorXd shared_k(nb + m);
            shared_k << delta_body, delta_shared.segment(at, m);
            const Eigen::VectorXd delta_own = B_inv[k].solve(-L.g[k].tail(n) - L.W[k] * shared_k);
            if (!delta_own.allFinite())
                return false;
            next.x[k].head(m) += delta_shared.segment(at, m);
            next.x[k].tail(n) += delta_own;
            Matx33d increment;
            Rodrigues(Vec3d(next.x[k][3], next.x[k][4], next.x[k][5]), increment);
            next.world_R_pelvis[k] = increment * s.world_R_pelvis[k];
            next.x[k][3] = next.x[k][4] = next.x[k][5] = 0;
        }
        if (options_.fit_body)
        {
            try
            {
                bodyOf(next.body);
            }
            catch (const cv::Exception&)
            {
                return false;  // a length that is not finite and > 0
            }
        }
        return true;
    }

private:
    std::vector<WholeBodyKeyframe>& kfs_;
    WholeBodyOptions options_;
    BodyDimensions fixed_body_;
    std::vector<KeyframeModel> models_;
    BodyPrior prior_;
    RootMotionPrior motion_;
    RootAnchors anchors_;
    std::vector<AccelerationTerm> trunk_terms_;
    int stride_ = 3;
};

// The factor by which key-frame @p kf's distance from the camera must be scaled to put its marked contacts at
// their contact height (the mean over its contacts), or 0 when it has none.
double contactDepthRatio(const WholeBodyKeyframe& kf, const BodyDimensions& body)
{
    const ScenePlayerKeyframe& m = *kf.marks;
    const std::vector<Vec3d> features = posingFeatures(body, kf.pose);
    const Vec3d eye = kf.camera.position();
    double sum = 0;
    int n = 0;
    for (int f = 0; f < FEATURE_COUNT; ++f)
    {
        if (!m.marked[f] || !m.contacts[f])
            continue;
        const double height = contactHeight(f, body);
        const Vec3d d = features[f] - eye;
        if (!(d[2] < -1e-9) || !(eye[2] > height))
            continue;  // the joint is not below the camera: no floor point on its line of sight
        sum += (height - eye[2]) / d[2];
        ++n;
    }
    return n ? sum / n : 0.0;
}

// WholeBodyOptions::start_on_contacts.
void startOnContacts(std::vector<WholeBodyKeyframe>& kfs, BodyDimensions& body, bool scale_body)
{
    std::vector<double> ratios;
    for (const WholeBodyKeyframe& kf : kfs)
        ratios.push_back(contactDepthRatio(kf, body));
    std::vector<double> seen;
    for (double r : ratios)
        if (r > 0)
            seen.push_back(r);
    if (seen.empty())
        return;
    std::nth_element(seen.begin(), seen.begin() + seen.size() / 2, seen.end());
    const double median = std::min(std::max(seen[seen.size() / 2], 0.5), 2.0);
    const double body_scale = scale_body ? median : 1.0;
    if (body_scale != 1.0)
    {
        std::vector<double> lengths = body.toVector();
        for (double& l : lengths)
            l *= body_scale;
        body = BodyDimensions::fromVector(lengths);
    }
    for (size_t k = 0; k < kfs.size(); ++k)
    {
        // Features scale about the camera centre with the body; a key-frame's own factor beyond that moves it
        // along the line of sight to its pelvis.
        const double ratio = std::min(std::max(ratios[k] > 0 ? ratios[k] : median, 0.5), 2.0);
        const Vec3d eye = kfs[k].camera.position();
        kfs[k].pose.root_position = eye + ratio * (kfs[k].pose.root_position - eye);
    }
}

}  // namespace

WholeBodySummary refineWholeBody(std::vector<WholeBodyKeyframe>& keyframes, BodyDimensions& body,
                                 const JointLimits& limits, const WholeBodyOptions& options)
{
    WholeBodySummary summary;
    if (keyframes.empty())
        return summary;
    CV_Assert(limits.joints.size() == (size_t)JOINT_COUNT);
    for (const WholeBodyKeyframe& kf : keyframes)
    {
        CV_Assert(kf.marks && kf.marks->marked.size() == (size_t)FEATURE_COUNT);
        CV_Assert(!kf.told || kf.told->depth_hints.size() == (size_t)FEATURE_COUNT);
    }
    if (options.start_on_contacts)
        startOnContacts(keyframes, body, options.scale_body && options.fit_body);
    Problem problem(keyframes, body, limits, options);
    State state = problem.start();
    problem.holdPriorTrunk(state);
    double cost = problem.cost(state);
    summary.initial_cost = cost;
    double lambda = 1e-3;
    for (int it = 0; it < options.max_iterations; ++it)
    {
        summary.iterations = it + 1;
        const Problem::Linearisation L = problem.linearise(state);
        bool improved = false;
        double new_cost = cost;
        while (lambda < 1e10)
        {
            State next;
            if (problem.step(state, L, lambda, next))
            {
                new_cost = problem.cost(next);
                if (std::isfinite(new_cost) && new_cost < cost)
                {
                    state = next;
                    lambda = std::max(lambda * 0.3, 1e-9);
                    improved = true;
                    break;
                }
            }
            lambda *= 10;
        }
        if (!improved)
            break;
        const double decrease = cost - new_cost;
        cost = new_cost;
        if (!state.prior_trunk.empty())
        {
            problem.holdPriorTrunk(state);  // the next linearisation's, and the cost the next step must lower
            cost = problem.cost(state);
        }
        if (decrease < 1e-9 * std::max(cost, 1.0))
            break;
    }
    summary.final_cost = cost;
    body = problem.bodyOf(state.body);
    for (size_t k = 0; k < keyframes.size(); ++k)
    {
        BodyPose pose = problem.poseOf(state, k);
        keyframes[k].pose = limits.project(pose);
    }
    return summary;
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
