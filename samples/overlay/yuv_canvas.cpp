// This file is part of sportpose. Anti-aliased drawing straight on the planes of a YUV 4:2:0 frame.
#include "yuv_canvas.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sportpose_overlay {

namespace {

const double kInf = std::numeric_limits<double>::infinity();

// Luma coordinates to chroma coordinates: chroma sample (i, j) sits at luma (2i, 2j + 0.5).
cv::Point2d toChroma(cv::Point2d p)
{
    return cv::Point2d(0.5 * p.x, 0.5 * (p.y - 0.5));
}

// Coverage of a sample at distance `outside` inside the shape's edge (positive = inside), peak-limited for shapes
// thinner than a sample.
inline double ramp(double inside, double peak)
{
    return std::min(peak, std::max(0.0, inside));
}

// The x range at row y of a disc of radius r around c, merged into [lo, hi].
inline void discSpan(cv::Point2d c, double r, double y, double& lo, double& hi)
{
    const double dy = y - c.y;
    if (std::abs(dy) > r)
        return;
    const double w = std::sqrt(r * r - dy * dy);
    lo = std::min(lo, c.x - w);
    hi = std::max(hi, c.x + w);
}

//! A segment with round ends: every sample within `half` of the segment is covered.
struct Capsule
{
    cv::Point2d a, b, d;  // ends and unit direction
    double length, half, outer, peak;
    double inv_dx, inv_dy;  // 1 / d.x, 1 / d.y (when not ~0)

    Capsule(cv::Point2d a_, cv::Point2d b_, double half_width) : a(a_), b(b_), half(half_width)
    {
        const cv::Point2d ab = b - a;
        length = std::sqrt(ab.dot(ab));
        d = length > 1e-12 ? ab * (1.0 / length) : cv::Point2d(1, 0);
        outer = half + 0.5;
        peak = std::min(1.0, 2 * half);
        inv_dx = std::abs(d.x) > 1e-9 ? 1.0 / d.x : 0.0;
        inv_dy = std::abs(d.y) > 1e-9 ? 1.0 / d.y : 0.0;
    }
    Capsule chroma() const { return Capsule(toChroma(a), toChroma(b), 0.5 * half); }
    void rows(double& y0, double& y1) const
    {
        y0 = std::min(a.y, b.y) - outer;
        y1 = std::max(a.y, b.y) + outer;
    }
    bool span(double y, double& lo, double& hi) const
    {
        lo = kInf, hi = -kInf;
        discSpan(a, outer, y, lo, hi);
        discSpan(b, outer, y, lo, hi);
        // The straight part: |s| <= outer and 0 <= t <= length, with t = d . (p - a) and s = n . (p - a),
        // n = (-d.y, d.x); both linear in x along the row, so their bounds are a multiplication away (this runs
        // once per row of every line: divisions here would cost more than the pixels).
        const double ry = y - a.y;
        double l = -kInf, h = kInf;
        if (std::abs(d.y) > 1e-9)
        {
            double x0 = (d.x * ry - outer) * inv_dy, x1 = (d.x * ry + outer) * inv_dy;
            if (x0 > x1)
                std::swap(x0, x1);
            l = x0, h = x1;
        }
        else if (std::abs(d.x * ry) > outer)
            return lo <= hi;
        if (std::abs(d.x) > 1e-9)
        {
            double x0 = -d.y * ry * inv_dx, x1 = (length - d.y * ry) * inv_dx;
            if (x0 > x1)
                std::swap(x0, x1);
            l = std::max(l, x0), h = std::min(h, x1);
        }
        else if (d.y * ry < 0 || d.y * ry > length)
            return lo <= hi;
        if (l <= h)
            lo = std::min(lo, a.x + l), hi = std::max(hi, a.x + h);
        return lo <= hi;
    }
    // The samples x0..x1 of row y, walking the segment's frame (t along it, s across it) incrementally: only the
    // round ends need a square root.
    template <class Blend>
    void scan(int y, int x0, int x1, Blend& blend) const
    {
        const double px = x0 - a.x, py = y - a.y;
        double t = px * d.x + py * d.y, s = -px * d.y + py * d.x;
        for (int x = x0; x <= x1; ++x, t += d.x, s -= d.y)
        {
            double distance;
            if (t < 0)
                distance = std::sqrt(t * t + s * s);
            else if (t > length)
                distance = std::sqrt((t - length) * (t - length) + s * s);
            else
                distance = std::abs(s);
            const double c = ramp(outer - distance, peak);
            if (c > 0)
                blend(x, y, c);
        }
    }
};

//! A circle of radius `radius` whose line is `2 half` wide; a disc when `filled`.
struct Round
{
    cv::Point2d c;
    double radius, half, outer, peak;
    bool filled;

