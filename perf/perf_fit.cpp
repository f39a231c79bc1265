// This file is part of sportpose. The fit's budgets: one key-frame the first time (the annotator's click), a player
// over ten key-frames with hints, and a whole clip as `sportpose fit` solves it by default (automatic mode: no hints,
// no contacts), at 50 key-frames and at the first 25 of them, whose ratio tells how the cost grows.
#include <benchmark/benchmark.h>

#include <opencv2/sportpose/player_fitter.hpp>
#include <opencv2/sportpose/scene_solver.hpp>

#include "../test/synthetic_players.hpp"

using namespace cv;
using namespace cv::sportpose;
using namespace sportpose_test;

namespace {

// A synthetic player crossing the floor at 2.2 m/s: `keyframes` key-frames 5 frames apart, 1 px marks, depth hints
// beyond `hint_m` and contacts within 5 cm of the sole height.
struct Player
{
    BodyDimensions body;
    ScenePlayer marks;
    KeyframeCameras cameras;
};

Player makePlayer(int keyframes, double hint_m)
{
    std::mt19937 rng(7);
    Player p;
    p.body = BodyDimensions(1.78);
    p.marks.id = "p";
    const JointLimits limits;
    PinholeCamera camera;
    BodyPose first;
    for (int k = 0; k < keyframes; ++k)
    {
        BodyPose pose = rigidTrunkPose(p.body, limits, rng, 0.4, 8 * CV_PI / 180);
        if (k == 0)
        {
            first = pose;
            camera = cameraOnPlayer(pose.root_position, p.body.stature(), 250, rng);
        }
        for (int i = 0; i < 2; ++i)
            pose.root_position[i] = first.root_position[i] + Vec2d(2, 1)[i] * (5 * k / 25.0);
        p.marks.keyframes.push_back(markPlayer(p.body, pose, camera, 5 * k, 1.0, hint_m, 0.05, rng));
    }
    KeyframeCamera kc;
    kc.camera = camera;
    p.cameras.cameras.push_back(kc);
    return p;
}

// One key-frame, body known, no hints, nothing to start from.
void BM_Fit_Keyframe(benchmark::State& state)
{
    const Player p = makePlayer(1, 1e9);
    const Ptr<PlayerFitter> fitter = PlayerFitter::create();
    const PinholeCamera camera = p.cameras.cameras[0].camera;
    for (auto _ : state)
    {
        const PlayerKeyframeFit fit = fitter->fitKeyframe(p.marks.keyframes[0], camera, p.body, BodyPose());
        benchmark::DoNotOptimize(fit.features.data());
    }
}
// The fit's benchmarks time the wall clock (the fit runs independent key-frames on OpenCV's threads) and the
// process's CPU time (every thread's).
BENCHMARK(BM_Fit_Keyframe)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

// Ten key-frames, body estimated (stature unknown), hints and contacts marked.
void BM_Fit_Player_10Keyframes(benchmark::State& state)
{
    const Player p = makePlayer(10, 0.03);
    const Ptr<PlayerFitter> fitter = PlayerFitter::create();
    for (auto _ : state)
    {
        const PlayerFit fit = fitter->fit(p.marks, p.cameras);
        benchmark::DoNotOptimize(fit.keyframes.data());
    }
}
BENCHMARK(BM_Fit_Player_10Keyframes)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

// perf/data/cmu_131_02_auto.json, cut to its first `keyframes` key-frames (of the floor and of the player).
Scene clipScene(size_t keyframes)
{
    Scene s = readScene(SPORTPOSE_PERF_DATA_DIR "/cmu_131_02_auto.json");
    CV_Assert(s.players.size() == 1 && s.players[0].keyframes.size() >= keyframes);
    s.players[0].keyframes.resize(keyframes);
    const int last = s.players[0].keyframes.back().frame;
    std::vector<SceneFloorKeyframe> floor;
    for (const SceneFloorKeyframe& f : s.floor_keyframes)
        if (f.frame <= last)
            floor.push_back(f);
    s.floor_keyframes = floor;
    s.frame_range = Vec2i(s.frame_range[0], last);
    return s;
}

// `solve` on the clip of `keyframes` key-frames, once per iteration.
template <typename Solve>
void onClip(benchmark::State& state, size_t keyframes, Solve solve)
{
    const Scene scene = clipScene(keyframes);
    for (auto _ : state)
        benchmark::DoNotOptimize(solve(scene));
}

// The cameras of the same clip alone (its floor key-frames on the default "ptz" model), the first stage of the
// clip fits below.
size_t cameraCount(const Scene& scene) { return solveKeyframeCameras(scene).cameras.size(); }
void BM_KeyframeCameras_Clip_50Keyframes(benchmark::State& state) { onClip(state, 50, cameraCount); }
void BM_KeyframeCameras_Clip_25Keyframes(benchmark::State& state) { onClip(state, 25, cameraCount); }
BENCHMARK(BM_KeyframeCameras_Clip_50Keyframes)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_KeyframeCameras_Clip_25Keyframes)->Unit(benchmark::kMillisecond);

// A whole clip as `sportpose fit` solves it with its defaults: cameras, the player, every frame interpolated.
size_t playerCount(const Scene& scene) { return reconstructScene(scene).players.size(); }
void BM_Fit_Clip_50Keyframes_Auto(benchmark::State& state) { onClip(state, 50, playerCount); }
void BM_Fit_Clip_25Keyframes_Auto(benchmark::State& state) { onClip(state, 25, playerCount); }
BENCHMARK(BM_Fit_Clip_50Keyframes_Auto)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK(BM_Fit_Clip_25Keyframes_Auto)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

}  // namespace
