// This file is part of sportpose, a module in the style of OpenCV contrib.
// The scene file (doc/formats.md): from the parsed tree to a validated Scene.
#include "precomp.hpp"
#include "floor_features_json.hpp"
#include "json_node.hpp"
#include "scene_tree.hpp"

#include <fstream>
#include <set>
#include <sstream>

#include "opencv2/sportpose/scene.hpp"

namespace cv {
namespace sportpose {

using nlohmann::json;

ScenePlayerKeyframe::ScenePlayerKeyframe()
    : keypoints(FEATURE_COUNT), marked(FEATURE_COUNT, 0), depth_hints(FEATURE_COUNT, 0), contacts(FEATURE_COUNT, 0),
      same_depth(FEATURE_COUNT, 0)
{
}

bool ScenePlayerKeyframe::isSameDepth(int feature) const
{
    return feature >= 0 && (size_t)feature < same_depth.size() && same_depth[feature] != 0;
}

FloorFeatures SceneFloorKeyframe::allFeatures(const Size2d& rectangle) const
{
    FloorFeatures f;
    if (!corners.empty())
        f.addRectangle(corners, rectangle);
    f.points.insert(f.points.end(), features.points.begin(), features.points.end());
    f.lines.insert(f.lines.end(), features.lines.begin(), features.lines.end());
    f.circles.insert(f.circles.end(), features.circles.begin(), features.circles.end());
    return f;
}

int ScenePlayerKeyframe::markedCount() const
{
    int n = 0;
    for (uchar m : marked)
        n += m ? 1 : 0;
    return n;
}

int depthHintParent(int feature)
{
    switch (feature)
    {
    case FEATURE_L_ELBOW: return FEATURE_L_SHOULDER;
    case FEATURE_R_ELBOW: return FEATURE_R_SHOULDER;
    case FEATURE_L_WRIST: return FEATURE_L_ELBOW;
    case FEATURE_R_WRIST: return FEATURE_R_ELBOW;
    case FEATURE_L_KNEE: return FEATURE_L_HIP;
    case FEATURE_R_KNEE: return FEATURE_R_HIP;
    case FEATURE_L_ANKLE: return FEATURE_L_KNEE;
    case FEATURE_R_ANKLE: return FEATURE_R_KNEE;
    default: return -1;
    }
}

namespace {

// Frame numbers beyond this are a typo, not a clip (over a year at 25 fps).
const double kMaxFrame = 1e9;

std::string allFeatureNames()
{
    std::string s;
    for (int f = 0; f < FEATURE_COUNT; ++f)
        s += (f ? ", " : "") + posingFeatureName(f);
    return s;
}

// The tree read field by field; every error names the file and the field ("players[0].keyframes[2].frame").
class Node : public detail::JsonNode
{
public:
    Node(const json* value, std::string path, const std::string& file)
        : detail::JsonNode(value, std::move(path), file, Error::StsBadArg)
    {
    }
    Node(const detail::JsonNode& n) : detail::JsonNode(n) {}
};

class SceneBuilder
{
public:
    SceneBuilder(const json& root, const std::string& file) : root_(&root, "", file), file_(file) {}