    Round(cv::Point2d c_, double radius_, double half_, bool filled_)
        : c(c_), radius(radius_), half(half_), filled(filled_)
    {
        outer = filled ? radius + 0.5 : radius + half + 0.5;
        peak = std::min(1.0, 2 * (filled ? radius : half));
    }
    Round chroma() const { return Round(toChroma(c), 0.5 * radius, 0.5 * half, filled); }
    void rows(double& y0, double& y1) const
    {
        y0 = c.y - outer;
        y1 = c.y + outer;
    }
    bool span(double y, double& lo, double& hi) const
    {
        lo = kInf, hi = -kInf;
        discSpan(c, outer, y, lo, hi);
        return lo <= hi;
    }
    template <class Blend>
    void scan(int y, int x0, int x1, Blend& blend) const
    {
        for (int x = x0; x <= x1; ++x)
        {
            const double c = coverage(x, y);
            if (c > 0)
                blend(x, y, c);
        }
    }
    double coverage(double x, double y) const
    {
        const double r = std::sqrt((x - c.x) * (x - c.x) + (y - c.y) * (y - c.y));
        return filled ? ramp(radius + 0.5 - r, peak) : ramp(half + 0.5 - std::abs(r - radius), peak);
    }
};

//! An axis-aligned box [x0, x1] x [y0, y1].
struct Box
{
    cv::Point2d p0, p1;

    Box(cv::Point2d a, cv::Point2d b) : p0(std::min(a.x, b.x), std::min(a.y, b.y)),
                                        p1(std::max(a.x, b.x), std::max(a.y, b.y)) {}
    Box chroma() const
    {
        // The same area: a luma sample spans [x - 0.5, x + 0.5], a chroma sample two of them.
        const cv::Point2d a = toChroma(p0 - cv::Point2d(0.5, 0.5)) + cv::Point2d(0.5, 0.5);
        const cv::Point2d b = toChroma(p1 + cv::Point2d(0.5, 0.5)) - cv::Point2d(0.5, 0.5);
        return Box(a, b);
    }
    void rows(double& y0, double& y1) const
    {
        y0 = p0.y - 0.5;
        y1 = p1.y + 0.5;
    }
    bool span(double, double& lo, double& hi) const
    {
        lo = p0.x - 0.5;
        hi = p1.x + 0.5;
        return true;
    }
    template <class Blend>
    void scan(int y, int x0, int x1, Blend& blend) const
    {
        for (int x = x0; x <= x1; ++x)
        {
            const double c = coverage(x, y);
            if (c > 0)
                blend(x, y, c);
        }
    }
    double coverage(double x, double y) const
    {
        const double cx = std::min(1.0, std::max(0.0, std::min(x - p0.x, p1.x - x) + 0.5));
        const double cy = std::min(1.0, std::max(0.0, std::min(y - p0.y, p1.y - y) + 0.5));
        return cx * cy;
    }
};

// Visits every sample of a w x h grid the shape covers, with its coverage.
template <class Shape, class Blend>
void rasterise(const Shape& s, int w, int h, Blend blend)
{
    double fy0, fy1;
    s.rows(fy0, fy1);
    if (!(fy0 <= fy1))  // also NaN
        return;
    // Clamped on both sides before the conversion: a shape far outside must not overflow an int.
    const int y0 = (int)std::ceil(std::min((double)h, std::max(0.0, fy0)));
    const int y1 = (int)std::floor(std::max(-1.0, std::min(h - 1.0, fy1)));
    for (int y = y0; y <= y1; ++y)
    {
        double lo, hi;
        if (!s.span(y, lo, hi) || !(lo <= hi))
            continue;
        const int x0 = (int)std::ceil(std::min((double)w, std::max(0.0, lo)));
        const int x1 = (int)std::floor(std::max(-1.0, std::min(w - 1.0, hi)));
        s.scan(y, x0, x1, blend);
    }
}

inline uint8_t mix(uint8_t p, uint8_t value, int alpha256)
{
    return (uint8_t)((p * (256 - alpha256) + value * alpha256 + 128) >> 8);
}

inline int alpha256(double coverage, double opacity)
{
    return (int)(coverage * opacity * 256 + 0.5);
}

}  // namespace

YuvCanvas::YuvCanvas(uint8_t* y, int y_stride, uint8_t* u, int u_stride, uint8_t* v, int v_stride, int width,
                     int height, bool bt709, bool full_range)
    : y_{y, y_stride, width, height}, u_{u, u_stride, (width + 1) / 2, (height + 1) / 2},
      v_{v, v_stride, (width + 1) / 2, (height + 1) / 2}, width_(width), height_(height), bt709_(bt709),
      full_range_(full_range)
{
}

