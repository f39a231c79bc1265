// This file is part of sportpose. A scene edited by a tool (see scene_edit.hpp).
#include "scene_edit.hpp"

#include <unistd.h>

#include <cctype>
#include <cmath>
#include <fstream>
#include <sstream>

#include <opencv2/sportpose/body_model.hpp>

#include "cli_common.hpp"

namespace sportpose_cli {

using namespace cv::sportpose;
using Json = nlohmann::ordered_json;

namespace {

bool endsWithNoCase(const std::string& s, const std::string& suffix)
{
    if (s.size() < suffix.size())
        return false;
    for (size_t i = 0; i < suffix.size(); ++i)
        if (std::tolower((unsigned char)s[s.size() - suffix.size() + i]) != suffix[i])
            return false;
    return true;
}

bool isYamlName(const std::string& path) { return endsWithNoCase(path, ".yml") || endsWithNoCase(path, ".yaml"); }

double rounded(double v) { return std::round(v * 100.0) / 100.0; }

}  // namespace

EditedScene readEditedScene(const std::string& path)
{
    EditedScene edit;
    edit.path = path;
    edit.scene = readScene(path);  // validates, and names the file in every error
    std::ifstream in(path, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    edit.tree = Json::parse(isYamlName(path) ? sceneTextAsJson(text.str(), true, path) : text.str());
    return edit;
}

int sceneKeyframeIndex(const Scene& scene, size_t player, long long frame)
{
    const std::vector<ScenePlayerKeyframe>& keyframes = scene.players[player].keyframes;
    for (size_t k = 0; k < keyframes.size(); ++k)
        if (keyframes[k].frame == frame)
            return (int)k;
    return -1;
}

void setProposedKeyframe(EditedScene& edit, size_t player, long long frame, const std::vector<cv::Point2d>& points,
                         const std::vector<bool>& found)
{
    Json keypoints = Json::object();
    for (int f = 0; f < FEATURE_COUNT; ++f)
        if (found[f])
            keypoints[posingFeatureName(f)] = Json::array({rounded(points[f].x), rounded(points[f].y)});
    const Json keyframe = {{"frame", frame}, {"keypoints", keypoints}, {"proposed", true}};
    Json& keyframes = edit.tree["players"][player]["keyframes"];
    if (!keyframes.is_array())
        keyframes = Json::array();
    for (Json& k : keyframes)
        if (k.is_object() && k.contains("frame") && k["frame"] == frame)
        {
            k = keyframe;
            return;
        }
    auto at = keyframes.begin();
    while (at != keyframes.end() && !(at->is_object() && at->contains("frame") && (*at)["frame"].is_number() &&
                                      (*at)["frame"].get<double>() > (double)frame))
        ++at;
    keyframes.insert(at, keyframe);
}

size_t addPlayer(EditedScene& edit, const std::string& id)
{
    Json& players = edit.tree["players"];
    if (!players.is_array())
        players = Json::array();
    players.push_back({{"id", id}, {"keyframes", Json::array()}});
    return players.size() - 1;
}

void checkSceneOutput(const std::string& option, const std::string& path)
{
    if (path.empty())
        throw CliError(option + ": the output scene is required");
    if (isYamlName(path))
        throw CliError(option + ": " + path + ": the scene is written as JSON; give it a .json name");
    const size_t slash = path.find_last_of('/');
    const std::string dir = slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
    if (::access(dir.c_str(), W_OK) != 0)
        throw CliError(option + ": " + path + ": the folder " + dir + " does not exist or is not writable");
}

void writeEditedScene(EditedScene& edit, const std::string& path)
{
    Json& players = edit.tree["players"];
    for (size_t p = players.size(); p-- > 0;)
        if (players[p].is_object() && players[p]["keyframes"].is_array() && players[p]["keyframes"].empty())
            players.erase(p);
    const std::string text = edit.tree.dump(1) + "\n";
    try
    {
        parseScene(text, false, path);
    }
    catch (const cv::Exception& e)
    {
        throw CliError("the scene to be written to " + path + " would not be read back (nothing written): " + e.err);
    }
    writeFileAtomically(path, text);
}

}  // namespace sportpose_cli