    Scene build()
    {
        root_.object();
        checkHeader();
        const std::vector<double> size = root_["image_size"].numbers(2);
        for (int i = 0; i < 2; ++i)
            if (!(size[i] >= 1) || size[i] != std::floor(size[i]) || size[i] > 100000)
                root_["image_size"].fail(format("must be two positive whole numbers of pixels, got [%g, %g]",
                                                size[0], size[1]));
        scene_.image_size = Size((int)size[0], (int)size[1]);
        if (root_["fps"].exists())
        {
            scene_.fps = root_["fps"].positive();
            if (scene_.fps > 10000)
                root_["fps"].fail(format("%g frames per second is not a video", scene_.fps));
        }
        if (root_["video"].exists())
        {
            scene_.video = root_["video"].string();
            scene_.video_path = resolvePath(scene_.video);
        }
        if (root_["pixel_aspect"].exists())
        {
            scene_.pixel_aspect = root_["pixel_aspect"].positive();
            if (scene_.pixel_aspect < 0.25 || scene_.pixel_aspect > 4)
                root_["pixel_aspect"].fail(format("%g is no pixel's width over its height", scene_.pixel_aspect));
        }
        if (root_["interpolation"].exists())
        {
            const std::string mode = root_["interpolation"].string();
            if (mode == "linear")
                scene_.interpolation = Scene::INTERPOLATION_LINEAR;
            else if (mode == "smooth")
                scene_.interpolation = Scene::INTERPOLATION_SMOOTH;
            else
                root_["interpolation"].fail("must be \"linear\" or \"smooth\", got \"" + mode + "\"");
        }
        readCamera();
        readFloor();
        readPlayers();
        readBalls();
        if (scene_.floor_keyframes.empty() && scene_.camera_keyframes.empty())
            root_.fail("no camera source: give floor key-frames (floor.keyframes) or cameras (camera.keyframes)");
        if (scene_.players.empty() && scene_.balls.empty())
            root_.fail("nothing to solve: no players and no balls");
        readFrameRange();
        return scene_;
    }

private:
    void checkHeader()
    {
        if (root_["format"].exists() && root_["format"].string() != "sportpose-scene")
            root_["format"].fail("must be \"sportpose-scene\", got \"" + root_["format"].string() + "\"");
        if (root_["version"].exists() && root_["version"].integer(1, 1e9) != 1)
            root_["version"].fail("version " + std::to_string(root_["version"].integer(1, 1e9)) +
                                  " is newer than this program reads (1)");
    }

    Point2d imagePoint(const Node& n) const
    {
        const std::vector<double> p = n.numbers(2);
        const double W = scene_.image_size.width, H = scene_.image_size.height;
        // Marks a little outside the picture happen (a corner just off-screen); far outside is a mistake.
        if (p[0] < -2 * W || p[0] > 3 * W || p[1] < -2 * H || p[1] > 3 * H)
            n.fail(format("(%g, %g) is far outside the %dx%d image", p[0], p[1], (int)W, (int)H));
        return Point2d(p[0], p[1]);
    }

    int frame(const Node& keyframe, std::set<int>& seen) const
    {
        const Node f = keyframe["frame"];
        const int value = f.integer(0, kMaxFrame);
        if (!seen.insert(value).second)
            f.fail("key-frame " + std::to_string(value) + " is given twice");
        return value;
    }

    void readCamera()
    {
        const Node camera = root_["camera"];
        if (!camera.exists())
            return;
        camera.object();
        if (camera["intrinsics"].exists())
        {
            const std::string mode = camera["intrinsics"].string();
            if (mode == "fixed")
                scene_.intrinsics = Scene::INTRINSICS_FIXED;
            else if (mode == "per_keyframe")
                scene_.intrinsics = Scene::INTRINSICS_PER_KEYFRAME;
            else
                camera["intrinsics"].fail("must be \"fixed\" or \"per_keyframe\", got \"" + mode + "\"");
        }
        if (camera["principal_point"].exists())
        {
            scene_.has_principal_point = true;
            scene_.principal_point = imagePoint(camera["principal_point"]);
        }
        if (camera["focal"].exists())
            scene_.focal = camera["focal"].positive();
        if (camera["model"].exists())
        {
            const std::string model = camera["model"].string();
            if (model == "ptz")
                scene_.camera_model = CAMERA_MODEL_PTZ;
            else if (model == "free")
                scene_.camera_model = CAMERA_MODEL_FREE;
            else if (model == "static")
                scene_.camera_model = CAMERA_MODEL_STATIC;
            else if (model == "independent")
                scene_.camera_model = Scene::CAMERA_MODEL_INDEPENDENT;
            else
                camera["model"].fail("must be \"ptz\", \"free\", \"static\" or \"independent\", got \"" + model +
                                     "\"");
        }
        const Node keyframes = camera["keyframes"];
        if (!keyframes.exists())
            return;
        std::set<int> seen;
        for (size_t i = 0, n = keyframes.arraySize(); i < n; ++i)
        {
            const Node k = keyframes.at(i);
            k.object();
            SceneCameraKeyframe c;
            c.frame = frame(k, seen);
            c.camera.fx = k["fx"].positive();
            c.camera.fy = k["fy"].positive();
            c.camera.cx = k["cx"].number();
            c.camera.cy = k["cy"].number();
            const std::vector<double> r = k["rvec"].numbers(3), t = k["tvec"].numbers(3);
            c.camera.rvec = Vec3d(r[0], r[1], r[2]);
            c.camera.tvec = Vec3d(t[0], t[1], t[2]);
            scene_.camera_keyframes.push_back(c);
        }
        sortByFrame(scene_.camera_keyframes);
    }

