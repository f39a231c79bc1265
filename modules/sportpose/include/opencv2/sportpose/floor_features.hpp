// This file is part of sportpose, a module in the style of OpenCV contrib.
#ifndef OPENCV_SPORTPOSE_FLOOR_FEATURES_HPP
#define OPENCV_SPORTPOSE_FLOOR_FEATURES_HPP

#include <opencv2/core.hpp>

#include <vector>

namespace cv {
namespace sportpose {

//! @addtogroup sportpose
//! @{

/** @brief A floor point of known floor coordinates marked in the image.

Floor coordinates (a, b) are those of FloorCalibration: the world point of (a, b) is (a, floor_y_sign * b, 0).
*/
struct CV_EXPORTS_W_SIMPLE FloorPointFeature
{
    CV_PROP_RW Point2d floor;  //!< floor coordinates (a, b), metres
    CV_PROP_RW Point2d image;  //!< where it is seen, pixels
};

/** @brief Points marked along a straight floor line whose two floor end points are known.

The marked points need not be the end points, nor near them: any two or more points anywhere along the part of
the line that is in view. A line's image residual is the distance of each marked point to the projected line.
*/
struct CV_EXPORTS_W_SIMPLE FloorLineFeature
{
    CV_PROP_RW Point2d floor_a;              //!< one end point of the line, floor coordinates, metres
    CV_PROP_RW Point2d floor_b;              //!< the other end point, metres (distinct from floor_a)
    CV_PROP_RW std::vector<Point2d> image;   //!< two or more points along its image, pixels
    CV_PROP_RW String name;                  //!< optional (a field template's line name), for messages
};

/** @brief Points marked along a floor circle (a centre circle, a penalty arc) of known centre and radius.

A circle's image residual is the image distance of each marked point to the image of the floor circle's point
nearest to its floor point. Five or more points over a good part of the circle let it help the initial
estimate; fewer only refine.
*/
struct CV_EXPORTS_W_SIMPLE FloorCircleFeature
{
    CV_PROP_RW Point2d centre;               //!< floor coordinates of the centre, metres
    CV_PROP_RW double radius = 0;            //!< metres, > 0
    CV_PROP_RW std::vector<Point2d> image;   //!< points along its image, pixels
    CV_PROP_RW String name;                  //!< optional, for messages
};

/** @brief What is in view of one frame and known on the floor: points, points along lines, points along
circles, in any mix (see FloorCalibrator::calibrateFeatures). */
struct CV_EXPORTS_W_SIMPLE FloorFeatures
{
    CV_PROP_RW std::vector<FloorPointFeature> points;    //!< individual floor points
    CV_PROP_RW std::vector<FloorLineFeature> lines;      //!< points along straight lines
    CV_PROP_RW std::vector<FloorCircleFeature> circles;  //!< points along circles

    //! The number of marked image points of every kind.
    CV_WRAP int markCount() const;
    /** Adds the four corners c1..c4 of a floor rectangle |c1c2| x |c1c4| = @p rect_size as points, in the floor
    coordinates of rectangleFloorPoints(). */
    CV_WRAP void addRectangle(const std::vector<Point2d>& image_corners, Size2d rect_size);
};

/** @brief Throws cv::Exception (StsBadArg) naming @p what and the feature when @p features are malformed or too
few: a coordinate that is not finite, a line with fewer than two image points or equal end points, a circle
without a positive radius, or fewer constraints than a floor homography has unknowns (8: a point gives two, a
line two, a circle up to five). */
CV_EXPORTS_W void checkFloorFeatures(const FloorFeatures& features, const String& what = "features");

/** @brief Reads floor features from a JSON file `{"points": [{"floor": [a, b], "image": [u, v]}, ...],
"lines": [{"floor": [[a1, b1], [a2, b2]], "image": [[u, v], ...]}, ...], "circles": [{"centre": [a, b],
"radius": r, "image": [[u, v], ...]}, ...]}` (each list optional; see doc/formats.md) and checks them with
checkFloorFeatures(). Throws cv::Exception naming the file and the field.
@param path the file */
CV_EXPORTS_W FloorFeatures readFloorFeatures(const String& path);

/** @brief Parses floor features held in memory; see readFloorFeatures().
@param text the JSON text
@param name the name to use in error messages */
CV_EXPORTS_W FloorFeatures parseFloorFeatures(const String& text, const String& name = "features");

//! @}

}  // namespace sportpose
}  // namespace cv

#endif
