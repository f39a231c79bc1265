// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "precomp.hpp"
#include "fit/fit_tuning.hpp"

namespace cv {
namespace sportpose {
namespace detail {

namespace {

// Calls f(name, field) for every field, in the order of the header.
template <class T, class F>
void visit(T& t, F f)
{
    f("stature_sigma", t.stature_sigma);
    f("given_stature_sigma", t.given_stature_sigma);
    f("proportion_sigma", t.proportion_sigma);
    f("trunk_sigma", t.trunk_sigma);
    f("given_stature_trunk_sigma", t.given_stature_trunk_sigma);
    f("width_sigma", t.width_sigma);
    f("proposed_sigma_scale", t.proposed_sigma_scale);
    f("reprojection_huber", t.reprojection_huber);
    f("proposed_reprojection_huber", t.proposed_reprojection_huber);
    f("hint_margin", t.hint_margin);
    f("same_depth_tolerance", t.same_depth_tolerance);
    f("hip_rotation_sigma_deg", t.hip_rotation_sigma_deg);
    f("shoulder_rotation_sigma_deg", t.shoulder_rotation_sigma_deg);
    f("trunk_acceleration_sigma", t.trunk_acceleration_sigma);
    f("stature_keyframes", t.stature_keyframes);
    f("root_smoothness", t.root_smoothness);
    f("choose_trunk_by_body", t.choose_trunk_by_body);
    f("trunk_branch_margin", t.trunk_branch_margin);
    f("body_passes", t.body_passes);
    f("body_iterations", t.body_iterations);
    f("trunk_spike_deg", t.trunk_spike_deg);
    f("trunk_spike_sigma", t.trunk_spike_sigma);
    f("inferred_contact_band", t.inferred_contact_band);
    f("guess_passes", t.guess_passes);
    f("quick_first_fit", t.quick_first_fit);
    f("pose_prior_weight", t.pose_prior_weight);
    f("pose_prior_hints", t.pose_prior_hints);
    f("pose_prior_hint_margin", t.pose_prior_hint_margin);
    f("pose_prior_refinement_weight", t.pose_prior_refinement_weight);
    f("choose_limb_sides", t.choose_limb_sides);
    f("limb_side_screen_iterations", t.limb_side_screen_iterations);
    f("limb_sides_finished", t.limb_sides_finished);
    f("rigid_trunk_for_roots", t.rigid_trunk_for_roots);
    f("ik_trunk_iterations", t.ik_trunk_iterations);
    f("refinement_iterations", t.refinement_iterations);
    f("alone_iterations", t.alone_iterations);
    f("refinement_tolerance", t.refinement_tolerance);
    f("interim_tolerance", t.interim_tolerance);
    f("alone_tolerance", t.alone_tolerance);
}

void positive(double v, const char* name)
{
    if (!(v > 0) || !std::isfinite(v))
        CV_Error_(Error::StsBadArg, ("PlayerFitter tuning: %s must be positive and finite (%g)", name, v));
}

void within(double v, double lo, double hi, const char* name)
{
    if (!(v >= lo && v <= hi))
        CV_Error_(Error::StsBadArg, ("PlayerFitter tuning: %s must be in [%g, %g] (%g)", name, lo, hi, v));
}

}  // namespace

void FitTuning::check() const
{
    positive(stature_sigma, "stature_sigma");
    positive(given_stature_sigma, "given_stature_sigma");
    positive(proportion_sigma, "proportion_sigma");
    positive(trunk_sigma, "trunk_sigma");
    positive(given_stature_trunk_sigma, "given_stature_trunk_sigma");
    positive(width_sigma, "width_sigma");
    within(proposed_sigma_scale, 1, 100, "proposed_sigma_scale");
    within(reprojection_huber, 0, 100, "reprojection_huber");
    within(proposed_reprojection_huber, 0, 100, "proposed_reprojection_huber");
    within(hint_margin, 0, 1, "hint_margin");
    within(same_depth_tolerance, 0, 1, "same_depth_tolerance");
    within(hip_rotation_sigma_deg, 0, 89.9, "hip_rotation_sigma_deg");
    within(shoulder_rotation_sigma_deg, 0, 89.9, "shoulder_rotation_sigma_deg");
    within(trunk_acceleration_sigma, 0, 1e6, "trunk_acceleration_sigma");
    within(stature_keyframes, 0, 1000000, "stature_keyframes");
    within(root_smoothness, 0, 1e6, "root_smoothness");
    within(trunk_branch_margin, 0, 1e6, "trunk_branch_margin");
    within(body_passes, 0, 10, "body_passes");
    within(body_iterations, 0, 1000, "body_iterations");
    within(trunk_spike_deg, 0, 179.9, "trunk_spike_deg");
    positive(trunk_spike_sigma, "trunk_spike_sigma");
    within(inferred_contact_band, 0, 1, "inferred_contact_band");
    within(guess_passes, 0, 10, "guess_passes");
    within(pose_prior_weight, 0, 1e6, "pose_prior_weight");
    within(pose_prior_hint_margin, 0, 1e6, "pose_prior_hint_margin");
    within(pose_prior_refinement_weight, 0, 1e6, "pose_prior_refinement_weight");
    within(limb_side_screen_iterations, 0, 100000, "limb_side_screen_iterations");
    within(limb_sides_finished, 1, 1000, "limb_sides_finished");
    within(ik_trunk_iterations, 1, 10000, "ik_trunk_iterations");
    within(refinement_iterations, 0, 100000, "refinement_iterations");
    within(alone_iterations, 0, 100000, "alone_iterations");
    within(refinement_tolerance, 0, 1, "refinement_tolerance");
    within(interim_tolerance, 0, 1, "interim_tolerance");
    within(alone_tolerance, 0, 1, "alone_tolerance");
}

void FitTuning::write(FileStorage& fs) const
{
    struct Writer
    {
        FileStorage& fs;
        void operator()(const char* name, double v) const { fs << name << v; }
        void operator()(const char* name, int v) const { fs << name << v; }
        void operator()(const char* name, bool v) const { fs << name << (int)v; }
    };
    visit(*this, Writer{fs});
}

void FitTuning::read(const FileNode& node)
{
    if (node.empty())
        return;
    if (!node.isMap())
        CV_Error(Error::StsParseError, "PlayerFitter tuning: expected a map");
    struct Reader
    {
        const FileNode& node;
        // The number under `name`, false where there is none; throws for anything else.
        bool number(const char* name, double& v) const
        {
            const FileNode n = node[name];
            if (n.empty())
                return false;
            if (!n.isReal() && !n.isInt())
                CV_Error_(Error::StsParseError, ("PlayerFitter tuning: %s must be a number", name));
            v = (double)n;
            return true;
        }
        void operator()(const char* name, double& v) const { number(name, v); }
        void operator()(const char* name, int& v) const
        {
            double d;
            if (!number(name, d))
                return;
            if (d != std::floor(d) || std::abs(d) > 1e9)
                CV_Error_(Error::StsParseError, ("PlayerFitter tuning: %s must be an integer", name));
            v = (int)d;
        }
        void operator()(const char* name, bool& v) const
        {
            double d;
            if (number(name, d))
                v = d != 0;
        }
    };
    FitTuning t = *this;
    visit(t, Reader{node});
    t.check();
    *this = t;
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
