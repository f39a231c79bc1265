// This file is part of sportpose, a module in the style of OpenCV contrib.
// Each depth hint as a one-sided bound along the joint's line of sight.
#include "precomp.hpp"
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
            const Vec3& ray = view_.rays[f];
            // +1: nearer than the parent (the solver's meaning of a hint, doc/multibody_fit.md), by the margin:
            // without one, a joint level with its parent (a bone too short to reach any depth) satisfies every hint
            // and the body fit keeps the bones short.
            const double sign = view_.marks.depth_hints[f] > 0 ? 1.0 : -1.0;
            const double wrong_side = sign * ray.dot(e.features[f].position - e.features[parent].position);
            const double v = wrong_side + margin_;
            out.r[i] = hinge(v) / kHintSlack;
            if (e.derivatives && v > 0)
            {
                const Eigen::RowVector3d d = (sign / kHintSlack) * ray.transpose();
                out.J.row(i).noalias() = d * (e.features[f].J - e.features[parent].J);
                if (out.Jb.cols() > 0)
                    out.Jb.row(i).noalias() = d * (e.features[f].Jb - e.features[parent].Jb);
            }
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
