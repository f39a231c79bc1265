// This file is part of sportpose. Anti-aliased drawing straight on the planes of a YUV 4:2:0 frame.
#ifndef SPORTPOSE_OVERLAY_YUV_CANVAS_HPP
#define SPORTPOSE_OVERLAY_YUV_CANVAS_HPP

#include <cstdint>

#include <opencv2/core.hpp>

namespace sportpose_overlay {

//! A colour as the frame stores it.
struct YuvColor
{
    uint8_t y = 0, u = 128, v = 128;
};

/** @brief Draws anti-aliased shapes on the Y, U and V planes of a YUV 4:2:0 frame in place.

Nothing is converted: every shape is rasterised twice, on the luma grid and on the half-resolution chroma grid
(chroma sited as MPEG-2/H.264 do it: co-sited with even luma columns, between two luma rows), and each sample is
blended towards the colour by the fraction of it the shape covers (coverage from the distance of the sample
centre to the shape, a one-pixel box filter). Only the samples under a shape are visited, so the cost is the
area drawn, not the frame. Coordinates are OpenCV's (the centre of the top-left pixel is (0, 0)).
*/
class YuvCanvas
{
public:
    /** @param y,u,v the planes; @param y_stride,u_stride,v_stride their line sizes in bytes
    @param width,height the luma size; @param bt709 BT.709 colours (else BT.601); @param full_range 0-255
    (JPEG) levels instead of 16-235 */
    YuvCanvas(uint8_t* y, int y_stride, uint8_t* u, int u_stride, uint8_t* v, int v_stride, int width, int height,
              bool bt709, bool full_range);

    int width() const { return width_; }
    int height() const { return height_; }
    //! The frame's value of an sRGB colour (0-255 each).
    YuvColor color(int r, int g, int b) const;

    //! A line segment of the given width (pixels) with round ends.
    void line(cv::Point2d a, cv::Point2d b, double width, const YuvColor& color, double opacity = 1.0);
    //! A filled disc.
    void disc(cv::Point2d centre, double radius, const YuvColor& color, double opacity = 1.0);
    //! A circle of the given line width.
    void ring(cv::Point2d centre, double radius, double width, const YuvColor& color, double opacity = 1.0);
    //! A filled axis-aligned rectangle [x0, x1] x [y0, y1] (pixel centres), anti-aliased at its borders.
    void rectangle(cv::Point2d top_left, cv::Point2d bottom_right, const YuvColor& color, double opacity = 1.0);
    /** @brief Blends @p color through a coverage mask (CV_8UC1, 255 = fully covered) whose top-left pixel goes to
    @p origin: how text rendered by cv::putText into a small mask is drawn without converting the frame. */
    void mask(const cv::Mat& coverage, cv::Point origin, const YuvColor& color, double opacity = 1.0);

private:
    struct Plane
    {
        uint8_t* data;
        int stride, width, height;
    };
    template <class Shape>
    void fill(const Shape& luma, const Shape& chroma, const YuvColor& color, double opacity);

    Plane y_, u_, v_;
    int width_, height_;
    bool bt709_, full_range_;
};

}  // namespace sportpose_overlay

#endif
