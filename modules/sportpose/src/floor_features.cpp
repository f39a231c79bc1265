// This file is part of sportpose, a module in the style of OpenCV contrib.
// What a floor key-frame may show: points, points along lines and circles; their checks.
#include "precomp.hpp"
#include "floor_homography.hpp"

#include "opencv2/sportpose/floor_features.hpp"

namespace cv {
namespace sportpose {

int FloorFeatures::markCount() const
{
    int n = (int)points.size();
    for (const FloorLineFeature& l : lines)
        n += (int)l.image.size();
    for (const FloorCircleFeature& c : circles)
        n += (int)c.image.size();
    return n;
}

void FloorFeatures::addRectangle(const std::vector<Point2d>& image_corners, Size2d rect_size)
{
    if (image_corners.size() != 4)
        CV_Error_(Error::StsBadSize, ("image_corners: a floor rectangle has exactly 4 corners, got %d",
                                      (int)image_corners.size()));
    Point2d floor[4];
    detail::rectangleFloorCorners(rect_size, floor);
    for (int i = 0; i < 4; ++i)
        points.push_back(FloorPointFeature{floor[i], image_corners[i]});
}

namespace {

bool finite(const Point2d& p)
{
    return std::isfinite(p.x) && std::isfinite(p.y);
}

std::string label(const String& kind, size_t i, const String& name)
{
    return name.empty() ? format("%s[%d]", kind.c_str(), (int)i) : format("%s[%d] (\"%s\")", kind.c_str(), (int)i,
                                                                             name.c_str());
}

void checkImagePoints(const std::vector<Point2d>& image, const std::string& where)
{
    for (size_t k = 0; k < image.size(); ++k)
        if (!finite(image[k]))
            CV_Error_(Error::StsBadArg, ("%s: image point %d is not finite (%g, %g)", where.c_str(), (int)k + 1,
                                         image[k].x, image[k].y));
}

}  // namespace

void checkFloorFeatures(const FloorFeatures& f, const String& what)
{
    // Constraints on the floor -> image homography (8 unknowns): a point fixes two, a line two (however many of
    // its points are marked), a circle up to five.
    int constraints = 0;
    for (size_t i = 0; i < f.points.size(); ++i)
    {
        const std::string where = what + ": " + label("points", i, "");
        if (!finite(f.points[i].floor))
            CV_Error_(Error::StsBadArg, ("%s: the floor point is not finite", where.c_str()));
        if (!finite(f.points[i].image))
            CV_Error_(Error::StsBadArg, ("%s: the image point is not finite", where.c_str()));
        constraints += 2;
    }
    for (size_t i = 0; i < f.lines.size(); ++i)
    {
        const FloorLineFeature& l = f.lines[i];
        const std::string where = what + ": " + label("lines", i, l.name);
        if (!finite(l.floor_a) || !finite(l.floor_b))
            CV_Error_(Error::StsBadArg, ("%s: a floor end point is not finite", where.c_str()));
        if (!(norm(l.floor_a - l.floor_b) > 1e-6))
            CV_Error_(Error::StsBadArg, ("%s: the two floor end points are the same point (%g, %g)", where.c_str(),
                                         l.floor_a.x, l.floor_a.y));
        if (l.image.size() < 2)
            CV_Error_(Error::StsBadArg, ("%s: a line needs two or more image points along it, got %d", where.c_str(),
                                         (int)l.image.size()));
        checkImagePoints(l.image, where);
        double spread = 0;
        for (const Point2d& p : l.image)
            spread = std::max(spread, norm(p - l.image[0]));
        if (!(spread > 1e-6))
            CV_Error_(Error::StsBadArg, ("%s: its image points are all the same point", where.c_str()));
        constraints += 2;
    }
    for (size_t i = 0; i < f.circles.size(); ++i)
    {
        const FloorCircleFeature& c = f.circles[i];
        const std::string where = what + ": " + label("circles", i, c.name);
        if (!finite(c.centre))
            CV_Error_(Error::StsBadArg, ("%s: the centre is not finite", where.c_str()));
        if (!(c.radius > 0) || !std::isfinite(c.radius))
            CV_Error_(Error::StsBadArg, ("%s: the radius must be positive (metres), got %g", where.c_str(), c.radius));
        if (c.image.empty())
            CV_Error_(Error::StsBadArg, ("%s: no image points along it", where.c_str()));
        checkImagePoints(c.image, where);
        constraints += std::min((int)c.image.size(), 5);
    }
    if (constraints < 8)
        CV_Error_(Error::StsBadArg,
                  ("%s: too few features to place the floor (%d constraints, 8 needed: e.g. four points, four lines, "
                   "or two points and two lines)", what.c_str(), constraints));
}

}  // namespace sportpose
}  // namespace cv
