// This file is part of sportpose, a module in the style of OpenCV contrib.
// Each marked floor contact: the joint at most a band above its contact height.
#include "precomp.hpp"
#include "fit/contact_stance.hpp"
#include "refinement/terms.hpp"

namespace cv {
namespace sportpose {
namespace detail {

namespace {

const double kContactBand = 0.03;   // m above the contact height that costs nothing: a foot rolls on the floor
const double kContactSlack = 0.01;  // m per unit of residual beyond it

class ContactTerm CV_FINAL : public KeyframeTerm
{
public:
    explicit ContactTerm(const KeyframeView& view)
    {
        for (int f = 0; f < FEATURE_COUNT; ++f)
            if (view.marks.marked[f] && view.marks.contacts[f])
                features_.push_back(f);
    }

    int rows() const CV_OVERRIDE { return (int)features_.size(); }

    void evaluate(const KeyframeEvaluation& e, TermRows& out) const CV_OVERRIDE
    {
        for (size_t i = 0; i < features_.size(); ++i)
        {
            const int f = features_[i];
            const bool ankle = f == FEATURE_L_ANKLE || f == FEATURE_R_ANKLE;
            const double v = e.features[f].position.z() - contactHeight(f, e.body) - kContactBand;
            out.r[i] = hinge(v) / kContactSlack;
            if (e.derivatives && v > 0)
            {
                out.J.row(i) = e.features[f].J.row(2) / kContactSlack;
                if (out.Jb.cols() > 0)
                {
                    out.Jb.row(i) = e.features[f].Jb.row(2) / kContactSlack;
                    if (ankle)  // the ankle's contact height is the body's ankle height
                        out.Jb.row(i) -= e.body_jacobian->ankle_height / kContactSlack;
                }
            }
        }
    }

private:
    std::vector<int> features_;
};

}  // namespace

std::unique_ptr<KeyframeTerm> makeContactTerm(const KeyframeView& view)
{
    return std::unique_ptr<KeyframeTerm>(new ContactTerm(view));
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