    void readFloor()
    {
        const Node floor = root_["floor"];
        if (!floor.exists())
            return;
        floor.object();
        if (floor["template"].exists())
        {
            scene_.floor_template = floor["template"].string();
            try
            {
                scene_.field = readFieldTemplate(resolvePath(scene_.floor_template));
            }
            catch (const cv::Exception& e)
            {
                floor["template"].fail(e.err);
            }
        }
        const Node keyframes = floor["keyframes"];
        if (!keyframes.exists() || keyframes.arraySize() == 0)
            return;
        bool any_corners = false;
        for (size_t i = 0, n = keyframes.arraySize(); i < n; ++i)
            any_corners = any_corners || keyframes.at(i)["corners"].exists();
        if (any_corners || floor["rectangle"].exists())
        {
            const std::vector<double> rect = floor["rectangle"].numbers(2);
            for (int i = 0; i < 2; ++i)
                if (!(rect[i] > 0))
                    floor["rectangle"].fail(format("both sides must be positive (metres), got [%g, %g]", rect[0],
                                                   rect[1]));
            scene_.rectangle = Size2d(rect[0], rect[1]);
        }
        const FieldTemplate* field = scene_.floor_template.empty() ? nullptr : &scene_.field;
        std::set<int> seen;
        for (size_t i = 0, n = keyframes.arraySize(); i < n; ++i)
        {
            const Node k = keyframes.at(i);
            k.object();
            SceneFloorKeyframe f;
            f.frame = frame(k, seen);
            const Node corners = k["corners"];
            if (corners.exists())
            {
                if (corners.arraySize() != 4)
                    corners.fail(format("a rectangle has 4 corners, got %d", (int)corners.arraySize()));
                for (size_t c = 0; c < 4; ++c)
                    f.corners.push_back(imagePoint(corners.at(c)));
            }
            else if (!detail::hasFloorFeatures(k))
                k.fail("marks nothing: give corners, or points, lines or circles");
            f.features = detail::floorFeaturesFromJson(k, field);
            for (size_t p = 0; p < f.features.points.size(); ++p)
                imagePoint(k["points"].at(p)["image"]);
            for (size_t l = 0; l < f.features.lines.size(); ++l)
                for (size_t p = 0; p < f.features.lines[l].image.size(); ++p)
                    imagePoint(k["lines"].at(l)["image"].at(p));
            for (size_t c = 0; c < f.features.circles.size(); ++c)
                for (size_t p = 0; p < f.features.circles[c].image.size(); ++p)
                    imagePoint(k["circles"].at(c)["image"].at(p));
            try
            {
                checkFloorFeatures(f.allFeatures(scene_.rectangle), k.path());
            }
            catch (const cv::Exception& e)
            {
                CV_Error(Error::StsBadArg, file_ + ": " + e.err);
            }
            scene_.floor_keyframes.push_back(f);
        }
        sortByFrame(scene_.floor_keyframes);
    }

    // A path written in the scene: relative to the scene file's folder.
    std::string resolvePath(const std::string& path) const
    {
        if (path.empty() || path[0] == '/')
            return path;
        const size_t slash = file_.find_last_of('/');
        return slash == std::string::npos ? path : file_.substr(0, slash + 1) + path;
    }

    int featureIndex(const Node& where, const std::string& name) const
    {
        const int f = posingFeatureIndex(name);
        if (f < 0)
            where.fail("unknown key-point name \"" + name + "\" (the names are " + allFeatureNames() + ")");
        return f;
    }

