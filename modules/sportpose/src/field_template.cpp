// This file is part of sportpose, a module in the style of OpenCV contrib.
// Field templates: the named markings of a sports field, read from JSON.
#include "precomp.hpp"
#include "json_node.hpp"

#include <fstream>
#include <set>
#include <sstream>

#include "opencv2/sportpose/field_template.hpp"

namespace cv {
namespace sportpose {

namespace {

template <typename T>
int findNamed(const std::vector<T>& items, const String& name)
{
    for (size_t i = 0; i < items.size(); ++i)
        if (items[i].name == name)
            return (int)i;
    return -1;
}

Point2d floorPoint(const detail::JsonNode& n)
{
    const std::vector<double> p = n.numbers(2);
    return Point2d(p[0], p[1]);
}

}  // namespace

int FieldTemplate::findLine(const String& name) const
{
    return findNamed(lines, name);
}

int FieldTemplate::findCircle(const String& name) const
{
    return findNamed(circles, name);
}

int FieldTemplate::findPoint(const String& name) const
{
    return findNamed(points, name);
}

FieldTemplate parseFieldTemplate(const String& text, const String& name)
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
    if (root["format"].exists() && root["format"].string() != "sportpose-field")
        root["format"].fail("must be \"sportpose-field\", got \"" + root["format"].string() + "\"");
    FieldTemplate t;
    if (root["name"].exists())
        t.name = root["name"].string();
    const std::vector<double> size = root["size"].numbers(2);
    if (!(size[0] > 0) || !(size[1] > 0))
        root["size"].fail(format("both sides must be positive (metres), got [%g, %g]", size[0], size[1]));
    t.size = Size2d(size[0], size[1]);
    std::set<std::string> names;
    const auto unique = [&](const detail::JsonNode& n) {
        const std::string s = n.string();
        if (s.empty())
            n.fail("must not be empty");
        if (!names.insert(s).second)
            n.fail("the name \"" + s + "\" is used twice");
        return s;
    };
    const detail::JsonNode lines = root["lines"];
    if (lines.exists())
        for (size_t i = 0, n = lines.arraySize(); i < n; ++i)
        {
            const detail::JsonNode l = lines.at(i);
            l.object();
            FieldLine line;
            line.name = unique(l["name"]);
            const detail::JsonNode ends = l["floor"];
            if (ends.arraySize() != 2)
                ends.fail("a line has two end points [[a1, b1], [a2, b2]]");
            line.a = floorPoint(ends.at(0));
            line.b = floorPoint(ends.at(1));
            if (!(norm(line.a - line.b) > 1e-6))
                ends.fail("the two end points are the same point");
            t.lines.push_back(line);
        }
    const detail::JsonNode circles = root["circles"];
    if (circles.exists())
        for (size_t i = 0, n = circles.arraySize(); i < n; ++i)
        {
            const detail::JsonNode c = circles.at(i);
            c.object();
            FieldCircle circle;
            circle.name = unique(c["name"]);
            circle.centre = floorPoint(c["centre"]);
            circle.radius = c["radius"].positive();
            t.circles.push_back(circle);
        }
    const detail::JsonNode points = root["points"];
    if (points.exists())
        for (size_t i = 0, n = points.arraySize(); i < n; ++i)
        {
            const detail::JsonNode p = points.at(i);
            p.object();
            FieldPoint point;
            point.name = unique(p["name"]);
            point.floor = floorPoint(p["floor"]);
            t.points.push_back(point);
        }
    return t;
}

FieldTemplate readFieldTemplate(const String& path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in)
        CV_Error(Error::StsObjectNotFound, path + ": cannot open the field template");
    std::ostringstream text;
    text << in.rdbuf();
    return parseFieldTemplate(text.str(), path);
}

}  // namespace sportpose
}  // namespace cv
