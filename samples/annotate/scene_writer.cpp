// This file is part of sportpose. CONTRACT §4 scene JSON writer of the annotator (see scene_writer.hpp).
#include "scene_writer.hpp"

#include <nlohmann/json.hpp>

#include <opencv2/sportpose/body_model.hpp>

namespace sportpose_annotate {

using namespace cv::sportpose;
using Json = nlohmann::ordered_json;  // fields in the order of the contract's example, for people reading it

namespace {
Json point(const cv::Point2d& p) { return Json::array({p.x, p.y}); }
}  // namespace

std::string formatScene(const Scene& scene, std::vector<std::string>* omitted)
{
    std::vector<std::string> dropped;
    Json j;
    j["format"] = "sportpose-scene";
    j["version"] = 1;
    j["image_size"] = Json::array({scene.image_size.width, scene.image_size.height});
    j["fps"] = scene.fps;
    if (!scene.video.empty())
        j["video"] = scene.video;
    j["frame_range"] = Json::array({scene.frame_range[0], scene.frame_range[1]});
    if (scene.interpolation == Scene::INTERPOLATION_SMOOTH)
        j["interpolation"] = "smooth";

    Json camera = Json::object();
    camera["intrinsics"] = scene.intrinsics == Scene::INTRINSICS_PER_KEYFRAME ? "per_keyframe" : "fixed";
    if (scene.has_principal_point)
        camera["principal_point"] = point(scene.principal_point);
    if (scene.focal > 0)
        camera["focal"] = scene.focal;
    if (!scene.camera_keyframes.empty())
    {
        Json keyframes = Json::array();
        for (const SceneCameraKeyframe& k : scene.camera_keyframes)
        {
            const PinholeCamera& c = k.camera;
            keyframes.push_back({{"frame", k.frame}, {"fx", c.fx}, {"fy", c.fy}, {"cx", c.cx}, {"cy", c.cy},
                                 {"rvec", {c.rvec[0], c.rvec[1], c.rvec[2]}},
                                 {"tvec", {c.tvec[0], c.tvec[1], c.tvec[2]}}});
        }
        camera["keyframes"] = keyframes;
    }
    j["camera"] = camera;

    Json floor_keyframes = Json::array();
    for (const SceneFloorKeyframe& k : scene.floor_keyframes)
    {
        if (k.corners.size() != 4)
        {
            dropped.push_back("floor key-frame " + std::to_string(k.frame) + ": only " +
                              std::to_string(k.corners.size()) + " of 4 corners marked");
            continue;
        }
        Json corners = Json::array();
        for (const cv::Point2d& c : k.corners)
            corners.push_back(point(c));
        floor_keyframes.push_back({{"frame", k.frame}, {"corners", corners}});
    }
    const bool has_rectangle = scene.rectangle.width > 0 && scene.rectangle.height > 0;
    if (has_rectangle)
        j["floor"] = {{"rectangle", {scene.rectangle.width, scene.rectangle.height}}, {"keyframes", floor_keyframes}};
    else if (!floor_keyframes.empty())
        dropped.push_back("floor corners: the rectangle size is not given yet (key 'r')");

    Json players = Json::array();
    for (const ScenePlayer& p : scene.players)
    {
        Json keyframes = Json::array();
        for (const ScenePlayerKeyframe& k : p.keyframes)
        {
            if (k.markedCount() == 0)
                continue;
            Json keypoints = Json::object(), hints = Json::object(), contacts = Json::array(),
                 same_depth = Json::array();
            for (int f = 0; f < FEATURE_COUNT; ++f)
            {
                if (!k.marked[f])
                    continue;
                const std::string name = posingFeatureName(f);
                keypoints[name] = point(k.keypoints[f]);
                if (k.depth_hints[f] != 0 && depthHintParent(f) >= 0)
                    hints[name] = k.depth_hints[f] > 0 ? 1 : -1;
                if (k.contacts[f])
                    contacts.push_back(name);
                if (k.isSameDepth(f) && k.depth_hints[f] == 0 && depthHintParent(f) >= 0)
                    same_depth.push_back(name);
            }
            Json kf = {{"frame", k.frame}, {"keypoints", keypoints}};
            if (!hints.empty())
                kf["depth_hints"] = hints;
            if (!contacts.empty())
                kf["contacts"] = contacts;
            if (!same_depth.empty())
                kf["same_depth"] = same_depth;
            if (k.proposed)
                kf["proposed"] = true;
            keyframes.push_back(kf);
        }
        if (keyframes.empty())
        {
            dropped.push_back("player " + p.id + ": no key-point marked yet");
            continue;
        }
        Json player = {{"id", p.id}};
        if (p.stature > 0)
            player["stature"] = p.stature;
        player["keyframes"] = keyframes;
        players.push_back(player);
    }
    j["players"] = players;

    Json balls = Json::array();
    for (const SceneBall& b : scene.balls)
    {
        if (b.keyframes.empty())
        {
            dropped.push_back("ball " + b.id + ": not marked yet");
            continue;
        }
        Json keyframes = Json::array();
        for (const SceneBallKeyframe& k : b.keyframes)
        {
            Json kf = {{"frame", k.frame}, {"image", point(k.image)}};
            if (k.has_ground)
                kf["ground"] = point(k.ground);
            keyframes.push_back(kf);
        }
        balls.push_back({{"id", b.id}, {"keyframes", keyframes}});
    }
    j["balls"] = balls;
    if (omitted)
        *omitted = dropped;
    return j.dump(2) + "\n";
}

}  // namespace sportpose_annotate
