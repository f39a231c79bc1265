// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "precomp.hpp"
#include "fit/sequence_refinement.hpp"
#include "fit/keyframe_solve.hpp"
#include "fit/keyframe_parallel.hpp"

namespace cv {
namespace sportpose {
namespace detail {

namespace {

// The pose with each foot level (its heading that of the shank): no feature sees a foot.
BodyPose levelFeet(const BodyDimensions& body, const BodyPose& pose)
{
    const BodyKinematics kin = forwardKinematics(body, pose);
    BodyPose level = pose;
    for (int side = 0; side < 2; ++side)
    {
        const int knee = side ? JOINT_R_KNEE : JOINT_L_KNEE, ankle = side ? JOINT_R_ANKLE : JOINT_L_ANKLE;
        Matx33d world_R_knee;
        Rodrigues(rvecFromQuaternion(kin.orientations[knee]), world_R_knee);
        Vec4d knee_R_ankle;
        if (levelFootRotation(world_R_knee, knee_R_ankle))
            level.setRotation(ankle, knee_R_ankle);
    }
    return level;
}

// The solved key-frames of @p fits as the refinement's key-frames, and their indices into @p fits.
std::vector<WholeBodyKeyframe> refinedKeyframes(const std::vector<const ScenePlayerKeyframe*>& kfs,
                                                const std::vector<PinholeCamera>& cameras,
                                                const std::vector<PlayerKeyframeFit>& fits, const ScenePlayer* told,
                                                std::vector<size_t>& index)
{
    CV_Assert(!told || told->keyframes.size() == kfs.size());  // the same key-frames, in the same order
    std::vector<WholeBodyKeyframe> refined;
    index.clear();
    for (size_t k = 0; k < kfs.size(); ++k)
    {
        if (!fits[k].ok)
            continue;
        WholeBodyKeyframe w;
        w.marks = kfs[k];
        w.told = told ? &told->keyframes[k] : nullptr;
        w.camera = cameras[k];
        w.pose = fits[k].pose;
        refined.push_back(w);
        index.push_back(k);
    }
    return refined;
}

}  // namespace

void refineSequence(const FitContext& ctx, const std::vector<const ScenePlayerKeyframe*>& kfs,
                    const std::vector<PinholeCamera>& cameras, std::vector<PlayerKeyframeFit>& fits,
                    BodyDimensions& body, const StaturePrior& prior, bool fit_body, double fps,
                    const ScenePlayer* told, int iterations, bool interim)
{
    std::vector<size_t> index;
    std::vector<WholeBodyKeyframe> refined = refinedKeyframes(kfs, cameras, fits, told, index);
    if (refined.empty())
        return;
    WholeBodyOptions o =
        ctx.refinementOptions(prior, fit_body, fps, iterations > 0 ? iterations : ctx.tuning.refinement_iterations);
    if (interim)
        o.tolerance = ctx.tuning.interim_tolerance;
    BodyDimensions new_body = body;
    try
    {
        refineWholeBody(refined, new_body, ctx.limits, o);
    }
    catch (const cv::Exception&)
    {
        return;  // keep the sequential fit
    }
    std::vector<PlayerKeyframeFit> new_fits = fits;
    Ptr<ConstrainedIKSkeleton> floor_ik;  // made once, for the first key-frame that dips
    for (size_t i = 0; i < refined.size(); ++i)
    {
        PlayerKeyframeFit& f = new_fits[index[i]];
        f.pose = refined[i].pose;
        if (!finishRefinedPose(ctx, *kfs[index[i]], cameras[index[i]], new_body, f, floor_ik))
            return;  // a joint behind the camera: keep the sequential fit
    }
    fits = new_fits;
    body = new_body;
}

double comparableCost(const FitContext& ctx, const std::vector<const ScenePlayerKeyframe*>& kfs,
                      const std::vector<PinholeCamera>& cameras, const std::vector<PlayerKeyframeFit>& fits,
                      const BodyDimensions& body, const StaturePrior& prior, double fps, const ScenePlayer* told)
{
    std::vector<size_t> index;
    std::vector<WholeBodyKeyframe> refined = refinedKeyframes(kfs, cameras, fits, told, index);
    if (refined.empty())
        return 0;
    WholeBodyOptions o = ctx.refinementOptions(prior, ctx.params.fit_body, fps, 0);
    o.start_on_contacts = false;
    o.prior_towards_start = false;
    BodyDimensions b = body;
    return refineWholeBody(refined, b, ctx.limits, o).initial_cost;
}

double refinedAlone(const FitContext& ctx, const ScenePlayerKeyframe& kf, const PinholeCamera& camera,
                    const BodyDimensions& body, const WholeBodyOptions& options, BodyPose& pose,
                    const ScenePlayerKeyframe* told, double root_anchor_sigma, const Vec3d& root_anchor)
{
    std::vector<WholeBodyKeyframe> alone(1);
    alone[0].marks = &kf;
    alone[0].told = told;
    alone[0].camera = camera;
    alone[0].pose = pose;
    alone[0].root_anchor_sigma = root_anchor_sigma;
    alone[0].root_anchor = root_anchor;
    BodyDimensions held = body;
    const double cost = refineWholeBody(alone, held, ctx.limits, options).final_cost;
    pose = alone[0].pose;
    return cost;
}

bool finishRefinedPose(const FitContext& ctx, const ScenePlayerKeyframe& kf, const PinholeCamera& camera,
                       const BodyDimensions& body, PlayerKeyframeFit& f, Ptr<ConstrainedIKSkeleton>& floor_ik)
{
    // Each foot level within its ankle's limits, as the refinement held it above the floor.
    f.pose = ctx.limits.project(levelFeet(body, f.pose));
    // The floor is a stiff penalty in the refinement, and a foot that cannot be level within its ankle's limits
    // may still dip: the IK's floor step solves again only the limbs through the floor.
    double lowest = 0;
    for (const Vec3d& p : forwardKinematics(body, f.pose).floor_points)
        lowest = std::min(lowest, p[2]);
    if (lowest < 0)
    {
        if (!floor_ik)
            floor_ik = ctx.ik(body);
        f.pose = floor_ik->enforceConstraints(f.pose);
    }
    f.features = posingFeatures(body, f.pose);
    try
    {
        scoreReprojection(kf, camera, f);
    }
    catch (const cv::Exception&)
    {
        return false;
    }
    return f.ok;
}

PlayerKeyframeFit cheapestStart(const FitContext& ctx, const ScenePlayerKeyframe& kf, const PinholeCamera& camera,
                                const BodyDimensions& body, size_t count, double own_cost,
                                const std::function<bool(size_t, PlayerKeyframeFit&)>& make,
                                const std::function<double(BodyPose&)>& refine, Ptr<ConstrainedIKSkeleton>& floor_ik)
{
    // The starts are independent: each made and refined on OpenCV's threads, then taken in their order.
    std::vector<PlayerKeyframeFit> fits(count);
    std::vector<double> costs(count);
    std::vector<uchar> refined(count, 0);
    forEachKeyframe(count, [&](size_t i) {
        try
        {
            if (!make(i, fits[i]))
                return;
            costs[i] = refine(fits[i].pose);
            refined[i] = 1;
        }
        catch (const cv::Exception&)
        {
            // not taken
        }
    });
    PlayerKeyframeFit best;
    double best_cost = own_cost;
    for (size_t i = 0; i < count; ++i)
    {
        if (refined[i] && costs[i] < best_cost && finishRefinedPose(ctx, kf, camera, body, fits[i], floor_ik))
        {
            best_cost = costs[i];
            best = fits[i];
        }
    }
    return best;
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
