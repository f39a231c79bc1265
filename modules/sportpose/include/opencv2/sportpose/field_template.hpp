// This file is part of sportpose, a module in the style of OpenCV contrib.
#ifndef OPENCV_SPORTPOSE_FIELD_TEMPLATE_HPP
#define OPENCV_SPORTPOSE_FIELD_TEMPLATE_HPP

#include <opencv2/core.hpp>

#include <vector>

#include "opencv2/sportpose/floor_features.hpp"

namespace cv {
namespace sportpose {

//! @addtogroup sportpose
//! @{

//! @brief A named straight line of a field's markings, by its two floor end points.
struct CV_EXPORTS_W_SIMPLE FieldLine
{
    CV_PROP_RW String name;     //!< unique in its template
    CV_PROP_RW Point2d a;       //!< one end, floor coordinates, metres
    CV_PROP_RW Point2d b;       //!< the other end, metres
};

//! @brief A named circle (or arc) of a field's markings.
struct CV_EXPORTS_W_SIMPLE FieldCircle
{
    CV_PROP_RW String name;     //!< unique in its template
    CV_PROP_RW Point2d centre;  //!< floor coordinates, metres
    CV_PROP_RW double radius = 0;  //!< metres
};

//! @brief A named point of a field's markings (a corner, a penalty mark).
struct CV_EXPORTS_W_SIMPLE FieldPoint
{
    CV_PROP_RW String name;     //!< unique in its template
    CV_PROP_RW Point2d floor;   //!< floor coordinates, metres
};

/** @brief The markings of a sports field in floor coordinates (a, b), as the sport's rules draw them: what a floor
key-frame may name instead of giving floor coordinates (samples/data/fields/ holds soccer, handball, basketball,
Gaelic football and hurling, and a jai-alai cancha). */
struct CV_EXPORTS_W_SIMPLE FieldTemplate
{
    CV_PROP_RW String name;                     //!< the sport or ground
    CV_PROP_RW Size2d size;                     //!< the field's outline, metres
    CV_PROP_RW std::vector<FieldLine> lines;    //!< straight lines
    CV_PROP_RW std::vector<FieldCircle> circles;  //!< circles and arcs
    CV_PROP_RW std::vector<FieldPoint> points;  //!< points

    //! The index of the line named @p name, or -1.
    CV_WRAP int findLine(const String& name) const;
    //! The index of the circle named @p name, or -1.
    CV_WRAP int findCircle(const String& name) const;
    //! The index of the point named @p name, or -1.
    CV_WRAP int findPoint(const String& name) const;
};

/** @brief Reads a field template (JSON, `"format": "sportpose-field"`; see doc/formats.md). Throws cv::Exception
naming the file and the field on a malformed template (a line with equal end points, a repeated name, a
non-positive radius...).
@param path the template file */
CV_EXPORTS_W FieldTemplate readFieldTemplate(const String& path);

/** @brief Parses a field template held in memory; see readFieldTemplate().
@param text the file contents (JSON)
@param name the name to use in error messages */
CV_EXPORTS_W FieldTemplate parseFieldTemplate(const String& text, const String& name = "field template");

//! @}

}  // namespace sportpose
}  // namespace cv

#endif
