// This file is part of sportpose. The scene JSON writer of the annotator (see scene_writer.hpp).
#include "scene_writer.hpp"

#include <nlohmann/json.hpp>

#include <opencv2/sportpose/body_model.hpp>
#include <opencv2/sportpose/floor_calibrator.hpp>

namespace sportpose_annotate {

using namespace cv::sportpose;
using Json = nlohmann::ordered_json;  // fields in the order of doc/formats.md's example, for people reading it

namespace {
Json point(const cv::Point2d& p) { return Json::array({p.x, p.y}); }

Json points(const std::vector<cv::Point2d>& ps)
{
    Json a = Json::array();
    for (const cv::Point2d& p : ps)
        a.push_back(point(p));
    return a;
}

// A feature of the scene's field template is written by its name (as the scene reads it); any other by its floor.
bool isTemplateLine(const Scene& scene, const cv::sportpose::FloorLineFeature& l)
{
    for (const cv::sportpose::FieldLine& t : scene.field.lines)
        if (!l.name.empty() && t.name == l.name && t.a == l.floor_a && t.b == l.floor_b)
            return true;
    return false;
}

bool isTemplateCircle(const Scene& scene, const cv::sportpose::FloorCircleFeature& c)
{
    for (const cv::sportpose::FieldCircle& t : scene.field.circles)
        if (!c.name.empty() && t.name == c.name && t.centre == c.centre && t.radius == c.radius)
            return true;
    return false;
}

// The points, lines and circles of a floor key-frame; a line or circle with too few points is left out (named).
void addFeatures(const cv::sportpose::FloorFeatures& f, const Scene& scene, int frame, Json& kf,
                 std::vector<std::string>& dropped)
{
    Json lines = Json::array(), circles = Json::array(), pts = Json::array();
    for (const cv::sportpose::FloorPointFeature& p : f.points)
        pts.push_back({{"floor", point(p.floor)}, {"image", point(p.image)}});
    for (const cv::sportpose::FloorLineFeature& l : f.lines)
    {
        if (l.image.size() < 2)
        {
            dropped.push_back("floor key-frame " + std::to_string(frame) + ": line " +
                              (l.name.empty() ? std::string("?") : l.name) + " has fewer than two points");
            continue;
        }
        if (isTemplateLine(scene, l))
            lines.push_back({{"template_line", l.name}, {"image", points(l.image)}});
        else
            lines.push_back({{"floor", {point(l.floor_a), point(l.floor_b)}}, {"image", points(l.image)}});
    }
    for (const cv::sportpose::FloorCircleFeature& c : f.circles)
    {
        if (isTemplateCircle(scene, c))
            circles.push_back({{"template_circle", c.name}, {"image", points(c.image)}});
        else
            circles.push_back({{"centre", point(c.centre)}, {"radius", c.radius}, {"image", points(c.image)}});
    }
    if (!pts.empty())
        kf["points"] = pts;
    if (!lines.empty())
        kf["lines"] = lines;
    if (!circles.empty())
        kf["circles"] = circles;
}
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
    if (scene.pixel_aspect != 1.0)
        j["pixel_aspect"] = scene.pixel_aspect;
    if (scene.interpolation == Scene::INTERPOLATION_SMOOTH)
        j["interpolation"] = "smooth";

    Json camera = Json::object();
    if (scene.camera_model >= 0)
        camera["model"] = scene.camera_model == CAMERA_MODEL_PTZ ? "ptz"
                          : scene.camera_model == CAMERA_MODEL_FREE ? "free" : "static";
    else if (scene.camera_model == Scene::CAMERA_MODEL_INDEPENDENT)
        camera["model"] = "independent";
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

    const bool has_rectangle = scene.rectangle.width > 0 && scene.rectangle.height > 0;
    Json floor_keyframes = Json::array();
    for (const SceneFloorKeyframe& k : scene.floor_keyframes)
    {
        Json kf = {{"frame", k.frame}};
        if (k.corners.size() == 4 && has_rectangle)
        {
            Json corners = Json::array();
            for (const cv::Point2d& c : k.corners)
                corners.push_back(point(c));
            kf["corners"] = corners;
        }
        else if (k.corners.size() == 4)
            dropped.push_back("floor key-frame " + std::to_string(k.frame) +
                              ": corners without the rectangle size (key 'r')");
        else if (!k.corners.empty())
            dropped.push_back("floor key-frame " + std::to_string(k.frame) + ": only " +
                              std::to_string(k.corners.size()) + " of 4 corners marked");
        if (k.features.markCount() > 0)
        {
            // A key-frame being marked may not fix the floor yet: the reader would refuse the whole scene.
            try
            {
                checkFloorFeatures(k.allFeatures(kf.contains("corners") ? scene.rectangle : cv::Size2d()),
                                   "floor key-frame " + std::to_string(k.frame));
                addFeatures(k.features, scene, k.frame, kf, dropped);
            }
            catch (const cv::Exception& e)
            {
                dropped.push_back(e.err);
                kf.erase("corners");
            }
        }
        if (kf.size() > 1)
            floor_keyframes.push_back(kf);
    }
    if (!floor_keyframes.empty() || has_rectangle || !scene.floor_template.empty())
    {
        Json floor = Json::object();
        if (has_rectangle)
            floor["rectangle"] = {scene.rectangle.width, scene.rectangle.height};
        if (!scene.floor_template.empty())
            floor["template"] = scene.floor_template;
        floor["keyframes"] = floor_keyframes;
        j["floor"] = floor;
    }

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
