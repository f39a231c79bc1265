// This file is part of sportpose, a module in the style of OpenCV contrib.
// The reconstruction file (doc/formats.md): writer and validating reader.
#include "precomp.hpp"
#include "atomic_file.hpp"
#include "json_node.hpp"

#include <fstream>
#include <set>
#include <sstream>


#include <nlohmann/json.hpp>

#include "opencv2/sportpose/reconstruction_io.hpp"

namespace cv {
namespace sportpose {

namespace {

// Insertion order keeps "format" and "version" at the top, where a reader of the file looks first.
using ojson = nlohmann::ordered_json;
using nlohmann::json;

const char* kFormat = "sportpose-recon";
const int kVersion = 1;

// ---------------------------------------------------------------------------------------------------------------
// Writer: every number goes through finite(), so a NaN (a bug upstream) stops the write and names its field.

double finite(double x, const std::string& field)
{
    if (!std::isfinite(x))
        CV_Error(Error::StsInternal, "writeReconstruction: " + field + " is not finite (" + format("%g", x) +
                                         "); a reconstruction must not hold NaN or infinity");
    return x + 0.0;  // + 0.0 turns -0 into 0: no "-0.0" for a corner at the origin
}

// True for a value written on one line: a scalar, or an array of scalars or of arrays of scalars (a point, a
// quaternion, the four corners), so that a frame reads as one line per joint.
bool inline_value(const ojson& v, int depth = 0)
{
    if (!v.is_structured())
        return true;
    if (!v.is_array() || depth > 1)
        return false;
    for (const ojson& e : v)
        if (!inline_value(e, depth + 1))
            return false;
    return true;
}

void pretty(const ojson& v, int indent, std::string& out)
{
    if (inline_value(v) || v.empty())
    {
        // dump() writes doubles with enough digits to be read back bit for bit.
        out += v.dump(-1, ' ', false, nlohmann::detail::error_handler_t::replace);
        return;
    }
    const std::string pad(indent + 1, ' '), close(indent, ' ');
    out += v.is_object() ? "{\n" : "[\n";
    bool first = true;
    for (auto it = v.begin(); it != v.end(); ++it)
    {
        if (!first)
            out += ",\n";
        first = false;
        out += pad;
        if (v.is_object())
            out += ojson(it.key()).dump() + ": ";
        pretty(*it, indent + 1, out);
    }
    out += "\n" + close + (v.is_object() ? "}" : "]");
}

template <int n>
ojson numbers(const Vec<double, n>& v, const std::string& field)
{
    ojson a = ojson::array();
    for (int i = 0; i < n; ++i)
        a.push_back(finite(v[i], field));
    return a;
}

ojson intList(const std::vector<int>& v)
{
    ojson a = ojson::array();
    for (int x : v)
        a.push_back(x);
    return a;
}

ojson stringList(const std::vector<String>& v)
{
    ojson a = ojson::array();
    for (const String& s : v)
        a.push_back(s);
    return a;
}

ojson cameraJson(const ReconstructionCamera& c, const std::string& field)
{
    ojson j;
    j["frame"] = c.frame;
    j["keyframe"] = c.keyframe;
    j["fx"] = finite(c.camera.fx, field + ".fx");
    j["fy"] = finite(c.camera.fy, field + ".fy");
    j["cx"] = finite(c.camera.cx, field + ".cx");
    j["cy"] = finite(c.camera.cy, field + ".cy");
    j["rvec"] = numbers(c.camera.rvec, field + ".rvec");
    j["tvec"] = numbers(c.camera.tvec, field + ".tvec");
    j["source"] = cameraSourceName(c.source);
    if (c.source == CAMERA_SOURCE_TRACKED)
        j["tracking_residual_px"] = finite(c.tracking_residual_px, field + ".tracking_residual_px");
    return j;
}

ojson playerFrameJson(const ReconstructionPlayerFrame& f, const std::string& field)
{
    ojson j;
    j["frame"] = f.frame;
    j["keyframe"] = f.keyframe;
    if (f.joints.size() != (size_t)FEATURE_COUNT)
        CV_Error(Error::StsInternal, format("writeReconstruction: %s.joints holds %d points, not %d", field.c_str(),
                                            (int)f.joints.size(), (int)FEATURE_COUNT));
    ojson joints;
    for (int i = 0; i < FEATURE_COUNT; ++i)
        joints[posingFeatureName(i)] = numbers(f.joints[i], field + ".joints." + posingFeatureName(i));
    j["joints"] = joints;
    ojson root;
    root["position"] = numbers(f.pose.root_position, field + ".root.position");
    root["orientation"] = numbers(f.pose.rootOrientation(), field + ".root.orientation");
    j["root"] = root;
    ojson rotations;
    for (int joint = 1; joint < JOINT_COUNT; ++joint)
        rotations[jointName(joint)] = numbers(f.pose.rotation(joint), field + ".rotations." + jointName(joint));
    j["rotations"] = rotations;
    if (f.keyframe)
        j["reprojection_px"] = finite(f.reprojection_px, field + ".reprojection_px");
    // Beyond the fitted poses: the contacts the scene marked, so a reader of the file needs no scene.
    ojson contacts = ojson::array();
    for (size_t i = 0; i < f.contacts.size() && i < (size_t)FEATURE_COUNT; ++i)
        if (f.contacts[i])
            contacts.push_back(posingFeatureName((int)i));
    if (f.keyframe && !contacts.empty())
        j["contacts"] = contacts;
    return j;
}

ojson playerJson(const ReconstructionPlayer& p, const std::string& field)
{
    ojson j;
    j["id"] = p.id;
    ojson segments;
    const std::vector<String> names = BodyDimensions::segmentNames();
    const std::vector<double> lengths = p.body.toVector();
    for (size_t i = 0; i < names.size(); ++i)
        segments[names[i]] = finite(lengths[i], field + ".segments." + names[i]);
    j["segments"] = segments;
    j["failed_keyframes"] = intList(p.failed_keyframes);
    j["failures"] = stringList(p.failures);
    ojson frames = ojson::array();
    for (size_t i = 0; i < p.frames.size(); ++i)
        frames.push_back(playerFrameJson(p.frames[i], field + ".frames[" + std::to_string(i) + "]"));
    j["frames"] = frames;
    return j;
}

ojson ballJson(const ReconstructionBall& b, const std::string& field)
{
    ojson j;
    j["id"] = b.id;
    ojson frames = ojson::array();
    for (size_t i = 0; i < b.frames.size(); ++i)
    {
        const std::string f = field + ".frames[" + std::to_string(i) + "]";
        ojson fj;
        fj["frame"] = b.frames[i].frame;
        fj["keyframe"] = b.frames[i].keyframe;
        fj["position"] = numbers(b.frames[i].position, f + ".position");
        frames.push_back(fj);
    }
    j["frames"] = frames;
    j["failed_keyframes"] = intList(b.failed_keyframes);
    j["failures"] = stringList(b.failures);
    return j;
}

// ---------------------------------------------------------------------------------------------------------------
// Reader: a node of the tree with its path, so that every error names the file and the field.

// The JSON tree read field by field; every error names the file and the field.
class Node : public detail::JsonNode
{
public:
    Node(const json* value, std::string path, const std::string& file)
        : detail::JsonNode(value, std::move(path), file, Error::StsParseError)
    {
    }
    Node(const detail::JsonNode& n) : detail::JsonNode(n) {}
};

class ReconstructionReader
{
public:
    ReconstructionReader(const json& root, const std::string& file) : root_(&root, "", file) {}

