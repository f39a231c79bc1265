// This file is part of sportpose, a module in the style of OpenCV contrib.
// ConstrainedIKSkeleton: the five chains of the paper's section 3.1 in order, then the floor.
#include "precomp.hpp"

#include "opencv2/sportpose/skeleton.hpp"
#include "ik_solvers.hpp"

namespace cv {
namespace sportpose {

using namespace detail;

namespace {

void checkParams(const ConstrainedIKSkeleton::Params& p)
{
    CV_CheckGE(p.max_trunk_iterations, 0, "ConstrainedIKSkeleton: max_trunk_iterations must be >= 0");
    CV_CheckGE(p.floor_retries, 0, "ConstrainedIKSkeleton: floor_retries must be >= 0");
    CV_CheckGE(p.swivel_samples, 8, "ConstrainedIKSkeleton: swivel_samples must be >= 8");
    if (!(p.trunk_tolerance >= 0))
        CV_Error(Error::StsBadArg, "ConstrainedIKSkeleton: trunk_tolerance must be >= 0");
    if (!(p.trunk_restart_above >= 0))  // NaN too
        CV_Error(Error::StsBadArg, "ConstrainedIKSkeleton: trunk_restart_above must be >= 0");
}

void checkLimits(const JointLimits& l)
{
    CV_CheckEQ((int)l.joints.size(), (int)JOINT_COUNT, "ConstrainedIKSkeleton: limits need one entry per joint");
    const int hinges[] = {JOINT_L_ELBOW, JOINT_R_ELBOW, JOINT_L_KNEE, JOINT_R_KNEE};
    for (int j : hinges)
        if (l.joints[j].type != JointLimit::HINGE)
            CV_Error_(Error::StsBadArg, ("ConstrainedIKSkeleton: joint '%s' must be a hinge (the swivel IK needs it)",
                                         jointName(j).c_str()));
}

class ConstrainedIKSkeletonImpl CV_FINAL : public ConstrainedIKSkeleton
{
public:
    ConstrainedIKSkeletonImpl(const BodyDimensions& body, const JointLimits& limits, const Params& params)
        : table_(body)
    {
        setBody(body);
        setLimits(limits);
        setParams(params);
    }

    BodyDimensions getBody() const CV_OVERRIDE { return body_; }
    void setBody(const BodyDimensions& body) CV_OVERRIDE
    {
        table_ = BodyTable(body);  // validates every length
        body_ = body;
    }
    JointLimits getLimits() const CV_OVERRIDE { return limits_; }
    void setLimits(const JointLimits& limits) CV_OVERRIDE
    {
        checkLimits(limits);
        limits_ = limits;
    }
    Params getParams() const CV_OVERRIDE { return params_; }
    void setParams(const Params& params) CV_OVERRIDE
    {
        checkParams(params);
        params_ = params;
    }

    BodyPose solve(InputArray features, InputArray present, const BodyPose& initial) const CV_OVERRIDE
    {
        return solveTargets(readTargets(features, present, "solve"), initial);
    }

    BodyPose solveLimbs(InputArray features, InputArray present, const BodyPose& initial) const CV_OVERRIDE
    {
        const Targets targets = readTargets(features, present, "solveLimbs");
        PoseQ pose = toPoseQ(initial);
        const IKModel model{table_, limits_.joints, params_};
        Kin kin;
        forward(table_, pose, kin);
        for (const LimbChain& limb : kLimbs)
            solveLimb(model, limb, targets, pose, kin);
        return fromPoseQ(pose);
    }

    // The targets of solve() and solveLimbs() (@p caller names the method in errors).
    static Targets readTargets(InputArray features, InputArray present, const char* caller)
    {
        Mat pts = features.getMat();
        const int n = pts.checkVector(3);
        if (n != FEATURE_COUNT || (pts.depth() != CV_64F && pts.depth() != CV_32F))
            CV_Error_(Error::StsBadArg, ("ConstrainedIKSkeleton::%s: 'features' must hold 14 3D points "
                                         "(Vec3d/Vec3f or 14x3 float/double), in PosingFeature order", caller));
        Mat pts64;
        pts.convertTo(pts64, CV_64F);
        pts64 = pts64.reshape(1, FEATURE_COUNT);
        Targets targets;
        Mat mask;
        if (!present.empty())
        {
            const Mat m = present.getMat();
            if (m.checkVector(1) != FEATURE_COUNT)
                CV_Error_(Error::StsBadArg,
                          ("ConstrainedIKSkeleton::%s: 'present' must hold 14 flags or be empty", caller));
            m.reshape(1, FEATURE_COUNT).convertTo(mask, CV_32S);
        }
        for (int f = 0; f < FEATURE_COUNT; ++f)
        {
            targets.has[f] = mask.empty() || mask.at<int>(f) != 0;
            targets.p[f] = Vec3(pts64.at<double>(f, 0), pts64.at<double>(f, 1), pts64.at<double>(f, 2));
            if (targets.has[f] && !targets.p[f].allFinite())
                CV_Error_(Error::StsBadArg, ("ConstrainedIKSkeleton::%s: feature '%s' is not finite", caller,
                                             posingFeatureName(f).c_str()));
        }
        return targets;
    }

    BodyPose solve(const std::map<String, Vec3d>& features, const BodyPose& initial) const CV_OVERRIDE
    {
        Targets targets;
        for (const auto& kv : features)
        {
            const int f = posingFeatureIndex(kv.first);
            if (f < 0)
                CV_Error_(Error::StsBadArg, ("ConstrainedIKSkeleton::solve: unknown feature name '%s'",
                                             kv.first.c_str()));
            targets.has[f] = true;
            targets.p[f] = toVec(kv.second);
            if (!targets.p[f].allFinite())
                CV_Error_(Error::StsBadArg, ("ConstrainedIKSkeleton::solve: feature '%s' is not finite",
                                             kv.first.c_str()));
        }
        return solveTargets(targets, initial);
    }

