// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "precomp.hpp"
#include "refinement/whole_body_refinement.hpp"
#include "fit/contact_stance.hpp"
#include "refinement/whole_body_problem.hpp"

#include "opencv2/sportpose/interpolation.hpp"

#include <Eigen/Geometry>

namespace cv {
namespace sportpose {
namespace detail {

bool levelFootRotation(const Matx33d& world_R_knee, Vec4d& knee_R_ankle)
{
    const Vec3d forward = world_R_knee * Vec3d(0, 1, 0);
    const double horizontal = std::hypot(forward[0], forward[1]);
    if (horizontal < 1e-6)
        return false;
    // The foot turned about the vertical by the shank's heading atan2(-f_x, f_y), in closed form (this runs for
    // both feet on every evaluation of the floor term).
    const double c = forward[1] / horizontal, s = -forward[0] / horizontal;
    const Matx33d knee_R_foot = world_R_knee.t() * Matx33d(c, -s, 0, s, c, 0, 0, 0, 1);
    Eigen::Matrix3d m;
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b)
            m(a, b) = knee_R_foot(a, b);
    Eigen::Quaterniond q(m);
    q.normalize();
    if (q.w() < 0)
        q.coeffs() = -q.coeffs();  // the angle in [0, pi], as quaternionFromRvec() gives it
    knee_R_ankle = Vec4d(q.w(), q.x(), q.y(), q.z());
    return true;
}

namespace {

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
    const WholeBodyProblem problem(keyframes, body, limits, options);
    RefinementState state = problem.start();
    problem.holdPriorTrunk(state);
    double cost = problem.cost(state);
    summary.initial_cost = cost;
    double lambda = 1e-3;
    std::vector<double> history;
    for (int it = 0; it < options.max_iterations; ++it)
    {
        summary.iterations = it + 1;
        const WholeBodyProblem::Linearisation L = problem.linearise(state);
        bool improved = false;
        double new_cost = cost;
        while (lambda < 1e10)
        {
            RefinementState next;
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
        history.push_back(cost);
        if (options.tolerance > 0 && history.size() > 5 && history[history.size() - 6] - cost < options.tolerance * cost)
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