YuvColor YuvCanvas::color(int r, int g, int b) const
{
    const double kr = bt709_ ? 0.2126 : 0.299, kb = bt709_ ? 0.0722 : 0.114;
    const double R = r / 255.0, G = g / 255.0, B = b / 255.0;
    const double Y = kr * R + (1 - kr - kb) * G + kb * B;
    const double Cb = (B - Y) / (2 * (1 - kb)), Cr = (R - Y) / (2 * (1 - kr));
    auto clamp8 = [](double x) { return (uint8_t)std::min(255.0, std::max(0.0, std::round(x))); };
    YuvColor c;
    if (full_range_)
    {
        c.y = clamp8(255 * Y);
        c.u = clamp8(128 + 255 * Cb);
        c.v = clamp8(128 + 255 * Cr);
    }
    else
    {
        c.y = clamp8(16 + 219 * Y);
        c.u = clamp8(128 + 224 * Cb);
        c.v = clamp8(128 + 224 * Cr);
    }
    return c;
}

template <class Shape>
void YuvCanvas::fill(const Shape& luma, const Shape& chroma, const YuvColor& color, double opacity)
{
    const double scale = 256 * opacity;  // coverage to an 8-bit alpha in one multiplication
    rasterise(luma, y_.width, y_.height, [&](int x, int y, double c) {
        uint8_t& p = y_.data[(size_t)y * y_.stride + x];
        p = mix(p, color.y, (int)(c * scale + 0.5));
    });
    rasterise(chroma, u_.width, u_.height, [&](int x, int y, double c) {
        const int a = (int)(c * scale + 0.5);
        uint8_t& pu = u_.data[(size_t)y * u_.stride + x];
        uint8_t& pv = v_.data[(size_t)y * v_.stride + x];
        pu = mix(pu, color.u, a);
        pv = mix(pv, color.v, a);
    });
}

void YuvCanvas::line(cv::Point2d a, cv::Point2d b, double width, const YuvColor& color, double opacity)
{
    const Capsule s(a, b, 0.5 * width);
    fill(s, s.chroma(), color, opacity);
}

void YuvCanvas::disc(cv::Point2d centre, double radius, const YuvColor& color, double opacity)
{
    const Round s(centre, radius, 0, true);
    fill(s, s.chroma(), color, opacity);
}

void YuvCanvas::ring(cv::Point2d centre, double radius, double width, const YuvColor& color, double opacity)
{
    const Round s(centre, radius, 0.5 * width, false);
    fill(s, s.chroma(), color, opacity);
}

void YuvCanvas::rectangle(cv::Point2d top_left, cv::Point2d bottom_right, const YuvColor& color, double opacity)
{
    const Box s(top_left, bottom_right);
    fill(s, s.chroma(), color, opacity);
}

void YuvCanvas::mask(const cv::Mat& coverage, cv::Point origin, const YuvColor& color, double opacity)
{
    CV_Assert(coverage.type() == CV_8UC1);
    // Luma: one mask value per sample.
    const int x0 = std::max(0, origin.x), y0 = std::max(0, origin.y);
    const int x1 = std::min(width_, origin.x + coverage.cols), y1 = std::min(height_, origin.y + coverage.rows);
    for (int y = y0; y < y1; ++y)
    {
        const uint8_t* m = coverage.ptr<uint8_t>(y - origin.y);
        uint8_t* p = y_.data + (size_t)y * y_.stride;
        for (int x = x0; x < x1; ++x)
            if (m[x - origin.x])
                p[x] = mix(p[x], color.y, alpha256(m[x - origin.x] / 255.0, opacity));
    }
    // Chroma: the mean of the (up to) four mask values a chroma sample spans.
    for (int cy = y0 / 2; cy <= (y1 - 1) / 2 && cy < u_.height; ++cy)
        for (int cx = x0 / 2; cx <= (x1 - 1) / 2 && cx < u_.width; ++cx)
        {
            int sum = 0;
            for (int dy = 0; dy < 2; ++dy)
                for (int dx = 0; dx < 2; ++dx)
                {
                    const int mx = 2 * cx + dx - origin.x, my = 2 * cy + dy - origin.y;
                    if (mx >= 0 && my >= 0 && mx < coverage.cols && my < coverage.rows)
                        sum += coverage.at<uint8_t>(my, mx);
                }
            if (!sum)
                continue;
            const int a = alpha256(sum / (4 * 255.0), opacity);
            uint8_t& pu = u_.data[(size_t)cy * u_.stride + cx];
            uint8_t& pv = v_.data[(size_t)cy * v_.stride + cx];
            pu = mix(pu, color.u, a);
            pv = mix(pv, color.v, a);
        }
}

}  // namespace sportpose_overlay
