// This file is part of sportpose. `sportpose import-keypoints`: a 2D detector's key-points into a scene, as
// proposed key-frames of its players.
#include <dirent.h>
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <iostream>

#include <opencv2/sportpose/body_model.hpp>

#include "cli_common.hpp"
#include "detection_tracks.hpp"
#include "detections.hpp"
#include "scene_edit.hpp"

namespace sportpose_cli {

namespace {

const char* kUsage =
    "usage: sportpose import-keypoints --format coco|openpose|mediapipe FILE... -s SCENE -o SCENE2\n"
    "                                  [--player ID] [--min-score S] [--frame-offset N] [--json]\n\n"
    "Reads the 2D key-points a person detector wrote and adds them to the scene's players as proposed\n"
    "key-frames (\"proposed\": true: the solver weighs them as marks with a larger noise, the annotator shows\n"
    "them for the user to accept or correct). The detector's points become the 14 posing features: the limb\n"
    "joints as they are, the pelvis from the hips, the head's centre from the ears (else the eyes, else the\n"
    "nose); doc/formats.md has the mapping and each format.\n\n"
    "  --format coco       COCO-17 key-points: a results list [{\"image_id\", \"keypoints\": [51 numbers],\n"
    "                      \"score\", \"track_id\"}] (MMPose, Detectron2, OpenPifPaf), image_id the frame number\n"
    "                      or a file name ending in it; or a COCO file with \"images\" (whose file names end in\n"
    "                      the frame number) and \"annotations\"\n"
    "  --format openpose   OpenPose BODY_25, one <name>_<frame>_keypoints.json per frame (--write_json);\n"
    "                      a FILE may be the folder that holds them\n"
    "  --format mediapipe  MediaPipe Pose's 33 landmarks, normalised (the scene's image_size scales them):\n"
    "                      {\"frame\" or \"timestamp_ms\", \"pose_landmarks\": [[33 x {x, y, z, visibility,\n"
    "                      presence}], ...]}, a list of those, or {\"frames\": [...]}\n"
    "  -s, --scene SCENE   the scene to add to (JSON or YAML); its marks tell the people apart\n"
    "  -o, --output SCENE2 the scene written (JSON; replaced atomically, untouched on any error)\n"
    "  --player ID         give the detections to this player only; a player not in the scene is added when\n"
    "                      the files hold one person\n"
    "  --min-score S       a detector point scored below S is left unmarked (default 0.3)\n"
    "  --frame-offset N    added to every frame number the files give (default 0), for detections numbered\n"
    "                      from 1 or from the start of a longer video\n"
    "  --json              print {\"detections\", \"tracks\", \"players\": [{\"id\", \"imported\", \"kept\",\n"
    "                      \"outside\"}]} on stdout\n\n"
    "Who is who: detections with the detector's track id (COCO track_id, OpenPose person_id) are one track\n"
    "each; the others are linked frame to frame. A track goes to the player whose marks it comes nearest\n"
    "(median distance of the common points under half the player's size, on the frames where both are or the\n"
    "nearest ones up to 5 frames apart). A frame the user marked for that player is kept as it is; a proposed\n"
    "key-frame there is replaced.\n\n"
    "exit codes: 0 success, 2 bad usage, bad scene or bad detector file (nothing written)\n";

enum Format
{
    FORMAT_COCO,
    FORMAT_OPENPOSE,
    FORMAT_MEDIAPIPE
};

struct ImportOptions
{
    Format format = FORMAT_COCO;
    bool format_given = false;
    std::vector<std::string> files;
    std::string scene, output, player;
    double min_score = 0.3;
    long long frame_offset = 0;
    bool json = false;
};

ImportOptions parse(Args& args)
{
    ImportOptions o;
    while (!args.empty())
    {
        const std::string a = args.next();
        if (a == "--help" || a == "-h")
        {
            std::cout << kUsage;
            std::exit(EXIT_OK);
        }
        else if (a == "--format")
        {
            const std::string f = args.value(a);
            o.format_given = true;
            if (f == "coco")
                o.format = FORMAT_COCO;
            else if (f == "openpose")
                o.format = FORMAT_OPENPOSE;
            else if (f == "mediapipe")
                o.format = FORMAT_MEDIAPIPE;
            else
                throw CliError("--format: '" + f + "' is not coco, openpose or mediapipe");
        }
        else if (a == "-s" || a == "--scene")
            o.scene = args.value(a);
        else if (a == "-o" || a == "--output")
            o.output = args.value(a);
        else if (a == "--player")
        {
            o.player = args.value(a);
            if (o.player.empty())
                throw CliError("--player: the id must not be empty");
        }
        else if (a == "--min-score")
        {
            o.min_score = args.numbers(a, 1)[0];
            if (o.min_score < 0)
                throw CliError("--min-score: must be >= 0");
        }
        else if (a == "--frame-offset")
        {
            const double n = args.numbers(a, 1)[0];
            if (n != std::floor(n) || std::abs(n) > 1e12)
                throw CliError("--frame-offset: expects a whole number");
            o.frame_offset = (long long)n;
        }
        else if (a == "--json")
            o.json = true;
        else if (a.size() > 1 && a[0] == '-')
            throw CliError("import-keypoints: unknown option '" + a + "' (see sportpose import-keypoints --help)");
        else
            o.files.push_back(a);
    }
    if (!o.format_given)
        throw CliError("import-keypoints: --format coco|openpose|mediapipe is required");
    if (o.files.empty())
        throw CliError("import-keypoints: no detector FILE given");
    if (o.scene.empty())
        throw CliError("import-keypoints: -s SCENE is required");
    checkSceneOutput("-o", o.output);
    return o;
}

// A folder stands for the .json files in it, in name order.
std::vector<std::string> expandFolders(const std::vector<std::string>& files)
{
    std::vector<std::string> out;
    for (const std::string& f : files)
    {
        struct stat st;
        if (::stat(f.c_str(), &st) != 0)
            throw CliError(f + ": no such file or folder");
        if (!S_ISDIR(st.st_mode))
        {
            out.push_back(f);
            continue;
        }
        std::vector<std::string> names;
        if (DIR* d = ::opendir(f.c_str()))
        {
            while (dirent* e = ::readdir(d))
            {
                const std::string name = e->d_name;
                if (name.size() > 5 && name.compare(name.size() - 5, 5, ".json") == 0)
                    names.push_back(f + "/" + name);
            }
            ::closedir(d);
        }
        if (names.empty())
            throw CliError(f + ": the folder holds no .json file");
        std::sort(names.begin(), names.end());
        out.insert(out.end(), names.begin(), names.end());
    }
    return out;
}

std::vector<Detection> readDetections(const ImportOptions& o, const cv::sportpose::Scene& scene)
{
    FrameNumbering numbering;
    numbering.offset = o.frame_offset;
    numbering.fps = scene.fps;
    std::vector<Detection> all;
    for (const std::string& file : expandFolders(o.files))
    {
        const std::vector<Detection> d =
            o.format == FORMAT_COCO       ? readCocoDetections(file, numbering, o.min_score, scene.image_size)
            : o.format == FORMAT_OPENPOSE ? readOpenPoseDetections(file, numbering, o.min_score, scene.image_size)
                                          : readMediaPipeDetections(file, numbering, o.min_score, scene.image_size);
        all.insert(all.end(), d.begin(), d.end());
    }
    return all;
}

struct PlayerCount
{
    std::string id;
    int imported = 0, kept = 0, outside = 0;
};

}  // namespace

int runImportKeypoints(Args& args)
{
    using namespace cv::sportpose;
    const ImportOptions o = parse(args);
    EditedScene edit = readEditedScene(o.scene);
    const Scene& scene = edit.scene;
    // All files are read (and refused) before anything else, so that a bad one leaves nothing behind.
    const std::vector<Detection> detections = readDetections(o, scene);
    const std::vector<DetectionTrack> tracks = detectionTracks(detections);

    std::vector<size_t> candidates;
    for (size_t p = 0; p < scene.players.size(); ++p)
        if (o.player.empty() || scene.players[p].id == o.player)
            candidates.push_back(p);
    const bool new_player = !o.player.empty() && candidates.empty();
    if (new_player)
    {
        if (tracks.size() > 1)
            throw CliError("--player " + o.player + ": not in " + o.scene + ", and the files hold " +
                           std::to_string(tracks.size()) + " people (tracks): mark " + o.player +
                           " on one frame first, so that its detections can be told apart");
        candidates.push_back(scene.players.size());
    }
    const std::map<size_t, std::vector<size_t>> assigned = assignTracks(tracks, scene, candidates);

    // The tree's players are the scene's, in the same order (the reader keeps the file's order).
    std::vector<PlayerCount> counts;
    for (size_t p : candidates)
    {
        const bool added = p >= scene.players.size();
        PlayerCount count{added ? o.player : scene.players[p].id};
        const auto it = assigned.find(p);
        if (it != assigned.end())
        {
            const size_t tree_player = added ? addPlayer(edit, o.player) : p;
            for (size_t t : it->second)
                for (const Detection* d : tracks[t].detections)
                {
                    if (d->frame < scene.frame_range[0] || d->frame > scene.frame_range[1])
                    {
                        // Without a frame_range in the file the range follows the key-frames, imported ones too.
                        if (edit.tree.contains("frame_range"))
                        {
                            ++count.outside;
                            continue;
                        }
                    }
                    const int k = added ? -1 : sceneKeyframeIndex(scene, p, d->frame);
                    if (k >= 0 && !scene.players[p].keyframes[k].proposed)
                    {
                        ++count.kept;
                        continue;
                    }
                    setProposedKeyframe(edit, tree_player, d->frame,
                                        std::vector<cv::Point2d>(d->points.begin(), d->points.end()),
                                        std::vector<bool>(d->found.begin(), d->found.end()));
                    ++count.imported;
                }
        }
        counts.push_back(count);
    }
    writeEditedScene(edit, o.output);

    if (o.json)
    {
        nlohmann::json players = nlohmann::json::array();
        for (const PlayerCount& c : counts)
            players.push_back({{"id", c.id}, {"imported", c.imported}, {"kept", c.kept}, {"outside", c.outside}});
        printJson({{"detections", detections.size()}, {"tracks", tracks.size()}, {"players", players}});
        return EXIT_OK;
    }
    std::cout << detections.size() << " detections in " << tracks.size() << " tracks; wrote " << o.output << "\n";
    auto count = [](int n, const std::string& what) { return std::to_string(n) + " " + what + (n == 1 ? "" : "s"); };
    for (const PlayerCount& c : counts)
        std::cout << "  " << c.id << ": " << count(c.imported, "proposed key-frame")
                  << (c.kept ? ", " + count(c.kept, "frame") + " kept as marked" : "")
                  << (c.outside ? ", " + count(c.outside, "detection") + " outside the frame range" : "") << "\n";
    return EXIT_OK;
}

}  // namespace sportpose_cli
