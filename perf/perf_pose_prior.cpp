// This file is part of sportpose. PosePrior: training on 2000 poses, one limb's cost, and the cost it adds to the
// annotator's first solve of a key-frame without hints (every limb's four root combinations judged), beside the
// same solve without a prior; a whole player's fit with it, with and without the choice of limb sides.
#include <benchmark/benchmark.h>

#include <opencv2/sportpose/player_fitter.hpp>
#include <opencv2/sportpose/pose_prior.hpp>

#include "../test/synthetic_players.hpp"
#include "perf_tuning.hpp"

using namespace cv;
using namespace cv::sportpose;
using namespace sportpose_test;

namespace {

// Poses of a random body within the joint limits (synthetic_players.hpp): what the prior is trained on here.
std::vector<std::vector<Vec3d> > syntheticPoses(int count)
{
    std::mt19937 rng(11);
    const BodyDimensions body(1.78);
    const JointLimits limits;
    std::vector<std::vector<Vec3d> > poses;
    for (int i = 0; i < count; ++i)
        poses.push_back(posingFeatures(body, rigidTrunkPose(body, limits, rng, 0.4, 8 * CV_PI / 180)));
    return poses;
}

Ptr<PosePrior> trainedPrior()
{
    static const Ptr<PosePrior> prior = [] {
        Ptr<PosePrior> p = PosePrior::create();
        p->train(syntheticPoses(2000));
        return p;
    }();
    return prior;
}

void BM_PosePrior_Train_2000Poses_12Components(benchmark::State& state)
{
    const std::vector<std::vector<Vec3d> > poses = syntheticPoses(2000);
    for (auto _ : state)
    {
        Ptr<PosePrior> prior = PosePrior::create(12);
        prior->train(poses);
        benchmark::DoNotOptimize(prior.get());
    }
}

void BM_PosePrior_LimbCost(benchmark::State& state)
{
    const Ptr<PosePrior> prior = trainedPrior();
    const std::vector<std::vector<Vec3d> > poses = syntheticPoses(64);
    size_t i = 0;
    for (auto _ : state)
    {
        benchmark::DoNotOptimize(prior->limbCost(FEATURE_R_WRIST, poses[i++ % poses.size()]));
    }
}

void fitColdKeyframe(benchmark::State& state, bool with_prior)
{
    std::mt19937 rng(7);
    const BodyDimensions body(1.78);
    const JointLimits limits;
    const BodyPose pose = rigidTrunkPose(body, limits, rng, 0.4, 8 * CV_PI / 180);
    const PinholeCamera camera = cameraOnPlayer(pose.root_position, body.stature(), 250, rng);
    const ScenePlayerKeyframe marks = markPlayer(body, pose, camera, 0, 1.0, 1e9, 0.05, rng);  // no hints
    PlayerFitter::Params params;
    params.use_pose_prior = with_prior;
    if (with_prior)
        params.pose_prior = trainedPrior();
    const Ptr<PlayerFitter> fitter = PlayerFitter::create(params);
    for (auto _ : state)
    {
        const PlayerKeyframeFit fit = fitter->fitKeyframe(marks, camera, body, BodyPose());
        benchmark::DoNotOptimize(fit.features.data());
    }
}

void BM_PosePrior_FitKeyframe_Cold_NoHints(benchmark::State& state) { fitColdKeyframe(state, false); }
void BM_PosePrior_FitKeyframe_Cold_NoHints_WithPrior(benchmark::State& state) { fitColdKeyframe(state, true); }

// fit() of six key-frames 0.2 s apart, each in a pose of its own, marked with 1 px of noise and no hints or
// contacts, with the prior: the whole player, with and without the choice of limb sides after the refinement.
void fitPlayerWithPrior(benchmark::State& state, bool choose_limb_sides)
{
    std::mt19937 rng(13);
    const BodyDimensions body(1.78);
    const JointLimits limits;
    ScenePlayer player;
    player.id = "p";
    PinholeCamera camera;
    for (int k = 0; k < 6; ++k)
    {
        BodyPose pose = rigidTrunkPose(body, limits, rng, 0.4, 8 * CV_PI / 180);
        pose.root_position[0] += 0.3 * k;
        standOnFloor(body, pose);
        if (k == 0)
            camera = cameraOnPlayer(pose.root_position, body.stature(), 250, rng);
        player.keyframes.push_back(markPlayer(body, pose, camera, 5 * k, 1.0, 1e9, 0.05, rng));
    }
    KeyframeCameras cameras;
    KeyframeCamera kc;
    kc.camera = camera;
    cameras.cameras.push_back(kc);
    PlayerFitter::Params params;
    params.pose_prior = trainedPrior();
    const Ptr<PlayerFitter> fitter = withTuning(PlayerFitter::create(params), "choose_limb_sides", choose_limb_sides);
    for (auto _ : state)
    {
        const PlayerFit fit = fitter->fit(player, cameras);
        benchmark::DoNotOptimize(fit.keyframes.data());
    }
}

void BM_PosePrior_Fit_6Keyframes(benchmark::State& state) { fitPlayerWithPrior(state, true); }
void BM_PosePrior_Fit_6Keyframes_NoLimbSideChoice(benchmark::State& state) { fitPlayerWithPrior(state, false); }

}  // namespace

BENCHMARK(BM_PosePrior_Train_2000Poses_12Components)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_PosePrior_LimbCost)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PosePrior_FitKeyframe_Cold_NoHints)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PosePrior_FitKeyframe_Cold_NoHints_WithPrior)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PosePrior_Fit_6Keyframes)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_PosePrior_Fit_6Keyframes_NoLimbSideChoice)->Unit(benchmark::kMillisecond)->Iterations(1);