    Reconstruction read()
    {
        root_.object();
        const std::string fmt = root_["format"].string();
        if (fmt != kFormat)
            root_["format"].fail("must be \"" + std::string(kFormat) + "\", got \"" + fmt + "\"");
        const int version = root_["version"].integer(1, 1e9);
        if (version != kVersion)
            root_["version"].fail(format("version %d is newer than this program reads (%d)", version, kVersion));
        const Vec2d size = root_["image_size"].vec<2>();
        for (int i = 0; i < 2; ++i)
            if (!(size[i] >= 1) || size[i] != std::floor(size[i]) || size[i] > 100000)
                root_["image_size"].fail(format("must be two positive whole numbers of pixels, got [%g, %g]",
                                                size[0], size[1]));
        out_.image_size = Size((int)size[0], (int)size[1]);
        out_.fps = root_["fps"].positive();
        const Node range = root_["frame_range"];
        if (range.arraySize() != 2)
            range.fail("must hold 2 frame numbers");
        out_.frame_range = Vec2i(range.at(0).integer(0, 1e9), range.at(1).integer(0, 1e9));
        if (out_.frame_range[0] > out_.frame_range[1])
            range.fail(format("the first frame %d is after the last %d", out_.frame_range[0], out_.frame_range[1]));
        readFloor();
        readCameras();
        readPlayers();
        readBalls();
        return out_;
    }

private:
    int frame(const Node& n, int previous) const
    {
        const int f = n.integer(0, 1e9);
        if (f < out_.frame_range[0] || f > out_.frame_range[1])
            n.fail(format("frame %d is outside the frame range [%d, %d]", f, out_.frame_range[0],
                          out_.frame_range[1]));
        if (f <= previous)
            n.fail(format("frame %d does not follow frame %d: frames must be in increasing order", f, previous));
        return f;
    }

