// This file is part of sportpose. PlayerFitter on one synthetic player (6 key-frames, 1 px marks, hints and
// contacts, stature unknown): the whole fit with the whole-body refinement beside the paper's sequence alone, and
// the annotator's cases: one key-frame re-solved from a warm start with the body known, and one solved the first
// time without hints.
#include <benchmark/benchmark.h>

#include <opencv2/sportpose/player_fitter.hpp>

#include "../test/synthetic_players.hpp"
#include "perf_tuning.hpp"

using namespace cv;
using namespace cv::sportpose;
using namespace sportpose_test;

namespace {

struct Player
{
    BodyDimensions body;
    ScenePlayer marks;
    KeyframeCameras cameras;
    std::vector<BodyPose> poses;
};

Player makePlayer(int keyframes, double hint_m = 0.03, bool same_depth = false)
{
    std::mt19937 rng(7);
    Player p;
    p.body = BodyDimensions(1.78);
    p.marks.id = "p";
    const JointLimits limits;
    PinholeCamera camera;
    for (int k = 0; k < keyframes; ++k)
    {
        p.poses.push_back(rigidTrunkPose(p.body, limits, rng, 0.4, 8 * CV_PI / 180));
        // A player crossing the floor at 2.2 m/s, not one that jumps about it (the root motion prior would fight
        // the marks, which no real clip makes it do).
        if (k > 0)
            for (int i = 0; i < 2; ++i)
                p.poses[k].root_position[i] = p.poses[0].root_position[i] + Vec2d(2, 1)[i] * (5 * k / 25.0);
        if (k == 0)
            camera = cameraOnPlayer(p.poses[0].root_position, p.body.stature(), 250, rng);
        p.marks.keyframes.push_back(markPlayer(p.body, p.poses[k], camera, 5 * k, 1.0, hint_m, 0.05, rng));
        if (same_depth)
            markSameDepth(p.marks.keyframes.back());
    }
    KeyframeCamera kc;
    kc.camera = camera;
    p.cameras.cameras.push_back(kc);
    return p;
}

PlayerFitter::Params params(bool refine, double root_acceleration_sigma = PlayerFitter::Params().root_acceleration_sigma)
{
    PlayerFitter::Params p;
    p.refine_whole_body = refine;
    p.root_acceleration_sigma = root_acceleration_sigma;
    return p;
}

// `off`: a setting beyond Params turned off (0), or empty.
void fitPlayer(benchmark::State& state, const PlayerFitter::Params& params, bool same_depth = false,
               bool no_contacts = false, const std::string& off = "")
{
    Player p = makePlayer(6, 0.03, same_depth);
    if (no_contacts)
        for (ScenePlayerKeyframe& k : p.marks.keyframes)
            k.contacts.assign(FEATURE_COUNT, 0);
    Ptr<PlayerFitter> fitter = PlayerFitter::create(params);
    if (!off.empty())
        fitter = withTuning(fitter, off, 0);
    for (auto _ : state)
    {
        const PlayerFit fit = fitter->fit(p.marks, p.cameras);
        benchmark::DoNotOptimize(fit.keyframes.data());
    }
}

void fitKeyframeWarm(benchmark::State& state, bool refine)
{
    const Player p = makePlayer(1);
    const Ptr<PlayerFitter> fitter = PlayerFitter::create(params(refine));
    const PinholeCamera camera = p.cameras.cameras[0].camera;
    const PlayerKeyframeFit start = fitter->fitKeyframe(p.marks.keyframes[0], camera, p.body, BodyPose());
    ScenePlayerKeyframe moved = p.marks.keyframes[0];
    moved.keypoints[FEATURE_L_WRIST] += Point2d(1, 0);  // the user drags a point by a pixel
    for (auto _ : state)
    {
        const PlayerKeyframeFit fit = fitter->fitKeyframe(moved, camera, p.body, start.pose);
        benchmark::DoNotOptimize(fit.features.data());
    }
}

// A key-frame solved the first time, without a pose to start from or a single hint: every limb's four root
// combinations are compared (the annotator's first solve of a new key-frame, at its worst).
void fitKeyframeCold(benchmark::State& state, bool refine)
{
    const Player p = makePlayer(1, 1e9);
    const Ptr<PlayerFitter> fitter = PlayerFitter::create(params(refine));
    const PinholeCamera camera = p.cameras.cameras[0].camera;
    for (auto _ : state)
    {
        const PlayerKeyframeFit fit = fitter->fitKeyframe(p.marks.keyframes[0], camera, p.body, BodyPose());
        benchmark::DoNotOptimize(fit.features.data());
    }
}

void BM_PlayerFitter_Fit_6Keyframes(benchmark::State& state) { fitPlayer(state, params(true)); }
void BM_PlayerFitter_Fit_6Keyframes_NoMotionPrior(benchmark::State& state) { fitPlayer(state, params(true, 0)); }
void BM_PlayerFitter_Fit_6Keyframes_NoTrunkMotionPrior(benchmark::State& state)
{
    fitPlayer(state, params(true), false, false, "trunk_acceleration_sigma");
}
void BM_PlayerFitter_Fit_6Keyframes_SequenceOnly(benchmark::State& state) { fitPlayer(state, params(false)); }
// Each key-frame's trunk the most upright, not the whole body's choice.
void BM_PlayerFitter_Fit_6Keyframes_NoTrunkChoice(benchmark::State& state)
{
    fitPlayer(state, params(true), false, false, "choose_trunk_by_body");
}
// The same marks with every unhinted limb joint also marked at its parent's depth (the scene's same_depth).
void BM_PlayerFitter_Fit_6Keyframes_SameDepth(benchmark::State& state) { fitPlayer(state, params(true), true); }
// The same marks without their contacts: the fitter guesses them (Params::infer_contacts) and fits again, or
// fits as marked.
void BM_PlayerFitter_Fit_6Keyframes_NoContacts(benchmark::State& state)
{
    fitPlayer(state, params(true), false, true);
}
void BM_PlayerFitter_Fit_6Keyframes_NoContacts_NotInferred(benchmark::State& state)
{
    PlayerFitter::Params p = params(true);
    p.infer_contacts = false;
    fitPlayer(state, p, false, true);
}
void BM_PlayerFitter_FitKeyframe_Warm(benchmark::State& state) { fitKeyframeWarm(state, true); }
void BM_PlayerFitter_FitKeyframe_Warm_SequenceOnly(benchmark::State& state) { fitKeyframeWarm(state, false); }
void BM_PlayerFitter_FitKeyframe_Cold_NoHints(benchmark::State& state) { fitKeyframeCold(state, true); }
void BM_PlayerFitter_FitKeyframe_Cold_NoHints_SequenceOnly(benchmark::State& state) { fitKeyframeCold(state, false); }

}  // namespace

BENCHMARK(BM_PlayerFitter_Fit_6Keyframes)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_PlayerFitter_Fit_6Keyframes_NoMotionPrior)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_PlayerFitter_Fit_6Keyframes_NoTrunkMotionPrior)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_PlayerFitter_Fit_6Keyframes_SequenceOnly)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_PlayerFitter_Fit_6Keyframes_NoTrunkChoice)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_PlayerFitter_Fit_6Keyframes_SameDepth)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_PlayerFitter_Fit_6Keyframes_NoContacts)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_PlayerFitter_Fit_6Keyframes_NoContacts_NotInferred)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_PlayerFitter_FitKeyframe_Warm)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PlayerFitter_FitKeyframe_Warm_SequenceOnly)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PlayerFitter_FitKeyframe_Cold_NoHints)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PlayerFitter_FitKeyframe_Cold_NoHints_SequenceOnly)->Unit(benchmark::kMillisecond);
