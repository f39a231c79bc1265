// This file is part of sportpose, a module in the style of OpenCV contrib.
// Each depth hint as a one-sided bound along the joint's line of sight.
#include "precomp.hpp"
#include "refinement/depth_gap.hpp"
#include "refinement/terms.hpp"

namespace cv {
namespace sportpose {
namespace detail {

namespace {

// How far (m along the line of sight) a hint may be overstepped for one unit of residual.
const double kHintSlack = 0.02;

class DepthHintTerm CV_FINAL : public KeyframeTerm
{
public:
    DepthHintTerm(const KeyframeView& view, double margin) : view_(view), margin_(margin)
    {
        for (int f = 0; f < FEATURE_COUNT; ++f)
            if (view.marks.marked[f] && view.marks.depth_hints[f] != 0 && depthHintParent(f) >= 0)
                features_.push_back(f);
    }

    int rows() const CV_OVERRIDE { return (int)features_.size(); }

    void evaluate(const KeyframeEvaluation& e, TermRows& out) const CV_OVERRIDE
    {
        for (size_t i = 0; i < features_.size(); ++i)
        {
            const int f = features_[i], parent = depthHintParent(f);
            // +1: nearer than the parent (the solver's meaning of a hint, doc/multibody_fit.md), by the margin:
            // without one, a joint level with its parent (a bone too short to reach any depth) satisfies every hint
            // and the body fit keeps the bones short.
            const double sign = view_.marks.depth_hints[f] > 0 ? 1.0 : -1.0;
            const double v = sign * depthGap(view_, e, f, parent) + margin_;
            out.r[i] = hinge(v) / kHintSlack;
            if (e.derivatives && v > 0)
                depthGapRow(view_, e, f, parent, sign / kHintSlack, (int)i, out);
        }
    }

private:
    const KeyframeView& view_;
    double margin_;
    std::vector<int> features_;
};

}  // namespace

std::unique_ptr<KeyframeTerm> makeDepthHintTerm(const KeyframeView& view, double margin)
{
    return std::unique_ptr<KeyframeTerm>(new DepthHintTerm(view, margin));
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
