// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "precomp.hpp"
#include "fit/keyframe_solve.hpp"
#include "fit/contact_stance.hpp"
#include "fit/limb_rays.hpp"
#include "fit/player_limbs.hpp"
#include "fit/player_marks.hpp"

namespace cv {
namespace sportpose {
namespace detail {

void markFailed(const cv::Exception& e, PlayerKeyframeFit& out)
{
    out.ok = false;
    out.failure = e.err;
    out.pose = BodyPose();
    out.features.clear();
}

void scoreReprojection(const ScenePlayerKeyframe& kf, const PinholeCamera& camera, PlayerKeyframeFit& out)
{
    double sum = 0;
    int n = 0;
    for (int f = 0; f < FEATURE_COUNT; ++f)
    {
        if (!kf.marked[f])
            continue;
        if (!(camera.toCamera(out.features[f])[2] > 0))
            CV_Error_(ERROR_UNSOLVABLE_GEOMETRY, ("key-point %s ends up behind the camera", posingFeatureName(f).c_str()));
        out.residuals_px[f] = norm(camera.project(out.features[f]) - kf.keypoints[f]);
        sum += out.residuals_px[f];
        ++n;
    }
    out.reprojection_px = n ? sum / n : 0.0;
    out.ok = std::isfinite(out.reprojection_px);
    if (!out.ok)
        out.failure = "the fit is not finite";
}

// The rigid trunk as a pose: the root where the trunk fit put it, the spine, neck and clavicles at rest (which is what
// makes the rigid trunk's shape), the limbs as in @p start.
BodyPose rigidTrunkPose(const TrunkFit& trunk, const BodyPose& start)
{
    BodyPose pose = start;
    if (pose.rotations.empty())
        pose.rotations.assign(JOINT_COUNT, Vec4d(1, 0, 0, 0));
    pose.root_position = trunk.world_t_pelvis;
    Vec3d rvec;
    Rodrigues(trunk.world_R_pelvis, rvec);
    pose.setRootOrientation(quaternionFromRvec(rvec));
    for (int j : {JOINT_LUMBAR, JOINT_THORACIC, JOINT_NECK, JOINT_HEAD, JOINT_L_CLAVICLE, JOINT_R_CLAVICLE})
        pose.setRotation(j, Vec4d(1, 0, 0, 0));
    return pose;
}

PlayerKeyframeFit solveKeyframe(const FitContext& ctx, const ScenePlayerKeyframe& kf, const PinholeCamera& camera,
                                const BodyDimensions& body, const BodyPose& initial, const KeyframeChoices* fixed,
                                KeyframeChoices* chosen, const TrunkFit* trunk_branch, double stand_distance,
                                const std::vector<Vec3d>* held_trunk)
{
    PlayerKeyframeFit out;
    out.frame = kf.frame;
    out.residuals_px.assign(FEATURE_COUNT, std::numeric_limits<double>::quiet_NaN());
    try
    {
        std::vector<Vec3d> targets(FEATURE_COUNT);
        std::vector<uchar> present(FEATURE_COUNT, 0);
        TrunkFit rigid;  // the rigid trunk's pose, where it is not held
        if (held_trunk)
        {
            CV_Assert(held_trunk->size() == (size_t)FEATURE_COUNT);
            for (int f : trunkFeatures())
                targets[f] = (*held_trunk)[f], present[f] = 1;
        }
        else
        {
            const std::vector<Vec3d> rest = restPelvisFrameFeatures(body);
            const TrunkFit* trunk_start = fixed ? &fixed->trunk : trunk_branch;
            TrunkFit trunk = trunk_start ? ctx.trunk->refine(camera, kf.keypoints, kf.marked, body, *trunk_start)
                                         : ctx.trunk->fit(camera, kf.keypoints, kf.marked, body);
            // On a fixed branch too: its refinement puts the trunk back where its size alone says.
            standOverContacts(kf, camera, body, rest, trunk);
            if (std::isfinite(stand_distance))
                standAtDistance(camera, rest, stand_distance, trunk);
            if (chosen)
                chosen->trunk = trunk;
            rigid = trunk;
            // The rigid trunk fixes pelvis, hips, shoulders and head, marked or not.
            for (int f : trunkFeatures())
            {
                targets[f] = trunk.world_R_pelvis * rest[f] + trunk.world_t_pelvis;
                present[f] = 1;
            }
        }
        const Vec3d eye = camera.position();
        const Ptr<ConstrainedIKSkeleton> ik = ctx.ik(body);
        BodyPose start = initial;
        if (start.rotations.empty())
        {
            start = BodyPose::rest(body);
            start.root_position = targets[FEATURE_PELVIS];
        }

        // The root choices of a limb are compared on the trunk solved once (the limbs hang from it, chains 2-5).
        BodyPose trunk_pose;
        bool trunk_solved = false;
        for (size_t limb_index = 0; limb_index < kPlacedLimbs.size(); ++limb_index)
        {
            const LimbSpec& limb = kPlacedLimbs[limb_index];
            const double upper = body.*limb.upper, lower = body.*limb.lower;
            // The candidate positions of mid and end for a choice of roots.
            auto place = [&](int mid_root, int end_root, Vec3d& mid, Vec3d& end, bool& has_mid, bool& has_end) {
                has_mid = kf.marked[limb.mid] != 0;
                has_end = kf.marked[limb.end] != 0;
                const Vec3d& root = targets[limb.root];
                if (has_mid)
                {
                    const Vec3d d = camera.rayDirection(kf.keypoints[limb.mid]);
                    if (!(kf.contacts[limb.mid] &&
                          rayAtHeight(eye, d, contactHeight(limb.mid, body), mid)))
                    {
                        const RaySphereRoots r = raySphere(eye, d, root, upper);
                        mid = mid_root ? r.farther : r.nearer;
                    }
                }
                if (has_end)
                {
                    const Vec3d d = camera.rayDirection(kf.keypoints[limb.end]);
                    if (!(kf.contacts[limb.end] &&
                          rayAtHeight(eye, d, contactHeight(limb.end, body), end)))
                    {
                        // Without its middle joint the end is only known to be within reach of the root.
                        const RaySphereRoots r =
                            has_mid ? raySphere(eye, d, mid, lower) : raySphere(eye, d, root, upper + lower);
                        end = has_mid ? (end_root ? r.farther : r.nearer) : r.nearer;
                        if (!has_mid)
                        {
                            // The ray point nearest the root, when within reach, is the least committal choice.
                            const double s = std::max(d.dot(root - eye), 0.0);
                            const Vec3d closest = eye + s * d;
                            if (norm(closest - root) <= upper + lower)
                                end = closest;
                        }
                    }
                }
            };
            // Candidate root choices: a depth hint decides (+1 the nearer root, -1 the farther: "nearer than its
            // parent" read along the joint's own line of sight); without one both roots are tried and the one the
            // joint limits accept best is kept.
            std::vector<int> mid_options = {0}, end_options = {0};
            auto options = [&](int feature) {
                const int hint = kf.depth_hints[feature];
                return hint > 0 ? std::vector<int>{0} : hint < 0 ? std::vector<int>{1} : std::vector<int>{0, 1};
            };
            if (fixed)
            {
                mid_options = {fixed->root[limb.mid]};
                end_options = {fixed->root[limb.end]};
            }
            else
            {
                if (kf.marked[limb.mid] && !kf.contacts[limb.mid])
                    mid_options = options(limb.mid);
                if (kf.marked[limb.end] && kf.marked[limb.mid] && !kf.contacts[limb.end])
                    end_options = options(limb.end);
            }
            double best_cost = std::numeric_limits<double>::infinity();
            int best_mid = mid_options[0], best_end = end_options[0];
            auto record = [&](int m, int e, const Vec3d& mid, const Vec3d& end, bool has_mid, bool has_end,
                              double cost, double prior_cost) {
                if (!chosen)
                    return;
                LimbPlacement placement;
                placement.mid_root = m, placement.end_root = e, placement.limit_cost = cost;
                placement.prior_cost = prior_cost;
                placement.has_mid = has_mid, placement.has_end = has_end;
                placement.mid = mid - targets[limb.root], placement.end = end - targets[limb.root];
                chosen->placements[limb_index].push_back(placement);
            };
            if (chosen)
                chosen->placements[limb_index].clear();
            if (mid_options.size() * end_options.size() > 1)
            {
                if (!trunk_solved)
                {
                    std::vector<uchar> trunk_only(FEATURE_COUNT, 0);
                    for (int f : trunkFeatures())
                        trunk_only[f] = 1;
                    // The rigid trunk is the rest spine at the trunk's pose: solved by the IK only where it is held.
                    trunk_pose = !held_trunk && ctx.tuning.rigid_trunk_for_roots ? rigidTrunkPose(rigid, start)
                                                                                 : ik->solve(targets, trunk_only, start);
                    trunk_solved = true;
                }
                for (int m : mid_options)
                    for (int e : end_options)
                    {
                        Vec3d mid, end;
                        bool has_mid, has_end;
                        place(m, e, mid, end, has_mid, has_end);
                        std::vector<Vec3d> t = targets;
                        std::vector<uchar> p(FEATURE_COUNT, 0);
                        if (has_mid)
                            t[limb.mid] = mid, p[limb.mid] = 1;
                        if (has_end)
                            t[limb.end] = end, p[limb.end] = 1;
                        // How far the feasible pose must stay from the targets: zero when the limits allow them.
                        const std::vector<Vec3d> achieved =
                            posingFeatures(body, ik->solveLimbs(t, p, trunk_pose));
                        double cost = 0;
                        if (has_mid)
                            cost += norm(achieved[limb.mid] - mid);
                        if (has_end)
                            cost += norm(achieved[limb.end] - end);
                        // The pose prior judges the whole limb: only where both of its joints are placed, and one
                        // of them is open (a joint marked at its parent's depth is the user's word: with the
                        // prior also weighing those, the goal setting went from 46.4 to 51.0 mm rr-MPJPE).
                        double prior_cost = 0;
                        if (!ctx.pose_prior.empty() && has_mid && has_end &&
                            (sideLeftOpen(kf, limb.mid) || sideLeftOpen(kf, limb.end)))
                            prior_cost = ctx.tuning.pose_prior_weight * ctx.pose_prior->limbCost(limb.end, t);
                        record(m, e, mid, end, has_mid, has_end, cost, prior_cost);
                        if (cost + prior_cost < best_cost - 1e-9)
                        {
                            best_cost = cost + prior_cost;
                            best_mid = m;
                            best_end = e;
                        }
                    }
            }
            Vec3d mid, end;
            bool has_mid, has_end;
            place(best_mid, best_end, mid, end, has_mid, has_end);
            if (mid_options.size() * end_options.size() == 1)
                record(best_mid, best_end, mid, end, has_mid, has_end, 0.0, 0.0);
            if (has_mid)
                targets[limb.mid] = mid, present[limb.mid] = 1;
            if (has_end)
                targets[limb.end] = end, present[limb.end] = 1;
            if (chosen)
            {
                chosen->root[limb.mid] = best_mid;
                chosen->root[limb.end] = best_end;
            }
        }

        if (chosen)
        {
            chosen->targets = targets;
            chosen->present = present;
        }
        out.pose = ik->solve(targets, present, start);
        out.features = posingFeatures(body, out.pose);
        scoreReprojection(kf, camera, out);
    }
    catch (const cv::Exception& e)
    {
        markFailed(e, out);
    }
    return out;
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
