// This file is part of sportpose. `sportpose eval-mocap`, part 3: the command. The scene it
// synthesises goes through text, parseScene() and reconstructScene(), exactly what `sportpose fit` runs, so the
// solver sees nothing of the capture but the marks.
#include <chrono>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <cmath>

#include <opencv2/sportpose/body_model.hpp>
#include <opencv2/sportpose/scene.hpp>
#include <opencv2/sportpose/scene_solver.hpp>

#include "cli_common.hpp"
#include "eval_mocap.hpp"

namespace sportpose_cli {

namespace {

const char* kUsage =
    "usage: sportpose eval-mocap CLIP.bvh [--camera-height H] [--camera-distance D] [--player-height-px P]\n"
    "                            [--noise PX] [--keyframe-step N] [--hints] [--seed S] [--write-scene FILE]\n"
    "                            [--json] [--azimuth DEG] [--frames A B] [--fps F] [--image-size W H]\n"
    "                            [--unit M] [--corner-noise PX] [--stature] [--upright-prior DEG]\n"
    "                            [--motion-prior M/S2] [--trunk-spike DEG] [--no-same-depth]\n"
    "                            [--trunk-motion-prior M/S2] [--hip-rotation-prior DEG]\n"
    "                            [--shoulder-rotation-prior DEG] [--no-inferred-contacts] [--guess-passes N]\n"
    "                            [--pose-prior PRIOR] [--pose-prior-weight W] [--floor-step N]\n"
    "                            [--follow] [--zoom PCT]\n"
    "                            [--pose-prior-refinement-weight W]\n\n"
    "Places real motion capture on a floor, films it with a synthetic broadcast camera, writes the scene a user\n"
    "would have marked, solves it with the code of `sportpose fit` and scores the result against the capture.\n\n"
    "The clip is resampled to --fps, its lowest ankle put at the model's ankle height, and its floor track\n"
    "centred in a floor rectangle that holds it with a 1 m margin and is grown as far as the view allows (sides\n"
    "rounded down to 10 cm). The camera stands --camera-distance metres (horizontal) from the rectangle's centre,\n"
    "--camera-height above the floor, at --azimuth degrees about the vertical (0: on the -Y side looking along +Y),\n"
    "looking at the player's mid-height over the centre; its focal makes the capture's stature (estimated from its\n"
    "legs) --player-height-px tall there; principal point at the image centre. Marks on every key-frame (frames\n"
    "0, N, 2N, ...; the clip is cut after the last whole step): the four floor corners (Gaussian noise\n"
    "--corner-noise px) and the 14 key-points (--noise px); with --hints also the depth hints of elbows, wrists,\n"
    "knees and ankles where the joint is more than 3 cm nearer or farther than its parent along its line of sight\n"
    "(the solver's meaning, doc/multibody_fit.md), the others of them as at their parent's depth (same_depth),\n"
    "and the ankles below 11 cm as floor contacts.\n\n"
    "  CLIP.bvh              a BVH clip with a recognised skeleton (CMU, CMU-131, martial arts, Bandai-Namco)\n"
    "  --camera-height H     metres above the floor (default 12)\n"
    "  --camera-distance D   metres, horizontal, to the rectangle's centre (default 40)\n"
    "  --azimuth DEG         camera direction about Z (default 20)\n"
    "  --player-height-px P  the player's stature in pixels (default 250)\n"
    "  --image-size W H      pixels (default 1920 1080)\n"
    "  --noise PX            key-point noise, sigma per coordinate, pixels (default 0)\n"
    "  --corner-noise PX     floor-corner noise, sigma per coordinate, pixels (default 1)\n"
    "  --outliers P D        a share P of the key-point marks clicked wrongly, D pixels off their joint in a\n"
    "                        random direction (drawn from a stream of their own: the other marks are the same;\n"
    "                        default none)\n"
    "  --proposed            the key-point marks flagged \"proposed\" (as a detector's or a tracker's, which the\n"
    "                        solver reads as noisier, and under a robust loss)\n"
    "  --keyframe-step N     a key-frame every N frames (default 5)\n"
    "  --floor-step N        the floor marked every N frames instead (the clip is then cut after a whole step\n"
    "                        of both)\n"
    "  --follow              the camera turns on its head (fixed centre) to keep the player's pelvis, averaged\n"
    "                        over a second, in the middle of the picture\n"
    "  --zoom PCT            the focal swings up by PCT percent over 2 s and back over the next 2 s\n"
    "                        With --follow or --zoom the scene says camera.model \"ptz\" (and, zooming,\n"
    "                        intrinsics \"per_keyframe\"), and each floor key-frame marks the rectangle's corners\n"
    "                        in view as points and its sides in view as lines (6 points each)\n"
    "                        Otherwise it says camera.model \"independent\" and the floor key-frames mark its\n"
    "                        four corners\n"
    "  --hints               mark depth hints and floor contacts (default: automatic mode, none)\n"
    "  --no-same-depth       with --hints, leave the joints within 3 cm of their parent's depth unmarked\n"
    "                        (only the nearer and farther hints)\n"
    "  --stature             write the capture's standing height into the scene (sole to the top of the head:\n"
    "                        the legs, the longest pelvis-to-head distance of the clip and the model's ankle\n"
    "                        and head top; default: the stature is unknown to the solver)\n"
    "  --frames A B          only frames A..B of the resampled clip (default: all)\n"
    "  --fps F               the scene's frame rate (default 25)\n"
    "  --unit M              metres per BVH unit (default: detected from the skeleton)\n"
    "  --seed S              seed of the noise (default 1)\n"
    "  --write-scene FILE    also write the scene (JSON, doc/formats.md), e.g. for `sportpose fit`\n"
    "  --upright-prior DEG   the solver's prior that a trunk is near upright, degrees (default 18; 0: off;\n"
    "                        as `sportpose fit --upright-prior`)\n"
    "  --motion-prior M/S2   the solver's prior on the root's acceleration between key-frames, m/s^2 (default\n"
    "                        5; 0: off; as `sportpose fit --motion-prior`)\n"
    "  --trunk-spike DEG     the solver's repair of a key-frame whose trunk turns away from its neighbours'\n"
    "                        (default 40; 0: off; as `sportpose fit --trunk-spike`)\n"
    "  --trunk-motion-prior M/S2 the solver's prior on the acceleration of the shoulders and hips relative to\n"
    "                        the pelvis between key-frames (default 2; 0: off; as `sportpose fit`)\n"
    "  --hip-rotation-prior DEG the solver's prior that each hip's rotation is near neutral, degrees\n"
    "                        (default 17; 0: off; as `sportpose fit --hip-rotation-prior`)\n"
    "  --shoulder-rotation-prior DEG the same for each shoulder's rotation (default 23; 0: off)\n"
    "  --no-inferred-contacts in automatic mode, leave the solver without contacts (by default it takes each\n"
    "                        key-frame's lower ankle as on the floor; as `sportpose fit --no-inferred-contacts`)\n"
    "  --guess-passes N      how many times those contacts (in automatic mode) and a --pose-prior's hints are\n"
    "                        guessed again from the fit that stands on the last guesses (default 2; 0-10; as\n"
    "                        `sportpose fit --guess-passes`)\n"
    "  --pose-prior PRIOR    the solver's pose prior (as `sportpose fit --pose-prior`); train it on other\n"
    "                        subjects than the clip's (`sportpose train-pose-prior`, scripts/eval_mocap_grid.sh).\n"
    "                        Without it no prior is weighed: the one `sportpose fit` weighs by default learned\n"
    "                        the CMU clips, so it would be scored on what it was trained on\n"
    "  --pose-prior-weight W its weight, metres per nat (default 0.1; as `sportpose fit`; needs --pose-prior)\n"
    "  --pose-prior-refinement-weight W its weight in the whole-body refinement (default 0.5; as `sportpose fit`;\n"
    "                        needs --pose-prior)\n"
    "  --json                print one JSON object on stdout:\n"
    "                        {\"frames\", \"keyframes\", \"rr_mpjpe_mm\" (root-relative: pelvis aligned,\n"
    "                         Human3.6M protocol 1, mean over all 14 joints, the pelvis counting 0),\n"
    "                         \"keyframe_rr_mpjpe_mm\", \"pa_mpjpe_mm\" (Procrustes with scale, per frame),\n"
    "                         \"mpjpe_mm\" (absolute), \"root_error_mm\" (absolute pelvis error),\n"
    "                         \"bone_length_error_pct\" (thighs, shanks, upper arms, forearms, hip width),\n"
    "                         \"focal_error_pct\" (|mean key-frame focal / true - 1|), \"seconds\" (parsing and\n"
    "                         solving the scene), and diagnostics: keyframe_/inbetween_ figures, per-joint\n"
    "                         root-relative errors, errors along and across the line of sight, trunk rotation\n"
    "                         errors (also per key-frame, with its root-relative error), key-frames off\n"
    "                         by > 30 degrees and planar trunk flips, fitted and true bone lengths and\n"
    "                         trunk spans (pelvis to head, to the shoulders, shoulder width), focal_px,\n"
    "                         stature_m, the set-up}\n\n"
    "exit codes: 0 success, 2 bad usage or input (also a clip that does not fit in the view), 3 unsolvable\n";

// As `sportpose fit`'s, but without the shipped pose prior where no --pose-prior is given: it learned the CMU clips.
SolverSettings evalSolverSettings()
{
    SolverSettings s;
    s.shipped_prior = false;
    return s;
}

struct Options
{
    EvalMocapSetup setup;
    std::string write_scene;
    bool json = false;
    SolverSettings solver = evalSolverSettings();  // the solver's, as `sportpose fit` sets them
};

double positive(Args& args, const std::string& option)
{
    const double v = args.numbers(option, 1)[0];
    if (!(v > 0))
        throw CliError(option + ": must be > 0");
    return v;
}

int integer(double v, const std::string& option, int min_value)
{
    if (v != std::floor(v) || v < min_value || v > 1e9)
        throw CliError(option + ": expects an integer >= " + std::to_string(min_value));
    return (int)v;
}

Options parse(Args& args)
{
    Options o;
    EvalMocapSetup& s = o.setup;
    std::vector<std::string> solver_options;  // the solver's options given, for checkSolverOptions()
    while (!args.empty())
    {
        const std::string a = args.next();
        if (a == "--help" || a == "-h")
        {
            std::cout << kUsage;
            std::exit(EXIT_OK);
        }
        else if (a == "--camera-height")
            s.camera_height = positive(args, a);
        else if (a == "--camera-distance")
            s.camera_distance = positive(args, a);
        else if (a == "--azimuth")
            s.azimuth_deg = args.numbers(a, 1)[0];
        else if (a == "--player-height-px")
            s.player_height_px = positive(args, a);
        else if (a == "--image-size")
        {
            const std::vector<double> v = args.numbers(a, 2);
            s.image_size = cv::Size(integer(v[0], a, 16), integer(v[1], a, 16));
        }
        else if (a == "--noise" || a == "--corner-noise")
        {
            const double v = args.numbers(a, 1)[0];
            if (v < 0)
                throw CliError(a + ": must be >= 0");
            (a == "--noise" ? s.noise_px : s.corner_noise_px) = v;
        }
        else if (a == "--proposed")
            s.proposed = true;
        else if (a == "--outliers")
        {
            const std::vector<double> v = args.numbers(a, 2);
            if (!(v[0] >= 0 && v[0] <= 1) || !(v[1] >= 0))
                throw CliError(a + ": the share must be in [0, 1] and the distance >= 0");
            s.outlier_share = v[0];
            s.outlier_px = v[1];
        }
        else if (a == "--keyframe-step")
            s.keyframe_step = integer(args.numbers(a, 1)[0], a, 1);
        else if (a == "--floor-step")
            s.floor_step = integer(args.numbers(a, 1)[0], a, 1);
        else if (a == "--follow")
            s.follow = true;
        else if (a == "--zoom")
        {
            s.zoom_pct = args.numbers(a, 1)[0];
            if (!(s.zoom_pct > -50 && s.zoom_pct <= 200))
                throw CliError("--zoom: the focal's swing must be in (-50, 200] percent");
        }
        else if (a == "--hints")
            s.hints = true;
        else if (a == "--no-same-depth")
            s.same_depth = false;
        else if (a == "--stature")
            s.give_stature = true;
        else if (a == "--frames")
        {
            const std::vector<double> v = args.numbers(a, 2);
            s.first_frame = integer(v[0], a, 0);
            s.last_frame = integer(v[1], a, 0);
            if (s.last_frame < s.first_frame)
                throw CliError("--frames: the last frame comes before the first");
        }
        else if (a == "--fps")
            s.fps = positive(args, a);
        else if (a == "--unit")
            s.unit = positive(args, a);
        else if (a == "--seed")
            s.seed = (unsigned long long)integer(args.numbers(a, 1)[0], a, 0);
        else if (a == "--write-scene")
            o.write_scene = args.value(a);
        else if (a == "--json")
            o.json = true;
        else if (parseSolverOption(args, a, o.solver))
            solver_options.push_back(a);
        else if (a.size() > 1 && a[0] == '-')
            throw CliError("eval-mocap: unknown option '" + a + "' (see sportpose eval-mocap --help)");
        else if (s.clip.empty())
            s.clip = a;
        else
            throw CliError("eval-mocap: more than one clip given ('" + s.clip + "' and '" + a + "')");
    }
    if (s.clip.empty())
        throw CliError("eval-mocap: the CLIP.bvh file is required (see sportpose eval-mocap --help)");
    checkSolverOptions(solver_options, o.solver);
    return o;
}

void printSummary(const Options& o, const MocapScene& ms, const nlohmann::json& j)
{
    auto num = [&](const char* key) {
        std::ostringstream s;
        s << std::fixed << std::setprecision(1);
        if (j[key].is_number())
            s << j[key].get<double>();
        else
            s << "n/a";
        return s.str();
    };
    const EvalMocapSetup& s = o.setup;
    std::cout << "clip         " << s.clip << " (" << ms.skeleton << " skeleton, " << std::fixed
              << std::setprecision(1) << ms.source_fps << " fps -> " << s.fps << " fps), " << j["frames"]
              << " frames, " << j["keyframes"] << " key-frames (every " << s.keyframe_step << ")\n";
    std::cout << "camera       " << s.camera_height << " m high, " << s.camera_distance << " m away, azimuth "
              << s.azimuth_deg << " deg, focal " << ms.camera.fx << " px (" << s.image_size.width << "x"
              << s.image_size.height << "), player " << s.player_height_px << " px tall (stature "
              << std::setprecision(2) << ms.stature << " m), floor rectangle " << ms.rectangle.width << " x "
              << ms.rectangle.height << " m\n";
    std::cout << "marks        noise " << s.noise_px << " px, corners " << s.corner_noise_px << " px, ";
    if (s.outlier_share > 0)
        std::cout << 100 * s.outlier_share << " % of the key-points " << s.outlier_px << " px off, ";
    if (s.proposed)
        std::cout << "proposed, ";
    std::cout << (s.hints ? "depth hints and contacts" : "automatic (no hints, no contacts)") << ", seed " << s.seed
              << "\n";
    std::cout << "root-rel.    MPJPE " << num("rr_mpjpe_mm") << " mm all frames, " << num("keyframe_rr_mpjpe_mm")
              << " mm key-frames, " << num("inbetween_rr_mpjpe_mm") << " mm in between\n";
    std::cout << "PA-MPJPE     " << num("pa_mpjpe_mm") << " mm all frames, " << num("keyframe_pa_mpjpe_mm")
              << " mm key-frames\n";
    std::cout << "absolute     MPJPE " << num("mpjpe_mm") << " mm, pelvis " << num("root_error_mm") << " mm ("
              << num("root_depth_error_mm") << " mm along the line of sight, " << num("root_lateral_error_mm")
              << " mm across)\n";
    std::cout << "body         bone lengths " << num("bone_length_error_pct") << " % off, stature "
              << std::setprecision(2) << j["stature_m"].get<double>() << " m\n";
    std::cout << "camera fit   focal " << num("focal_px") << " px (" << num("focal_error_pct") << " % off)\n";
    std::cout << "trunk        rotation error median " << num("trunk_rotation_error_deg_median") << " deg, max "
              << num("trunk_rotation_error_deg_max") << " deg, " << j["trunk_flip_keyframes"]
              << " key-frames off by more than 30 deg, " << j["trunk_planar_flip_keyframes"]
              << " with the planar ambiguity's other branch\n";
    std::cout << "per joint    root-relative mm:";
    for (int i = 1; i < cv::sportpose::FEATURE_COUNT; ++i)
    {
        const std::string name = cv::sportpose::posingFeatureName(i);
        const auto& v = j["per_joint_rr_mm"][name];
        std::cout << " " << name << " " << std::setprecision(0) << (v.is_number() ? v.get<double>() : NAN);
    }
    std::cout << "\n";
    if (!j["failed_keyframes"].empty())
        std::cout << "failed       key-frames " << j["failed_keyframes"].dump() << "\n";
    std::cout << "solved in    " << std::setprecision(2) << j["seconds"].get<double>() << " s\n";
}

}  // namespace

int runEvalMocap(Args& args)
{
    const Options o = parse(args);
    using namespace cv::sportpose;
    const cv::Ptr<PlayerFitter> fitter = o.solver.fitter();
    const PlayerFitter::Params params = fitter->getParams();
    const MocapScene ms = synthesizeMocapScene(o.setup);
    const std::string text = ms.scene.dump(1);
    if (!o.write_scene.empty())
        writeFileAtomically(o.write_scene, text);

    // Only the scene text reaches the solver, through the same two calls as `sportpose fit`.
    const auto start = std::chrono::steady_clock::now();
    const Scene scene = parseScene(text, false, o.write_scene.empty() ? std::string("eval-mocap scene") : o.write_scene);
    const Reconstruction recon = reconstructScene(scene, fitter);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    for (const ReconstructionPlayer& p : recon.players)
        for (size_t i = 0; i < p.failed_keyframes.size(); ++i)
            std::cerr << "warning: key-frame " << p.failed_keyframes[i] << ": "
                      << (i < p.failures.size() ? p.failures[i] : std::string("not solved")) << "\n";

    nlohmann::json j = scoreMocapReconstruction(ms, recon);
    j["seconds"] = seconds;
    const EvalMocapSetup& s = o.setup;
    j["setup"] = {{"clip", s.clip},
                  {"skeleton", ms.skeleton},
                  {"source_fps", ms.source_fps},
                  {"fps", s.fps},
                  {"camera_height", s.camera_height},
                  {"camera_distance", s.camera_distance},
                  {"azimuth_deg", s.azimuth_deg},
                  {"player_height_px", s.player_height_px},
                  {"image_size", {s.image_size.width, s.image_size.height}},
                  {"noise_px", s.noise_px},
                  {"corner_noise_px", s.corner_noise_px},
                  {"outlier_share", s.outlier_share},
                  {"outlier_px", s.outlier_px},
                  {"proposed", s.proposed},
                  {"keyframe_step", s.keyframe_step},
                  {"hints", s.hints},
                  {"same_depth", s.hints && s.same_depth},
                  {"stature_given", s.give_stature},
                  {"seed", s.seed},
                  {"upright_prior_deg", params.upright_sigma_deg},
                  {"motion_prior_ms2", params.root_acceleration_sigma},
                  {"trunk_spike_deg", tuningValue(*fitter, "trunk_spike_deg")},
                  {"trunk_motion_prior_ms2", tuningValue(*fitter, "trunk_acceleration_sigma")},
                  {"hip_rotation_prior_deg", tuningValue(*fitter, "hip_rotation_sigma_deg")},
                  {"shoulder_rotation_prior_deg", tuningValue(*fitter, "shoulder_rotation_sigma_deg")},
                  {"inferred_contacts", params.infer_contacts && !s.hints},
                  {"guess_passes", tuningValue(*fitter, "guess_passes")},
                  {"pose_prior_poses", params.pose_prior ? params.pose_prior->getTrainingPoses() : 0},
                  {"pose_prior_weight", tuningValue(*fitter, "pose_prior_weight")},
                  {"pose_prior_refinement_weight", tuningValue(*fitter, "pose_prior_refinement_weight")},
                  {"rectangle", {ms.rectangle.width, ms.rectangle.height}}};
    if (o.json)
        printJson(j);
    else
        printSummary(o, ms, j);
    return EXIT_OK;
}

}  // namespace sportpose_cli