    void readPlayers()
    {
        const Node players = root_["players"];
        if (!players.exists())
            return;
        std::set<std::string> ids;
        for (size_t p = 0, np = players.arraySize(); p < np; ++p)
        {
            const Node pn = players.at(p);
            pn.object();
            ScenePlayer player;
            player.id = pn["id"].string();
            if (player.id.empty())
                pn["id"].fail("must not be empty");
            if (!ids.insert(player.id).second)
                pn["id"].fail("player id \"" + player.id + "\" is used twice");
            if (pn["stature"].exists())
            {
                player.stature = pn["stature"].positive();
                if (player.stature < 0.3 || player.stature > 3.0)
                    pn["stature"].fail(format("%g m is not a human stature (metres)", player.stature));
            }
            const Node keyframes = pn["keyframes"];
            if (keyframes.arraySize() == 0)
                keyframes.fail("player \"" + player.id + "\" has no key-frames");
            std::set<int> seen;
            for (size_t i = 0, n = keyframes.arraySize(); i < n; ++i)
                player.keyframes.push_back(readPlayerKeyframe(keyframes.at(i), seen));
            sortByFrame(player.keyframes);
            scene_.players.push_back(player);
        }
    }

    ScenePlayerKeyframe readPlayerKeyframe(const Node& k, std::set<int>& seen) const
    {
        k.object();
        ScenePlayerKeyframe kf;
        kf.frame = frame(k, seen);
        const Node keypoints = k["keypoints"];
        for (const auto& item : keypoints.object().items())
        {
            const Node point = keypoints[item.key().c_str()];
            const int f = featureIndex(point, item.key());
            kf.keypoints[f] = imagePoint(point);
            kf.marked[f] = 1;
        }
        if (kf.markedCount() == 0)
            keypoints.fail("no key-point is marked");
        const Node hints = k["depth_hints"];
        if (hints.exists())
            for (const auto& item : hints.object().items())
            {
                const Node hint = hints[item.key().c_str()];
                const int f = featureIndex(hint, item.key());
                const double value = hint.number();
                if (value != 1 && value != -1)
                    hint.fail(format("a depth hint is +1 (nearer than its parent) or -1 (farther), got %g", value));
                if (depthHintParent(f) < 0)
                    hint.fail("\"" + item.key() + "\" has no parent to be nearer or farther than (hints go on elbows, "
                              "wrists, knees and ankles)");
                if (!kf.marked[f])
                    hint.fail("\"" + item.key() + "\" carries a depth hint but is not marked");
                kf.depth_hints[f] = (int)value;
            }
        const Node contacts = k["contacts"];
        if (contacts.exists())
            for (size_t i = 0, n = contacts.arraySize(); i < n; ++i)
            {
                const Node c = contacts.at(i);
                const int f = featureIndex(c, c.string());
                if (kf.contacts[f])
                    c.fail("\"" + c.string() + "\" is listed twice");
                kf.contacts[f] = 1;
            }
        const Node same_depth = k["same_depth"];
        if (same_depth.exists())
            for (size_t i = 0, n = same_depth.arraySize(); i < n; ++i)
            {
                const Node s = same_depth.at(i);
                const std::string name = s.string();
                const int f = featureIndex(s, name);
                if (depthHintParent(f) < 0)
                    s.fail("\"" + name + "\" has no parent to be at the depth of (same_depth goes on elbows, wrists, "
                           "knees and ankles)");
                if (!kf.marked[f])
                    s.fail("\"" + name + "\" is at its parent's depth but is not marked");
                if (kf.depth_hints[f] != 0)
                    s.fail("\"" + name + "\" carries a depth hint too (nearer or farther, or the same depth: one)");
                if (kf.same_depth[f])
                    s.fail("\"" + name + "\" is listed twice");
                kf.same_depth[f] = 1;
            }
        if (k["proposed"].exists())
            kf.proposed = k["proposed"].boolean();
        return kf;
    }

