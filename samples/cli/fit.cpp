// This file is part of sportpose. `sportpose fit`: scene in, reconstruction out (README.md, "The command line").
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cmath>
#include <iomanip>
#include <iostream>

#include <opencv2/sportpose/bvh.hpp>
#include <opencv2/sportpose/errors.hpp>
#include <opencv2/sportpose/floor_tracking.hpp>
#include <opencv2/sportpose/reconstruction_io.hpp>
#include <opencv2/sportpose/scene.hpp>
#include <opencv2/sportpose/scene_solver.hpp>

#include "cli_common.hpp"

namespace sportpose_cli {

namespace {

const char* kUsage =
    "usage: sportpose fit SCENE -o RECON [--bvh DIR] [--json] [--video FILE] [--no-tracking]\n"
    "                     [--upright-prior DEG] [--motion-prior M/S2]\n"
    "                     [--trunk-spike DEG] [--trunk-motion-prior M/S2]\n"
    "                     [--hip-rotation-prior DEG] [--shoulder-rotation-prior DEG]\n"
    "                     [--no-inferred-contacts] [--guess-passes N] [--pose-prior PRIOR | --no-pose-prior]\n"
    "                     [--pose-prior-weight W] [--pose-prior-refinement-weight W]\n\n"
    "Reads a scene (what a user marked: floor rectangles or cameras, player key-points, balls; JSON, or YAML\n"
    "when the name ends in .yml/.yaml), solves the camera of every camera key-frame, fits every player and\n"
    "places every ball, and writes the reconstruction RECON (JSON): one entry per frame of the frame range for\n"
    "cameras, players and balls, the frames between key-frames interpolated (the scene's \"interpolation\":\n"
    "\"linear\", the default, or \"smooth\") with the joint limits and the floor applied again.\n"
    "A key-frame that cannot be solved is named on stderr (`warning: player p1, key-frame 12: why`) and in\n"
    "RECON (failed_keyframes); the rest is still solved. Exit 3 only when nothing at all could be solved.\n\n"
    "  -o, --output RECON  the reconstruction file to write (replaced atomically; untouched on failure)\n"
    "  --video FILE        the scene's video (default: its \"video\", relative to the scene's folder). With a\n"
    "                      camera.model \"ptz\" or \"free\" the floor is tracked through it from frame to frame\n"
    "                      and anchored at every camera key-frame: each frame between key-frames gets a\n"
    "                      measured camera (\"source\": \"tracked\", with its \"tracking_residual_px\") instead of\n"
    "                      one interpolated on the model\n"
    "  --no-tracking       do not track the floor: cameras between key-frames are interpolated on the model\n"
    "  --bvh DIR           also write DIR/<player id>.bvh for every player with a solved key-frame: the\n"
    "                      kinematic model's hierarchy, Y up, centimetres (BVH = 100 * world (x, z, -y)),\n"
    "                      one motion line per frame of the range, Frame Time 1/fps (Blender imports it)\n"
    "  --upright-prior DEG the scale of the prior that a trunk is near upright, degrees (default 18; 0 turns\n"
    "                      it off, for marks known to be exact, which a prior biases; PlayerFitter::Params::\n"
    "                      upright_sigma_deg)\n"
    "  --motion-prior M/S2 the spread of the prior on a player's root (pelvis) acceleration between key-frames,\n"
    "                      m/s^2 (default 5; 0 turns it off; PlayerFitter::Params::root_acceleration_sigma):\n"
    "                      it holds a key-frame without floor contacts (a jump) in line with its neighbours,\n"
    "                      and such a key-frame starts as far from the camera as its neighbours' contacts say\n"
    "  --trunk-spike DEG   solve again a key-frame whose trunk turns more than DEG away from where the key-frames\n"
    "                      on either side agree it is, and the first or last key-frame where it turns more than\n"
    "                      twice DEG from its one neighbour (default 40; 0 turns it off, for a player who twists\n"
    "                      and back within two key-frames; PlayerFitter::Params::trunk_spike_deg)\n"
    "  --trunk-motion-prior M/S2 the spread of the prior on the acceleration of a player's shoulders and hips\n"
    "                      relative to the pelvis between key-frames, m/s^2 (default 2; 0 turns it off;\n"
    "                      PlayerFitter::Params::trunk_acceleration_sigma): a trunk turn that the marks hardly\n"
    "                      see follows its neighbours'\n"
    "  --hip-rotation-prior DEG the spread of the prior that each hip's rotation (internal/external) is near\n"
    "                      neutral, degrees (default 17; 0 turns it off; PlayerFitter::Params::\n"
    "                      hip_rotation_sigma_deg): a bent knee points about where its pelvis faces\n"
    "  --shoulder-rotation-prior DEG the same for each shoulder's rotation (default 23; 0 turns it off;\n"
    "                      PlayerFitter::Params::shoulder_rotation_sigma_deg)\n"
    "  --no-inferred-contacts fit a player who has no floor contact marked as marked: by default each\n"
    "                      key-frame's lower ankle (and the other within 10 cm of it) is then taken to touch the\n"
    "                      floor, which pins the player's depth (PlayerFitter::Params::infer_contacts)\n"
    "  --guess-passes N    how many times those contacts (and the elbows' and wrists' hints the pose prior\n"
    "                      gives) are guessed again from the fit that stands on the last guesses, and the player\n"
    "                      fitted again (default 2; 1: once, from a fit without contacts; 0: the marks as\n"
    "                      they are; at most 10; PlayerFitter::Params::guess_passes). Each pass is a whole fit;\n"
    "                      the passes stop early where the guesses repeat\n"
    "  --pose-prior PRIOR  the limbs' pose prior (`sportpose train-pose-prior`), instead of the one that ships\n"
    "                      (PosePrior::createDefault(), learned from CMU motion capture): where no depth hint\n"
    "                      decides, each limb's near or far choice also weighs how likely the limb so placed is,\n"
    "                      and the elbows and wrists get the hints the prior prefers for a second fit\n"
    "                      (PlayerFitter::Params::pose_prior)\n"
    "  --no-pose-prior     weigh no pose prior: the marks, hints, joint limits and motion alone decide\n"
    "                      (PlayerFitter::Params::use_pose_prior)\n"
    "  --pose-prior-weight W metres per nat, the prior's weight against the joint limits and the limb's travel\n"
    "                      between key-frames (default 0.1; PlayerFitter::Params::pose_prior_weight); this and\n"
    "                      the next are refused with --no-pose-prior\n"
    "  --pose-prior-refinement-weight W the prior's weight in the whole-body refinement, per nat, where a\n"
    "                      key-point's squared error of one noise (2 px) costs a half (default 0.5; 0: off;\n"
    "                      PlayerFitter::Params::pose_prior_refinement_weight)\n"
    "  --json              print one JSON object on stdout:\n"
    "                      {\"frames\": frames of the scene's frame range (last - first + 1),\n"
    "                       \"keyframes\": distinct frame numbers that are a key-frame of any track (floor,\n"
    "                                    given camera, player or ball),\n"
    "                       \"players\": [{\"id\", \"reprojection_px_mean\", \"reprojection_px_max\" (over the\n"
    "                                    solved key-frames; null when none), \"failed_keyframes\": [frames]}],\n"
    "                       \"cameras\": {\"marked\", \"given\", \"tracked\", \"interpolated\", \"held\": how many\n"
    "                                   frames of the range had their camera so, \"tracking_residual_px_mean\",\n"
    "                                   \"tracking_residual_px_max\" (over the tracked frames; null when none)},\n"
    "                       \"seconds\": wall time from reading the scene to writing RECON}\n\n"
    "exit codes: 0 success, 2 bad usage or bad scene, 3 nothing could be solved\n";

struct FitOptions
{
    std::string scene, output, bvh_dir, video;
    bool json = false, tracking = true;
    SolverSettings solver;
};

FitOptions parse(Args& args)
{
    FitOptions o;
    std::vector<std::string> solver_options;  // the solver's options given, for checkSolverOptions()
    while (!args.empty())
    {
        const std::string a = args.next();
        if (a == "--help" || a == "-h")
        {
            std::cout << kUsage;
            std::exit(EXIT_OK);
        }
        else if (a == "-o" || a == "--output")
            o.output = args.value(a);
        else if (a == "--bvh")
            o.bvh_dir = args.value(a);
        else if (a == "--json")
            o.json = true;
        else if (a == "--video")
            o.video = args.value(a);
        else if (a == "--no-tracking")
            o.tracking = false;
        else if (parseSolverOption(args, a, o.solver))
            solver_options.push_back(a);
        else if (a.size() > 1 && a[0] == '-')
            throw CliError("fit: unknown option '" + a + "' (see sportpose fit --help)");
        else if (o.scene.empty())
            o.scene = a;
        else
            throw CliError("fit: more than one scene given ('" + o.scene + "' and '" + a + "')");
    }
    if (o.scene.empty())
        throw CliError("fit: the SCENE file is required (see sportpose fit --help)");
    checkSolverOptions(solver_options, o.solver);
    if (o.output.empty())
        throw CliError("fit: -o RECON is required");
    // Fail before the (slow) solve rather than after it.
    const size_t slash = o.output.find_last_of('/');
    const std::string dir = slash == std::string::npos ? "." : (slash == 0 ? "/" : o.output.substr(0, slash));
    if (::access(dir.c_str(), W_OK) != 0)
        throw CliError("-o: " + o.output + ": the folder " + dir + " does not exist or is not writable");
    if (!o.bvh_dir.empty() && ::access(o.bvh_dir.c_str(), W_OK) != 0)
        throw CliError("--bvh: the folder " + o.bvh_dir + " does not exist or is not writable");
    return o;
}

// A player id becomes a file name: it must not leave the folder or hide the file.
void checkBvhName(const std::string& id)
{
    if (id.empty() || id == "." || id == ".." || id.find('/') != std::string::npos || id[0] == '.')
        throw CliError("--bvh: player id \"" + id + "\" cannot be a file name (no '/', no leading '.')");
}

// Every player with something solved gets DIR/<id>.bvh; the names are checked before any file is written.
std::vector<std::string> writeBvhFiles(const cv::sportpose::Reconstruction& recon, const std::string& dir)
{
    using namespace cv::sportpose;
    for (const ReconstructionPlayer& p : recon.players)
        checkBvhName(p.id);
    std::vector<std::string> written;
    for (const ReconstructionPlayer& p : recon.players)
    {
        if (p.frames.empty())
        {
            std::cerr << "warning: player " << p.id << ": nothing solved, no BVH written\n";
            continue;
        }
        const std::string path = dir + "/" + p.id + ".bvh";
        writeBvh(path, bvhFromPlayer(p, recon.fps));
        written.push_back(path);
    }
    return written;
}

// Mean and largest reprojection error over a player's solved key-frames (the other frames have no marks).
struct Reprojection
{
    int keyframes = 0;
    double mean = 0, max = 0;
};

Reprojection reprojection(const cv::sportpose::ReconstructionPlayer& p)
{
    Reprojection r;
    for (const auto& f : p.frames)
        if (f.keyframe)
        {
            r.mean += f.reprojection_px;
            r.max = std::max(r.max, f.reprojection_px);
            ++r.keyframes;
        }
    if (r.keyframes)
        r.mean /= r.keyframes;
    return r;
}

/* The key-frame cameras, and with a moving camera model and a video, the floor tracked through it. A video the
scene names but that cannot be read is bad input: the user asked for it. */
cv::sportpose::KeyframeCameras sceneCameras(const cv::sportpose::Scene& scene, const FitOptions& o)
{
    using namespace cv::sportpose;
    const KeyframeCameras cameras = solveKeyframeCameras(scene);
    const std::string video = o.video.empty() ? scene.video_path : o.video;
    const int model = sceneCameraModel(scene);
    const bool moving = model == CAMERA_MODEL_PTZ || model == CAMERA_MODEL_FREE;
    if (!o.tracking || video.empty() || !moving)
        return cameras;
    try
    {
        return trackFloor(video, scene, cameras);
    }
    catch (const cv::Exception& e)
    {
        if (isUnsolvableGeometry(e))
            throw;
        throw CliError(std::string(e.err) + " (give the video with --video FILE, or solve without it: --no-tracking)");
    }
}

// How many frames of the range had their camera each way, and the tracking's residuals.
nlohmann::json cameraSources(const cv::sportpose::Reconstruction& recon)
{
    using namespace cv::sportpose;
    nlohmann::json j;
    for (int s = CAMERA_SOURCE_MARKED; s <= CAMERA_SOURCE_HELD; ++s)
        j[cameraSourceName(s)] = 0;
    double sum = 0, worst = 0;
    int tracked = 0;
    for (const ReconstructionCamera& c : recon.cameras)
    {
        j[cameraSourceName(c.source)] = j[cameraSourceName(c.source)].get<int>() + 1;
        if (c.source == CAMERA_SOURCE_TRACKED && std::isfinite(c.tracking_residual_px))
        {
            sum += c.tracking_residual_px;
            worst = std::max(worst, c.tracking_residual_px);
            ++tracked;
        }
    }
    j["tracking_residual_px_mean"] = tracked ? nlohmann::json(sum / tracked) : nlohmann::json();
    j["tracking_residual_px_max"] = tracked ? nlohmann::json(worst) : nlohmann::json();
    return j;
}

}  // namespace

int runFit(Args& args)
{
    const FitOptions o = parse(args);
    using namespace cv::sportpose;
    const cv::Ptr<PlayerFitter> fitter = o.solver.fitter();  // a bad --params file fails before the scene is read
    const auto start = std::chrono::steady_clock::now();
    const Scene scene = readScene(o.scene);
    const Reconstruction recon = reconstructScene(scene, sceneCameras(scene, o), fitter);
    writeReconstruction(o.output, recon);
    const std::vector<std::string> bvh_files = o.bvh_dir.empty() ? std::vector<std::string>()
                                                                 : writeBvhFiles(recon, o.bvh_dir);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

    for (const std::string& why : recon.camera_failures)
        std::cerr << "warning: " << why << "\n";
    for (const ReconstructionPlayer& p : recon.players)
        for (size_t i = 0; i < p.failed_keyframes.size(); ++i)
            std::cerr << "warning: player " << p.id << ", key-frame " << p.failed_keyframes[i] << ": "
                      << (i < p.failures.size() ? p.failures[i] : std::string("not solved")) << "\n";
    for (const ReconstructionBall& b : recon.balls)
        for (size_t i = 0; i < b.failed_keyframes.size(); ++i)
            std::cerr << "warning: ball " << b.id << ", key-frame " << b.failed_keyframes[i] << ": "
                      << (i < b.failures.size() ? b.failures[i] : std::string("not solved")) << "\n";

    const int frames = scene.frame_range[1] - scene.frame_range[0] + 1;
    const int keyframes = (int)sceneKeyframeFrames(scene).size();
    if (o.json)
    {
        nlohmann::json j;
        j["frames"] = frames;
        j["keyframes"] = keyframes;
        j["players"] = nlohmann::json::array();
        for (const ReconstructionPlayer& p : recon.players)
        {
            nlohmann::json pj;
            pj["id"] = p.id;
            const Reprojection r = reprojection(p);
            pj["reprojection_px_mean"] = r.keyframes ? nlohmann::json(r.mean) : nlohmann::json();
            pj["reprojection_px_max"] = r.keyframes ? nlohmann::json(r.max) : nlohmann::json();
            pj["failed_keyframes"] = p.failed_keyframes;
            j["players"].push_back(pj);
        }
        j["cameras"] = cameraSources(recon);
        j["seconds"] = seconds;
        printJson(j);
        return EXIT_OK;
    }

    std::cout << std::fixed << std::setprecision(2);
    std::cout << "scene        " << o.scene << ": frames " << scene.frame_range[0] << ".." << scene.frame_range[1]
              << " (" << frames << "), " << keyframes << " key-frames\n";
    const auto camera_keys =
        std::count_if(recon.cameras.begin(), recon.cameras.end(), [](const auto& c) { return c.keyframe; });
    std::cout << "cameras      " << camera_keys << " of " << camera_keys + (long)recon.failed_camera_keyframes.size()
              << " key-frames solved; focal " << recon.cameras[0].camera.fx << " px at frame "
              << recon.cameras[0].frame << "\n";
    const nlohmann::json sources = cameraSources(recon);
    if (sources["tracked"].get<int>() > 0)
        std::cout << "tracked      " << sources["tracked"].get<int>() << " frames from the video, residual mean "
                  << sources["tracking_residual_px_mean"].get<double>() << " px, max "
                  << sources["tracking_residual_px_max"].get<double>() << " px\n";
    for (const ReconstructionPlayer& p : recon.players)
    {
        // Key-frames inside the range only: the frames list also holds every interpolated frame.
        const Reprojection r = reprojection(p);
        std::cout << "player " << std::left << std::setw(6) << p.id << std::right << " " << r.keyframes << " of "
                  << r.keyframes + p.failed_keyframes.size() << " key-frames solved";
        if (r.keyframes)
            std::cout << ", reprojection mean " << r.mean << " px, max " << r.max << " px, stature "
                      << p.body.stature() << " m";
        std::cout << "\n";
    }
    for (const ReconstructionBall& b : recon.balls)
    {
        const auto placed = std::count_if(b.frames.begin(), b.frames.end(), [](const auto& f) { return f.keyframe; });
        std::cout << "ball " << std::left << std::setw(8) << b.id << std::right << " " << placed << " of "
                  << placed + (long)b.failed_keyframes.size() << " key-frames placed\n";
    }
    std::cout << "wrote        " << o.output << " in " << seconds << " s\n";
    for (const std::string& path : bvh_files)
        std::cout << "wrote        " << path << "\n";
    return EXIT_OK;
}

}  // namespace sportpose_cli
