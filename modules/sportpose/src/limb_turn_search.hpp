// This file is part of sportpose, a module in the style of OpenCV contrib.
// A limb segment carried from one frame to the next by turning it about its parent joint until its texture matches.
#ifndef OPENCV_SPORTPOSE_LIMB_TURN_SEARCH_HPP
#define OPENCV_SPORTPOSE_LIMB_TURN_SEARCH_HPP

#include <vector>

#include <opencv2/core.hpp>

namespace cv {
namespace sportpose {
namespace detail {

/** A grey frame (CV_8UC1) as the limb search reads it: CV_32F, smoothed (sub-pixel samples vary smoothly with
position), within a region of it alone (a frame is 640 x 480 to 1920 x 1080, a player a tenth of it); nothing is read outside. */
struct LimbSearchFrame
{
    Mat grey;      //!< the region
    Point origin;  //!< the region's top-left corner in the frame
};
LimbSearchFrame limbSearchFrame(const Mat& frame, const Rect& region);

/** The grey levels along a limb segment from joint a to joint b on one frame: a strip from 15 % to 85 % of the way
(the ends are shared with the neighbouring segments), @p half_width of the length wide either side of the axis (at
least a pixel). */
struct LimbStrip
{
    std::vector<Point2f> at;   //!< per sample: (fraction of the length along, pixels across)
    std::vector<float> grey;
    double direction = 0;      //!< of a -> b, radians
    double length = 0;         //!< pixels
    bool valid() const { return at.size() >= 8; }
};
LimbStrip limbStrip(const LimbSearchFrame& frame, Point2f a, Point2f b, double half_width);

struct LimbTurn
{
    Point2f child;          //!< where the segment's far joint is
    double direction = 0;   //!< of the segment, radians
    double cost = 1e30;     //!< at the best turn: the mean over the templates of the truncated squared grey differences
    double typical = 1e30;  //!< the median of that cost over the turns searched (what a wrong turn costs)
};

/** Where the segment whose strips on earlier frames are @p templates lies on @p next when its near joint is at
@p pivot: the direction, within 35 degrees of @p predicted_direction (a limb turns by a few degrees a frame, at
most about fifteen), and the length, within 2 % of @p length (foreshortening changes it slowly), whose strip
matches the templates best. Each grey difference is truncated at 15 grey levels, so that the part of a strip hidden
by another limb costs no more than a mismatch. */
LimbTurn searchLimbTurn(const std::vector<const LimbStrip*>& templates, const LimbSearchFrame& next, Point2f pivot,
                        double predicted_direction, double length);

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
