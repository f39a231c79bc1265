// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "floor_features_json.hpp"

#include <fstream>
#include <sstream>

namespace cv {
namespace sportpose {
namespace detail {

namespace {

Point2d point(const JsonNode& n)
{
    const std::vector<double> p = n.numbers(2);
    return Point2d(p[0], p[1]);
}

std::vector<Point2d> points(const JsonNode& n)
{
    std::vector<Point2d> out;
    for (size_t i = 0, k = n.arraySize(); i < k; ++i)
        out.push_back(point(n.at(i)));
    return out;
}

const FieldTemplate& needField(const JsonNode& n, const FieldTemplate* field)
{
    if (!field)
        n.fail("names a template line, point or circle, but no field template is given (floor.template)");
    return *field;
}

}  // namespace

bool hasFloorFeatures(const JsonNode& object)
{
    return object["points"].exists() || object["lines"].exists() || object["circles"].exists();
}

FloorFeatures floorFeaturesFromJson(const JsonNode& object, const FieldTemplate* field)
{
    FloorFeatures f;
    const JsonNode pts = object["points"];
    if (pts.exists())
        for (size_t i = 0, n = pts.arraySize(); i < n; ++i)
        {
            const JsonNode p = pts.at(i);
            p.object();
            FloorPointFeature fp;
            if (p["template_point"].exists())
            {
                const FieldTemplate& t = needField(p["template_point"], field);
                const int k = t.findPoint(p["template_point"].string());
                if (k < 0)
                    p["template_point"].fail("no point \"" + p["template_point"].string() + "\" in the template");
                fp.floor = t.points[k].floor;
            }
            else
                fp.floor = point(p["floor"]);
            fp.image = point(p["image"]);
            f.points.push_back(fp);
        }
    const JsonNode lines = object["lines"];
    if (lines.exists())
        for (size_t i = 0, n = lines.arraySize(); i < n; ++i)
        {
            const JsonNode l = lines.at(i);
            l.object();
            FloorLineFeature fl;
            if (l["template_line"].exists())
            {
                const FieldTemplate& t = needField(l["template_line"], field);
                fl.name = l["template_line"].string();
                const int k = t.findLine(fl.name);
                if (k < 0)
                    l["template_line"].fail("no line \"" + fl.name + "\" in the template");
                fl.floor_a = t.lines[k].a;
                fl.floor_b = t.lines[k].b;
            }
            else
            {
                const JsonNode ends = l["floor"];
                if (ends.arraySize() != 2)
                    ends.fail("a line has two floor end points [[a1, b1], [a2, b2]]");
                fl.floor_a = point(ends.at(0));
                fl.floor_b = point(ends.at(1));
                if (!(norm(fl.floor_a - fl.floor_b) > 1e-6))
                    ends.fail("the two floor end points are the same point");
            }
            fl.image = points(l["image"]);
            if (fl.image.size() < 2)
                l["image"].fail(format("a line needs two or more image points along it, got %d", (int)fl.image.size()));
            f.lines.push_back(fl);
        }
    const JsonNode circles = object["circles"];
    if (circles.exists())
        for (size_t i = 0, n = circles.arraySize(); i < n; ++i)
        {
            const JsonNode c = circles.at(i);
            c.object();
            FloorCircleFeature fc;
            if (c["template_circle"].exists())
            {
                const FieldTemplate& t = needField(c["template_circle"], field);
                fc.name = c["template_circle"].string();
                const int k = t.findCircle(fc.name);
                if (k < 0)
                    c["template_circle"].fail("no circle \"" + fc.name + "\" in the template");
                fc.centre = t.circles[k].centre;
                fc.radius = t.circles[k].radius;
            }
            else
            {
                fc.centre = point(c["centre"]);
                fc.radius = c["radius"].positive();
            }
            fc.image = points(c["image"]);
            if (fc.image.empty())
                c["image"].fail("no image points along the circle");
            f.circles.push_back(fc);
        }
    return f;
}

}  // namespace detail

FloorFeatures parseFloorFeatures(const String& text, const String& name)
{
    nlohmann::json tree;
    try
    {
        tree = nlohmann::json::parse(text);
    }
    catch (const nlohmann::json::exception& e)
    {
        CV_Error(Error::StsParseError, name + ": not valid JSON (" + e.what() + ")");
    }
    const detail::JsonNode root(&tree, "", name, Error::StsBadArg);
    root.object();
    const FloorFeatures f = detail::floorFeaturesFromJson(root, nullptr);
    checkFloorFeatures(f, name);
    return f;
}

FloorFeatures readFloorFeatures(const String& path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in)
        CV_Error(Error::StsObjectNotFound, path + ": cannot open the features file");
    std::ostringstream text;
    text << in.rdbuf();
    return parseFloorFeatures(text.str(), path);
}

}  // namespace sportpose
}  // namespace cv