    // A list of failed key-frames and the optional reasons beside it (same length).
    void failures(const Node& frames_node, const Node& why_node, std::vector<int>& frames,
                  std::vector<String>& why) const
    {
        frames = frames_node.exists() ? frames_node.integers() : std::vector<int>();
        if (why_node.exists())
        {
            why = why_node.strings();
            if (why.size() != frames.size())
                why_node.fail(format("holds %d reasons for %d failed key-frames", (int)why.size(), (int)frames.size()));
        }
        else
            why.assign(frames.size(), String());
    }

    void readFloor()
    {
        const Node floor = root_["floor"];
        if (!floor.exists())
            return;
        floor.object();
        const Node corners = floor["world_corners"];
        if (!corners.exists())
            return;
        const size_t n = corners.arraySize();
        if (n != 0 && n != 4)
            corners.fail(format("must hold the 4 corners c1..c4 (or none), got %d", (int)n));
        for (size_t i = 0; i < n; ++i)
            out_.world_corners.push_back(corners.at(i).vec<3>());
    }

    void readCameras()
    {
        const Node cameras = root_["cameras"];
        // May be empty: a scene whose camera key-frames all lie outside its frame range.
        const size_t n = cameras.arraySize();
        int previous = -1;
        for (size_t i = 0; i < n; ++i)
        {
            const Node c = cameras.at(i);
            c.object();
            ReconstructionCamera rc;
            rc.frame = previous = frame(c["frame"], previous);
            rc.keyframe = c["keyframe"].boolean();
            rc.camera.fx = c["fx"].positive();
            rc.camera.fy = c["fy"].positive();
            rc.camera.cx = c["cx"].number();
            rc.camera.cy = c["cy"].number();
            rc.camera.rvec = c["rvec"].vec<3>();
            rc.camera.tvec = c["tvec"].vec<3>();
            rc.source = rc.keyframe ? CAMERA_SOURCE_MARKED : CAMERA_SOURCE_INTERPOLATED;
            if (c["source"].exists())
            {
                const std::string source = c["source"].string();
                rc.source = -1;
                for (int k = CAMERA_SOURCE_MARKED; k <= CAMERA_SOURCE_HELD; ++k)
                    if (source == cameraSourceName(k))
                        rc.source = k;
                if (rc.source < 0)
                    c["source"].fail("must be \"marked\", \"given\", \"interpolated\", \"tracked\" or \"held\", got \"" +
                                     source + "\"");
            }
            if (c["tracking_residual_px"].exists())
                rc.tracking_residual_px = c["tracking_residual_px"].number();
            out_.cameras.push_back(rc);
        }
        failures(root_["failed_camera_keyframes"], root_["camera_failures"], out_.failed_camera_keyframes,
                 out_.camera_failures);
    }

    void readPlayers()
    {
        const Node players = root_["players"];
        const size_t n = players.arraySize();
        std::set<std::string> ids;
        for (size_t i = 0; i < n; ++i)
        {
            const Node p = players.at(i);
            p.object();
            ReconstructionPlayer rp;
            rp.id = p["id"].string();
            if (!ids.insert(rp.id).second)
                p["id"].fail("\"" + rp.id + "\" is already the id of another player");
            const Node segments = p["segments"];
            segments.object();
            std::vector<double> lengths;
            for (const String& name : BodyDimensions::segmentNames())
                lengths.push_back(segments[name].positive());
            rp.body = BodyDimensions::fromVector(lengths);
            failures(p["failed_keyframes"].required(), p["failures"], rp.failed_keyframes, rp.failures);
            const Node frames = p["frames"];
            const size_t m = frames.arraySize();
            int previous = -1;
            for (size_t k = 0; k < m; ++k)
            {
                const Node f = frames.at(k);
                f.object();
                ReconstructionPlayerFrame rf;
                rf.frame = previous = frame(f["frame"], previous);
                rf.keyframe = f["keyframe"].boolean();
                const Node joints = f["joints"];
                joints.object();
                for (int j = 0; j < FEATURE_COUNT; ++j)
                    rf.joints.push_back(joints[posingFeatureName(j)].vec<3>());
                const Node root = f["root"];
                root.object();
                rf.pose.root_position = root["position"].vec<3>();
                rf.pose.rotations.assign(JOINT_COUNT, Vec4d(1, 0, 0, 0));
                rf.pose.rotations[JOINT_PELVIS] = root["orientation"].quaternion();
                const Node rotations = f["rotations"];
                rotations.object();
                for (int j = 1; j < JOINT_COUNT; ++j)
                    rf.pose.rotations[j] = rotations[jointName(j)].quaternion();
                if (rf.keyframe)
                {
                    rf.reprojection_px = f["reprojection_px"].number();
                    if (rf.reprojection_px < 0)
                        f["reprojection_px"].fail(format("must not be negative, got %g", rf.reprojection_px));
                }
                else
                    rf.reprojection_px = std::numeric_limits<double>::quiet_NaN();
                const Node contacts = f["contacts"];
                if (contacts.exists())
                {
                    rf.contacts.assign(FEATURE_COUNT, 0);
                    const std::vector<String> names = contacts.strings();
                    for (size_t c = 0; c < names.size(); ++c)
                    {
                        const int feature = posingFeatureIndex(names[c]);
                        if (feature < 0)
                            contacts.at(c).fail("\"" + names[c] + "\" is not one of the 14 key-point names");
                        rf.contacts[feature] = 1;
                    }
                }
                rp.frames.push_back(rf);
            }
            out_.players.push_back(rp);
        }
    }