    void readBalls()
    {
        const Node balls = root_["balls"];
        if (!balls.exists())
            return;
        std::set<std::string> ids;
        for (size_t b = 0, nb = balls.arraySize(); b < nb; ++b)
        {
            const Node bn = balls.at(b);
            bn.object();
            SceneBall ball;
            ball.id = bn["id"].string();
            if (ball.id.empty())
                bn["id"].fail("must not be empty");
            if (!ids.insert(ball.id).second)
                bn["id"].fail("ball id \"" + ball.id + "\" is used twice");
            const Node keyframes = bn["keyframes"];
            if (keyframes.arraySize() == 0)
                keyframes.fail("ball \"" + ball.id + "\" has no key-frames");
            std::set<int> seen;
            for (size_t i = 0, n = keyframes.arraySize(); i < n; ++i)
            {
                const Node k = keyframes.at(i);
                k.object();
                SceneBallKeyframe kf;
                kf.frame = frame(k, seen);
                kf.image = imagePoint(k["image"]);
                if (k["ground"].exists())
                {
                    kf.has_ground = true;
                    kf.ground = imagePoint(k["ground"]);
                }
                ball.keyframes.push_back(kf);
            }
            sortByFrame(ball.keyframes);
            scene_.balls.push_back(ball);
        }
    }

    void readFrameRange()
    {
        const Node range = root_["frame_range"];
        if (range.exists())
        {
            if (range.arraySize() != 2)
                range.fail("must be [first, last]");
            const int first = range.at(0).integer(0, kMaxFrame), last = range.at(1).integer(0, kMaxFrame);
            if (first > last)
                range.fail(format("first frame %d is after last frame %d", first, last));
            scene_.frame_range = Vec2i(first, last);
            return;
        }
        int first = INT_MAX, last = INT_MIN;
        auto extend = [&](int f) { first = std::min(first, f); last = std::max(last, f); };
        for (const auto& k : scene_.camera_keyframes) extend(k.frame);
        for (const auto& k : scene_.floor_keyframes) extend(k.frame);
        for (const auto& p : scene_.players)
            for (const auto& k : p.keyframes) extend(k.frame);
        for (const auto& b : scene_.balls)
            for (const auto& k : b.keyframes) extend(k.frame);
        scene_.frame_range = Vec2i(first, last);
    }

    template <typename T>
    static void sortByFrame(std::vector<T>& v)
    {
        std::sort(v.begin(), v.end(), [](const T& a, const T& b) { return a.frame < b.frame; });
    }

    Node root_;
    std::string file_;
    Scene scene_;
};

bool endsWith(const std::string& s, const std::string& suffix)
{
    if (s.size() < suffix.size())
        return false;
    std::string tail = s.substr(s.size() - suffix.size());
    std::transform(tail.begin(), tail.end(), tail.begin(), [](unsigned char c) { return (char)std::tolower(c); });
    return tail == suffix;
}

}  // namespace

Scene parseScene(const String& text, bool yaml, const String& name)
{
    const json tree = detail::parseSceneTree(text, yaml, name);
    return SceneBuilder(tree, name).build();
}

String sceneTextAsJson(const String& text, bool yaml, const String& name)
{
    return detail::parseSceneTree(text, yaml, name).dump();
}

Scene readScene(const String& path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in)
        CV_Error(Error::StsObjectNotFound, path + ": cannot open the scene file");
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad())
        CV_Error(Error::StsError, path + ": cannot read the scene file");
    const bool yaml = endsWith(path, ".yml") || endsWith(path, ".yaml");
    return parseScene(text.str(), yaml, path);
}

int sceneCameraModel(const Scene& scene)
{
    if (scene.camera_model >= 0)
        return scene.camera_model;
    if (scene.camera_model == Scene::CAMERA_MODEL_DEFAULT && scene.floor_keyframes.size() >= 2)
        return CAMERA_MODEL_PTZ;
    return Scene::CAMERA_MODEL_INDEPENDENT;
}

std::vector<int> sceneKeyframeFrames(const Scene& scene)
{
    std::vector<int> frames;
    for (const SceneFloorKeyframe& k : scene.floor_keyframes)
        frames.push_back(k.frame);
    for (const SceneCameraKeyframe& k : scene.camera_keyframes)
        frames.push_back(k.frame);
    for (const ScenePlayer& p : scene.players)
        for (const ScenePlayerKeyframe& k : p.keyframes)
            frames.push_back(k.frame);
    for (const SceneBall& b : scene.balls)
        for (const SceneBallKeyframe& k : b.keyframes)
            frames.push_back(k.frame);
    std::sort(frames.begin(), frames.end());
    frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
    return frames;
}

}  // namespace sportpose
}  // namespace cv
