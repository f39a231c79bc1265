// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "precomp.hpp"

#include <opencv2/imgproc.hpp>

#include "limb_turn_search.hpp"

namespace cv {
namespace sportpose {
namespace detail {

namespace {

bool sample(const LimbSearchFrame& frame, float x, float y, float& v)
{
    const Mat& img = frame.grey;
    x -= frame.origin.x;
    y -= frame.origin.y;
    if (!(x >= 0 && y >= 0 && x < img.cols - 1 && y < img.rows - 1))
        return false;
    const int x0 = (int)x, y0 = (int)y;
    const float fx = x - x0, fy = y - y0;
    const float* r0 = img.ptr<float>(y0) + x0;
    const float* r1 = img.ptr<float>(y0 + 1) + x0;
    v = (1 - fy) * ((1 - fx) * r0[0] + fx * r0[1]) + fy * ((1 - fx) * r1[0] + fx * r1[1]);
    return true;
}

// Grey differences beyond this are another surface (a limb in front, the background), grey levels; sensor noise
// and the interpolation of a smoothed frame stay well below it.
constexpr float kTruncation = 15;

}  // namespace

LimbSearchFrame limbSearchFrame(const Mat& frame, const Rect& region)
{
    CV_Assert(frame.type() == CV_8UC1);
    LimbSearchFrame out;
    const Rect whole(Point(0, 0), frame.size());
    const Rect inner = region & whole;
    out.origin = inner.tl();
    if (inner.empty())
        return out;
    // The smoothing reads 3 pixels beyond the region (the kernel of sigma 1): read them from the frame.
    const Rect padded = Rect(inner.tl() - Point(4, 4), inner.size() + Size(8, 8)) & whole;
    Mat smooth;
    frame(padded).convertTo(smooth, CV_32F);
    GaussianBlur(smooth, smooth, Size(), 1.0);
    out.grey = smooth(inner - padded.tl()).clone();
    return out;
}

LimbStrip limbStrip(const LimbSearchFrame& frame, Point2f a, Point2f b, double half_width)
{
    LimbStrip s;
    const Point2f d = b - a;
    s.length = norm(d);
    if (s.length < 8)
        return s;
    s.direction = std::atan2(d.y, d.x);
    const Point2f u = d * (float)(1 / s.length), v(-u.y, u.x);
    const int half = std::max(1, (int)std::lround(half_width * s.length));
    for (double t = 0.15 * s.length; t <= 0.85 * s.length; t += 1)
        for (int o = -half; o <= half; ++o)
        {
            const Point2f q = a + u * (float)t + v * (float)o;
            float g;
            if (sample(frame, q.x, q.y, g))
            {
                s.at.emplace_back((float)(t / s.length), (float)o);
                s.grey.push_back(g);
            }
        }
    return s;
}

LimbTurn searchLimbTurn(const std::vector<const LimbStrip*>& templates, const LimbSearchFrame& next, Point2f pivot,
                        double predicted_direction, double length)
{
    LimbTurn out;
    const float tau2 = kTruncation * kTruncation;
    auto cost = [&](double direction, double len) {
        const Point2f u((float)std::cos(direction), (float)std::sin(direction)), v(-u.y, u.x);
        double total = 0;
        int used = 0;
        for (const LimbStrip* s : templates)
        {
            if (!s->valid())
                continue;
            double sum = 0;
            int n = 0;
            for (size_t i = 0; i < s->at.size(); ++i)
            {
                const Point2f q = pivot + u * (float)(s->at[i].x * len) + v * s->at[i].y;
                float g;
                if (!sample(next, q.x, q.y, g))
                    continue;
                const float e = g - s->grey[i];
                sum += std::min(e * e, tau2);
                ++n;
            }
            if (n * 2 < (int)s->at.size())
                return 1e30;  // the segment left the image
            total += sum / n;
            ++used;
        }
        return used ? total / used : 1e30;
    };
    // A coarse search in turns that move the far joint by about two pixels (at most four degrees), then a finer one
    // in quarters of that about the best, then the length there.
    const double step = std::min(4.0 * CV_PI / 180, 2.0 / std::max(length, 1.0));
    const double range = 35 * CV_PI / 180;
    double best_direction = predicted_direction, best_length = length, best = 1e30;
    std::vector<double> costs;
    for (double d = predicted_direction - range; d <= predicted_direction + range + 1e-12; d += step)
    {
        const double c = cost(d, length);
        costs.push_back(c);
        if (c < best)
            best = c, best_direction = d;
    }
    const double coarse_direction = best_direction;
    for (int k = -4; k <= 4; ++k)
    {
        const double d = coarse_direction + k * step / 4;
        const double c = k ? cost(d, length) : best;
        if (c < best)
            best = c, best_direction = d;
    }
    for (int k = -2; k <= 2; ++k)  // the length in steps of 1 %
    {
        const double len = length * (1 + 0.01 * k);
        const double c = k ? cost(best_direction, len) : best;
        if (c < best)
            best = c, best_length = len;
    }
    out.direction = best_direction;
    out.cost = best;
    std::nth_element(costs.begin(), costs.begin() + costs.size() / 2, costs.end());
    out.typical = costs[costs.size() / 2];
    out.child = pivot + Point2f((float)std::cos(best_direction), (float)std::sin(best_direction)) * (float)best_length;
    return out;
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