    void readBalls()
    {
        const Node balls = root_["balls"];
        const size_t n = balls.arraySize();
        std::set<std::string> ids;
        for (size_t i = 0; i < n; ++i)
        {
            const Node b = balls.at(i);
            b.object();
            ReconstructionBall rb;
            rb.id = b["id"].string();
            if (!ids.insert(rb.id).second)
                b["id"].fail("\"" + rb.id + "\" is already the id of another ball");
            const Node frames = b["frames"];
            const size_t m = frames.arraySize();
            int previous = -1;
            for (size_t k = 0; k < m; ++k)
            {
                const Node f = frames.at(k);
                f.object();
                ReconstructionBallFrame rf;
                rf.frame = previous = frame(f["frame"], previous);
                rf.keyframe = f["keyframe"].boolean();
                rf.position = f["position"].vec<3>();
                rb.frames.push_back(rf);
            }
            failures(b["failed_keyframes"], b["failures"], rb.failed_keyframes, rb.failures);
            out_.balls.push_back(rb);
        }
    }

    Node root_;
    Reconstruction out_;
};

}  // namespace

String formatReconstruction(const Reconstruction& r)
{
    ojson j;
    j["format"] = kFormat;
    j["version"] = kVersion;
    j["image_size"] = {r.image_size.width, r.image_size.height};
    j["fps"] = finite(r.fps, "fps");
    j["frame_range"] = {r.frame_range[0], r.frame_range[1]};
    ojson corners = ojson::array();
    for (size_t i = 0; i < r.world_corners.size(); ++i)
        corners.push_back(numbers(r.world_corners[i], "floor.world_corners[" + std::to_string(i) + "]"));
    j["floor"]["world_corners"] = corners;
    ojson cameras = ojson::array();
    for (size_t i = 0; i < r.cameras.size(); ++i)
        cameras.push_back(cameraJson(r.cameras[i], "cameras[" + std::to_string(i) + "]"));
    j["cameras"] = cameras;
    j["failed_camera_keyframes"] = intList(r.failed_camera_keyframes);
    j["camera_failures"] = stringList(r.camera_failures);
    ojson players = ojson::array();
    for (size_t i = 0; i < r.players.size(); ++i)
        players.push_back(playerJson(r.players[i], "players[" + std::to_string(i) + "]"));
    j["players"] = players;
    ojson balls = ojson::array();
    for (size_t i = 0; i < r.balls.size(); ++i)
        balls.push_back(ballJson(r.balls[i], "balls[" + std::to_string(i) + "]"));
    j["balls"] = balls;
    std::string text;
    pretty(j, 0, text);
    return text + "\n";
}

void writeReconstruction(const String& path, const Reconstruction& reconstruction)
{
    // Everything that can fail on the content (a NaN) fails before a file is touched.
    const String text = formatReconstruction(reconstruction);
    detail::writeFileAtomically(path, text);
}

Reconstruction parseReconstruction(const String& text, const String& name)
{
    json root;
    try
    {
        root = json::parse(text);
    }
    catch (const json::exception& e)
    {
        CV_Error(Error::StsParseError, name + ": not valid JSON: " + e.what());
    }
    return ReconstructionReader(root, name).read();
}

Reconstruction readReconstruction(const String& path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in)
        CV_Error(Error::StsError, path + ": cannot open for reading");
    std::stringstream s;
    s << in.rdbuf();
    return parseReconstruction(s.str(), path);
}

}  // namespace sportpose
}  // namespace cv
