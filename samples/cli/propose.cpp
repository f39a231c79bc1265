// This file is part of sportpose. `sportpose propose`: each player's marks carried by optical flow from its nearest
// marked key-frame to the frames asked for, written as proposed key-frames.
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/sportpose/body_model.hpp>
#include <opencv2/sportpose/interlacing.hpp>
#include <opencv2/sportpose/keypoint_propagation.hpp>
#include <opencv2/sportpose/reconstruction_io.hpp>
#include <opencv2/videoio.hpp>

#include "cli_common.hpp"
#include "scene_edit.hpp"

namespace sportpose_cli {

namespace {

using namespace cv::sportpose;

const char* kUsage =
    "usage: sportpose propose SCENE --video V --frames LIST -o SCENE2 [--player ID] [--recon RECON]\n"
    "                         [--per-joint] [--json]\n\n"
    "Carries each player's marks from its nearest marked key-frame (before or after) to every frame of LIST by\n"
    "optical flow through the frames between (pyramidal Lucas-Kanade, each bone moved with its own texture,\n"
    "a forward-backward check on every frame; cv::sportpose::propagateSkeleton), and writes them as key-frames\n"
    "flagged \"proposed\": true, which `fit` weighs as marks with a larger noise and the annotator shows for the\n"
    "user to accept or correct. A point the check rejects is left unmarked. A frame where the user marked the\n"
    "player is kept as it is; a proposed key-frame there is replaced.\n\n"
    "  SCENE               the scene (JSON or YAML); its video's frames are numbered from 0\n"
    "  --video V           the video the scene was marked on (anything cv::VideoCapture reads)\n"
    "  --frames LIST       frame numbers: 10,15,20 or ranges FIRST-LAST or FIRST-LAST:STEP (10-40:5)\n"
    "  -o, --output SCENE2 the scene written (JSON; replaced atomically, untouched on any error)\n"
    "  --player ID         carry this player's marks only (default: every player)\n"
    "  --recon RECON       a reconstruction of the scene (`sportpose fit`): a point whose track is lost is\n"
    "                      proposed where the reconstruction projects it on that frame\n"
    "  --per-joint         track each point alone (cv::sportpose::propagateKeypoints) instead of by bones\n"
    "  --json              print {\"players\": [{\"id\", \"proposed\": [{\"frame\", \"from\", \"carried\",\n"
    "                      \"from_recon\", \"lost\"}], \"kept\"}]} on stdout\n\n"
    "exit codes: 0 success, 2 bad usage, bad scene, unreadable video (nothing written)\n";

struct ProposeOptions
{
    std::string scene, video, output, player, recon;
    std::vector<int> frames;
    bool per_joint = false, json = false;
};

int frameNumber(const std::string& text)
{
    const double v = parseNumber(text, "--frames");
    if (v != std::floor(v) || v < 0 || v > 1e9)
        throw CliError("--frames: '" + text + "' is not a frame number (a whole number >= 0)");
    return (int)v;
}

std::vector<int> parseFrames(const std::string& list)
{
    std::set<int> frames;
    std::stringstream in(list);
    for (std::string item; std::getline(in, item, ',');)
    {
        if (item.empty())
            throw CliError("--frames: an empty item in '" + list + "'");
        const size_t dash = item.find('-', 1);
        if (dash == std::string::npos)
        {
            frames.insert(frameNumber(item));
            continue;
        }
        const size_t colon = item.find(':', dash);
        const int first = frameNumber(item.substr(0, dash));
        const int last = frameNumber(item.substr(dash + 1, colon == std::string::npos ? std::string::npos : colon - dash - 1));
        const int step = colon == std::string::npos ? 1 : frameNumber(item.substr(colon + 1));
        if (first > last || step < 1)
            throw CliError("--frames: '" + item + "' is not FIRST-LAST[:STEP] with FIRST <= LAST and STEP >= 1");
        for (int f = first; f <= last; f += step)
            frames.insert(f);
    }
    if (frames.empty())
        throw CliError("--frames: no frame given");
    return std::vector<int>(frames.begin(), frames.end());
}

ProposeOptions parse(Args& args)
{
    ProposeOptions o;
    while (!args.empty())
    {
        const std::string a = args.next();
        if (a == "--help" || a == "-h")
        {
            std::cout << kUsage;
            std::exit(EXIT_OK);
        }
        else if (a == "--video")
            o.video = args.value(a);
        else if (a == "--frames")
            o.frames = parseFrames(args.value(a));
        else if (a == "-o" || a == "--output")
            o.output = args.value(a);
        else if (a == "--player")
            o.player = args.value(a);
        else if (a == "--recon")
            o.recon = args.value(a);
        else if (a == "--per-joint")
            o.per_joint = true;
        else if (a == "--json")
            o.json = true;
        else if (a.size() > 1 && a[0] == '-')
            throw CliError("propose: unknown option '" + a + "' (see sportpose propose --help)");
        else if (o.scene.empty())
            o.scene = a;
        else
            throw CliError("propose: more than one scene given ('" + o.scene + "' and '" + a + "')");
    }
    if (o.scene.empty())
        throw CliError("propose: the SCENE file is required (see sportpose propose --help)");
    if (o.video.empty())
        throw CliError("propose: --video V is required");
    if (o.frames.empty())
        throw CliError("propose: --frames LIST is required");
    checkSceneOutput("-o", o.output);
    return o;
}

// One proposal to make: a player's marks carried from a key-frame to a frame.
struct Job
{
    size_t player;
    int source_keyframe;  // index into the player's key-frames
    int from, to;         // frames
};

// The user's key-frame of the player nearest `frame` in time (the earlier on a tie); -1 when the player has none.
int nearestMarked(const ScenePlayer& player, int frame)
{
    int best = -1;
    for (size_t k = 0; k < player.keyframes.size(); ++k)
    {
        if (player.keyframes[k].proposed)
            continue;
        if (best < 0 || std::abs(player.keyframes[k].frame - frame) < std::abs(player.keyframes[best].frame - frame))
            best = (int)k;
    }
    return best;
}

// Opens the video with stderr held off meanwhile: libav's demuxers and the back-ends OpenCV tries in turn print
// their own refusals, and the error is ours to say, once.
bool openQuietly(cv::VideoCapture& capture, const std::string& path)
{
    cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
    std::fflush(stderr);
    const int saved = ::dup(2), null = ::open("/dev/null", O_WRONLY);
    if (saved >= 0 && null >= 0)
        ::dup2(null, 2);
    // FFmpeg reads videos and image sequences; OpenCV's own image-sequence reader is the fallback. Not every
    // back-end: some probe cameras (libusb, libdc1394) on a name they cannot open, and never free what they took.
    const bool ok = capture.open(path, cv::CAP_FFMPEG) || capture.open(path, cv::CAP_IMAGES);
    std::fflush(stderr);
    if (saved >= 0)
    {
        ::dup2(saved, 2);
        ::close(saved);
    }
    if (null >= 0)
        ::close(null);
    return ok;
}

// The grey frames the jobs go through, read once in order (seeking is slow and not frame-exact in every codec).
std::map<int, cv::Mat> readFrames(const std::string& path, const std::vector<Job>& jobs, cv::Size size)
{
    std::set<int> needed;
    for (const Job& j : jobs)
        for (int f = std::min(j.from, j.to); f <= std::max(j.from, j.to); ++f)
            needed.insert(f);
    std::map<int, cv::Mat> frames;
    if (needed.empty())
        return frames;
    cv::VideoCapture capture;
    if (!openQuietly(capture, path))
        throw CliError("--video: " + path + ": cannot read it as a video, an image sequence or an image");
    cv::Mat frame;
    for (int f = 0; f <= *needed.rbegin(); ++f)
    {
        if (!capture.read(frame) || frame.empty())
            throw CliError("--video: " + path + ": has no frame " + std::to_string(f) + " (it ends at frame " +
                           std::to_string(f - 1) + ")");
        if (frame.size() != size)
            throw CliError(cv::format("--video: %s: its frames are %dx%d, the scene's image_size is %dx%d", path.c_str(),
                                      frame.cols, frame.rows, size.width, size.height));
        if (needed.count(f))
        {
            cv::Mat grey;
            if (frame.channels() == 3)
                cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
            else
                grey = frame.clone();
            if (grey.depth() == CV_8U && grey.rows >= 3 && cv::sportpose::looksInterlaced(grey))
                cv::sportpose::keepTopField(grey, grey);  // as the annotator shows it and the floor tracker follows it
            frames[f] = grey;
        }
    }
    return frames;
}

// Where the reconstruction projects each feature of a player at a frame; empty when it has no such frame.
std::vector<cv::Point2d> projected(const Reconstruction& r, const std::string& id, int frame)
{
    const ReconstructionCamera* camera = nullptr;
    for (const ReconstructionCamera& c : r.cameras)
        if (c.frame == frame)
            camera = &c;
    if (!camera)
        return {};
    for (const ReconstructionPlayer& p : r.players)
        if (p.id == id)
            for (const ReconstructionPlayerFrame& f : p.frames)
                if (f.frame == frame && f.joints.size() == FEATURE_COUNT)
                {
                    std::vector<cv::Point2d> out;
                    for (const cv::Vec3d& j : f.joints)
                    {
                        if (camera->camera.toCamera(j)[2] <= 1e-3)
                            return {};  // behind the camera: no image
                        out.push_back(camera->camera.project(j));
                    }
                    return out;
                }
    return {};
}

struct Outcome
{
    int frame, from, carried, from_recon, lost;
};

}  // namespace

int runPropose(Args& args)
{
    const ProposeOptions o = parse(args);
    EditedScene edit = readEditedScene(o.scene);
    const Scene& scene = edit.scene;
    Reconstruction recon;
    if (!o.recon.empty())
        recon = readReconstruction(o.recon);
    std::vector<size_t> players;
    for (size_t p = 0; p < scene.players.size(); ++p)
        if (o.player.empty() || scene.players[p].id == o.player)
            players.push_back(p);
    if (players.empty())
        throw CliError("--player: " + o.player + " is not a player of " + o.scene);

    std::vector<Job> jobs;
    std::map<size_t, int> kept;
    for (size_t p : players)
        for (int frame : o.frames)
        {
            const int k = sceneKeyframeIndex(scene, p, frame);
            if (k >= 0 && !scene.players[p].keyframes[k].proposed)
            {
                ++kept[p];
                continue;
            }
            const int source = nearestMarked(scene.players[p], frame);
            if (source >= 0)
                jobs.push_back({p, source, scene.players[p].keyframes[source].frame, frame});
        }
    const std::map<int, cv::Mat> frames = readFrames(o.video, jobs, scene.image_size);

    std::map<size_t, std::vector<Outcome>> outcomes;
    for (const Job& job : jobs)
    {
        const ScenePlayerKeyframe& source = scene.players[job.player].keyframes[job.source_keyframe];
        // The marked points, and the bones between them.
        std::vector<int> feature_of;
        std::vector<cv::Point2f> points;
        std::vector<int> index_of(FEATURE_COUNT, -1);
        for (int f = 0; f < FEATURE_COUNT; ++f)
            if (source.marked[f])
            {
                index_of[f] = (int)points.size();
                feature_of.push_back(f);
                points.emplace_back((float)source.keypoints[f].x, (float)source.keypoints[f].y);
            }
        std::vector<cv::Vec2i> bones;
        for (const cv::Vec2i& b : posingFeatureBones())
            if (index_of[b[0]] >= 0 && index_of[b[1]] >= 0)
                bones.emplace_back(index_of[b[0]], index_of[b[1]]);
        std::vector<cv::Mat> run;
        const int step = job.to >= job.from ? 1 : -1;
        for (int f = job.from;; f += step)
        {
            run.push_back(frames.at(f));
            if (f == job.to)
                break;
        }
        std::vector<cv::Point2f> carried(points);
        std::vector<uchar> status(points.size(), 1);
        if (run.size() > 1)
        {
            if (o.per_joint)
                propagateKeypoints(run, points, carried, status);
            else
                propagateSkeleton(run, points, bones, carried, status);
        }
        const std::vector<cv::Point2d> fitted = projected(recon, scene.players[job.player].id, job.to);
        std::vector<cv::Point2d> out(FEATURE_COUNT);
        std::vector<bool> found(FEATURE_COUNT, false);
        Outcome outcome{job.to, job.from, 0, 0, 0};
        for (size_t i = 0; i < points.size(); ++i)
        {
            const int f = feature_of[i];
            if (status[i])
            {
                out[f] = cv::Point2d(carried[i].x, carried[i].y);
                found[f] = true;
                ++outcome.carried;
            }
            else if (!fitted.empty() && cv::Rect2d(0, 0, scene.image_size.width, scene.image_size.height)
                                            .contains(fitted[f]))
            {
                out[f] = fitted[f];
                found[f] = true;
                ++outcome.from_recon;
            }
            else
                ++outcome.lost;
        }
        if (outcome.carried + outcome.from_recon > 0)
            setProposedKeyframe(edit, job.player, job.to, out, found);
        outcomes[job.player].push_back(outcome);
    }
    writeEditedScene(edit, o.output);

    if (o.json)
    {
        nlohmann::json list = nlohmann::json::array();
        for (size_t p : players)
        {
            nlohmann::json proposed = nlohmann::json::array();
            for (const Outcome& c : outcomes[p])
                proposed.push_back({{"frame", c.frame}, {"from", c.from}, {"carried", c.carried},
                                    {"from_recon", c.from_recon}, {"lost", c.lost}});
            list.push_back({{"id", scene.players[p].id}, {"proposed", proposed}, {"kept", kept[p]}});
        }
        printJson({{"players", list}});
        return EXIT_OK;
    }
    std::cout << "wrote " << o.output << "\n";
    for (size_t p : players)
    {
        std::cout << "  " << scene.players[p].id << ":";
        for (const Outcome& c : outcomes[p])
            std::cout << " " << c.frame << " (from " << c.from << ": " << c.carried << " carried"
                      << (c.from_recon ? ", " + std::to_string(c.from_recon) + " from the reconstruction" : "")
                      << (c.lost ? ", " + std::to_string(c.lost) + " lost" : "") << ")";
        if (kept[p])
            std::cout << (outcomes[p].empty() ? " " : "; ") << kept[p] << " marked already";
        std::cout << "\n";
    }
    return EXIT_OK;
}

}  // namespace sportpose_cli
