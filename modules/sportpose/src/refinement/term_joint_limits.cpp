// This file is part of sportpose, a module in the style of OpenCV contrib.
// The joint limits as stiff one-sided penalties on each posed joint's swing-twist coordinates.
#include "precomp.hpp"
#include "refinement/terms.hpp"

namespace cv {
namespace sportpose {
namespace detail {

namespace {

const double kLimitSlack = 0.01;  // rad (twist, hinge) or relative (swing cone) per unit of residual

class JointLimitTerm CV_FINAL : public KeyframeTerm
{
public:
    JointLimitTerm(const PoseLayout& layout, const JointLimits& limits) : layout_(layout), limits_(limits) {}

    // A ball joint: its swing cone and its twist interval; a hinge: its angle interval.
    int rows() const CV_OVERRIDE
    {
        int n = 0;
        for (const PoseLayout::Block& b : layout_.blocks())
            n += b.type == JointLimit::BALL ? 2 : 1;
        return n;
    }

    void evaluate(const KeyframeEvaluation& e, TermRows& out) const CV_OVERRIDE
    {
        int row = 0;
        // The interval [lo, hi] of coordinate x (at parameter column `col`) as one row.
        auto interval = [&](double x, const Vec2d& range, int col) {
            out.r[row] = (hinge(x - range[1]) + hinge(range[0] - x)) / kLimitSlack;
            if (e.derivatives)
                out.J(row, col) = x > range[1] ? 1 / kLimitSlack : x < range[0] ? -1 / kLimitSlack : 0.0;
            ++row;
        };
        for (const PoseLayout::Block& b : layout_.blocks())
        {
            const JointLimit& l = limits_.joints[b.joint];
            if (b.type == JointLimit::HINGE)
            {
                interval(e.x[b.offset], l.twist, b.offset);
                continue;
            }
            const double s1 = e.x[b.offset], s2 = e.x[b.offset + 1];
            const double a1 = std::max(s1 >= 0 ? l.swing1[1] : -l.swing1[0], 1e-3);
            const double a2 = std::max(s2 >= 0 ? l.swing2[1] : -l.swing2[0], 1e-3);
            const double radius = std::hypot(s1 / a1, s2 / a2);
            out.r[row] = hinge(radius - 1) / kLimitSlack;
            if (e.derivatives && radius > 1)
            {
                out.J(row, b.offset) = s1 / (a1 * a1 * radius * kLimitSlack);
                out.J(row, b.offset + 1) = s2 / (a2 * a2 * radius * kLimitSlack);
            }
            ++row;
            interval(e.x[b.offset + 2], l.twist, b.offset + 2);
        }
    }

private:
    const PoseLayout& layout_;
    const JointLimits& limits_;
};

}  // namespace

std::unique_ptr<KeyframeTerm> makeJointLimitTerm(const PoseLayout& layout, const JointLimits& limits)
{
    return std::unique_ptr<KeyframeTerm>(new JointLimitTerm(layout, limits));
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
