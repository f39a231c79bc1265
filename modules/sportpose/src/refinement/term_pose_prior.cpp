// This file is part of sportpose, a module in the style of OpenCV contrib.
// The learned prior on the limbs' poses, on each limb the user left a side of open.
#include "precomp.hpp"
#include "fit/player_marks.hpp"
#include "pose_prior_gradient.hpp"
#include "refinement/terms.hpp"

namespace cv {
namespace sportpose {
namespace detail {

namespace {

const int kEnds[4] = {FEATURE_L_WRIST, FEATURE_R_WRIST, FEATURE_L_ANKLE, FEATURE_R_ANKLE};
const int kMids[4] = {FEATURE_L_ELBOW, FEATURE_R_ELBOW, FEATURE_L_KNEE, FEATURE_R_KNEE};
const int kRoots[4] = {FEATURE_L_SHOULDER, FEATURE_R_SHOULDER, FEATURE_L_HIP, FEATURE_R_HIP};

class PosePriorTerm CV_FINAL : public KeyframeTerm
{
public:
    PosePriorTerm(const PosePrior& prior, double weight, const ScenePlayerKeyframe& told)
        : prior_(prior), weight_(weight)
    {
        // Only a limb with a joint the user left open (no depth hint, no same-depth mark): where every side is told,
        // the term would only bend the limb off the marks. A hint the pose prior guessed leaves its joint open.
        for (int l = 0; l < 4; ++l)
            open_[l] = sideLeftOpen(told, kMids[l]) || sideLeftOpen(told, kEnds[l]);
    }

    int rows() const CV_OVERRIDE { return 4; }

    void evaluate(const KeyframeEvaluation& e, TermRows& out) const CV_OVERRIDE
    {
        // The limbs' segments as they point now, hung from the held trunk: against the trunk being solved, a limb
        // would be made likelier as well by turning the trunk under it and the limb back, which the marks do not see.
        std::vector<Vec3d> judged(FEATURE_COUNT);
        const bool held = e.held_trunk && !e.held_trunk->empty();
        for (int f = 0; f < FEATURE_COUNT; ++f)
            judged[f] = held ? (*e.held_trunk)[f] : fromVec(e.features[f].position);
        if (held)
            for (int l = 0; l < 4; ++l)
            {
                const Vec3& root = e.features[kRoots[l]].position;
                const Vec3& mid = e.features[kMids[l]].position;
                judged[kMids[l]] = judged[kRoots[l]] + fromVec(mid - root);
                judged[kEnds[l]] = judged[kMids[l]] + fromVec(e.features[kEnds[l]].position - mid);
            }
        for (int l = 0; l < 4; ++l)
        {
            if (!open_[l])
            {
                out.r[l] = 0;
                continue;
            }
            // sqrt(2 w (cost + 1)): the constant keeps the derivative bounded where the cost reaches 0.
            Vec3d d_upper, d_lower;
            const double cost = e.derivatives ? limbCostGradient(prior_, kEnds[l], judged, d_upper, d_lower)
                                              : prior_.limbCost(kEnds[l], judged);
            out.r[l] = std::sqrt(2 * weight_ * (cost + 1));
            if (!e.derivatives)
                continue;
            const double scale = weight_ / out.r[l];
            const Eigen::RowVector3d du = scale * toVec(d_upper).transpose(), dl = scale * toVec(d_lower).transpose();
            const KeyframePoint &root = e.features[kRoots[l]], &mid = e.features[kMids[l]], &end = e.features[kEnds[l]];
            out.J.row(l).noalias() = du * (mid.J - root.J) + dl * (end.J - mid.J);
            if (out.Jb.cols() > 0)
                out.Jb.row(l).noalias() = du * (mid.Jb - root.Jb) + dl * (end.Jb - mid.Jb);
        }
    }

private:
    const PosePrior& prior_;
    double weight_;
    bool open_[4] = {false, false, false, false};
};

}  // namespace

std::unique_ptr<KeyframeTerm> makePosePriorTerm(const PosePrior& prior, double weight, const ScenePlayerKeyframe& told)
{
    CV_Assert(weight > 0);
    return std::unique_ptr<KeyframeTerm>(new PosePriorTerm(prior, weight, told));
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
