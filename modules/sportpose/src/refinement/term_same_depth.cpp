// This file is part of sportpose, a module in the style of OpenCV contrib.
// Each joint marked at its parent's depth, held within a tolerance of it along the joint's line of sight.
#include "precomp.hpp"
#include "refinement/depth_gap.hpp"
#include "refinement/terms.hpp"

namespace cv {
namespace sportpose {
namespace detail {

namespace {

const double kSlack = 0.02;  // m along the line of sight per unit of residual, as a depth hint's

class SameDepthTerm CV_FINAL : public KeyframeTerm
{
public:
    SameDepthTerm(const KeyframeView& view, double tolerance) : view_(view), tolerance_(tolerance)
    {
        for (int f = 0; f < FEATURE_COUNT; ++f)
            if (view.marks.marked[f] && view.marks.isSameDepth(f) && depthHintParent(f) >= 0)
                features_.push_back(f);
    }

    int rows() const CV_OVERRIDE { return (int)features_.size(); }

    void evaluate(const KeyframeEvaluation& e, TermRows& out) const CV_OVERRIDE
    {
        for (size_t i = 0; i < features_.size(); ++i)
        {
            // A bone seen at its full length: where it is nearly across the line of sight a small error in its
            // length moves its far end most in depth, and this mark pins both that depth and the length.
            const int f = features_[i], parent = depthHintParent(f);
            const double gap = depthGap(view_, e, f, parent);
            const double v = std::abs(gap) - tolerance_;
            out.r[i] = hinge(v) / kSlack;
            if (e.derivatives && v > 0)
                depthGapRow(view_, e, f, parent, (gap > 0 ? 1.0 : -1.0) / kSlack, (int)i, out);
        }
    }

private:
    const KeyframeView& view_;
    double tolerance_;
    std::vector<int> features_;
};

}  // namespace

std::unique_ptr<KeyframeTerm> makeSameDepthTerm(const KeyframeView& view, double tolerance)
{
    return std::unique_ptr<KeyframeTerm>(new SameDepthTerm(view, tolerance));
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