    BodyPose enforceConstraints(const BodyPose& pose) const CV_OVERRIDE
    {
        const BodyPose feasible = limits_.project(pose);
        if (!params_.use_floor)
            return feasible;
        PoseQ q = toPoseQ(feasible);
        Kin kin;
        forward(table_, q, kin);
        if (lowestPoint(table_, kin, 0, JOINT_COUNT - 1) >= 0)
            return feasible;
        // What solve() does with the pose's own features as targets, without solving the trunk again: inside the
        // limits it already matches its own features, and a trunk solve from a pose whose limbs imply infeasible
        // roots may slide the trunk away (by decimetres, in milliseconds) instead of giving the pose back.
        Targets targets;
        for (int f = 0; f < FEATURE_COUNT; ++f)
        {
            targets.has[f] = true;
            targets.p[f] = featurePosition(table_, kin, f);
        }
        const IKModel model{table_, limits_.joints, params_};
        liftTrunkAboveFloor(q, kin);
        for (const LimbChain& limb : kLimbs)
            if (lowestPoint(table_, kin, limb.root, limb.end) < 0)  // only the limbs through the floor move
            {
                solveLimb(model, limb, targets, q, kin);
                forward(table_, q, kin);
            }
        liftBodyAboveFloor(q, kin);
        return fromPoseQ(q);
    }

    void write(FileStorage& fs) const CV_OVERRIDE
    {
        writeFormat(fs);
        fs << "name" << getDefaultName();
        sportpose::write(fs, "body", body_);
        sportpose::write(fs, "limits", limits_);
        fs << "params" << "{"
           << "use_floor" << (int)params_.use_floor << "max_trunk_iterations" << params_.max_trunk_iterations
           << "trunk_tolerance" << params_.trunk_tolerance << "floor_retries" << params_.floor_retries
           << "swivel_samples" << params_.swivel_samples << "trunk_restart_above" << params_.trunk_restart_above
           << "}";
    }

    void read(const FileNode& node) CV_OVERRIDE
    {
        BodyDimensions body = body_;
        JointLimits limits = limits_;
        Params params = params_;
        sportpose::read(node["body"], body, body_);
        sportpose::read(node["limits"], limits, limits_);
        const FileNode p = node["params"];
        if (!p.empty())
        {
            if (!p["use_floor"].empty())
                params.use_floor = (int)p["use_floor"] != 0;
            if (!p["max_trunk_iterations"].empty())
                params.max_trunk_iterations = (int)p["max_trunk_iterations"];
            if (!p["trunk_tolerance"].empty())
                params.trunk_tolerance = (double)p["trunk_tolerance"];
            if (!p["floor_retries"].empty())
                params.floor_retries = (int)p["floor_retries"];
            if (!p["swivel_samples"].empty())
                params.swivel_samples = (int)p["swivel_samples"];
            if (!p["trunk_restart_above"].empty())
                params.trunk_restart_above = (double)p["trunk_restart_above"];
        }
        setBody(body);
        setLimits(limits);
        setParams(params);
    }

    String getDefaultName() const CV_OVERRIDE { return "sportpose.ConstrainedIKSkeleton"; }

private:
    BodyPose solveTargets(const Targets& targets, const BodyPose& initial) const
    {
        PoseQ pose = toPoseQ(initial);
        const IKModel model{table_, limits_.joints, params_};
        Kin kin;
        forward(table_, pose, kin);
        // Chain 1, the trunk (rules 1-3).
        solveTrunk(model, targets, pose, kin);
        if (params_.use_floor)
            liftTrunkAboveFloor(pose, kin);
        // Chains 2-5 (rules 4-5): left leg, left arm, right leg, right arm.
        for (const LimbChain& limb : kLimbs)
            solveLimb(model, limb, targets, pose, kin);
        forward(table_, pose, kin);
        if (params_.use_floor)
            liftBodyAboveFloor(pose, kin);
        return fromPoseQ(pose);
    }

    // A trunk below the floor lifts the whole body (the pelvis feature corrected).
    void liftTrunkAboveFloor(PoseQ& pose, Kin& kin) const
    {
        double lowest = std::numeric_limits<double>::infinity();
        const int trunk_ranges[][2] = {{JOINT_PELVIS, JOINT_L_SHOULDER}, {JOINT_R_CLAVICLE, JOINT_R_SHOULDER},
                                       {JOINT_L_HIP, JOINT_L_HIP}, {JOINT_R_HIP, JOINT_R_HIP}};
        for (const auto& r : trunk_ranges)
            lowest = std::min(lowest, lowestPoint(table_, kin, r[0], r[1]));
        if (lowest < 0)
        {
            pose.root.z() += -lowest;
            forward(table_, pose, kin);
        }
    }

    // Whatever is still below the floor (a limb that could not be raised enough) lifts the body.
    void liftBodyAboveFloor(PoseQ& pose, Kin& kin) const
    {
        const double lowest = lowestPoint(table_, kin, 0, JOINT_COUNT - 1);
        if (lowest < 0)
        {
            pose.root.z() += -lowest;
            forward(table_, pose, kin);
        }
    }

    BodyDimensions body_;
    BodyTable table_;
    JointLimits limits_;
    Params params_;
};

}  // namespace

Ptr<ConstrainedIKSkeleton> ConstrainedIKSkeleton::create(const BodyDimensions& body, const JointLimits& limits,
                                                         const ConstrainedIKSkeleton::Params& params)
{
    return makePtr<ConstrainedIKSkeletonImpl>(body, limits, params);
}

}  // namespace sportpose
}  // namespace cv
