// This file is part of sportpose, a module in the style of OpenCV contrib.
// Weak priors on the posed coordinates: towards the start, and each hip's and shoulder's twist about neutral.
#include "precomp.hpp"
#include "refinement/terms.hpp"

namespace cv {
namespace sportpose {
namespace detail {

namespace {

// Spreads towards the start, radians: the spine's split between its joints and the twist of a straight limb are not
// seen, and exact marks keep an exact start.
const double kSpinePriorSigma = 0.2;  // lumbar, thoracic and clavicles
const double kNeckPriorSigma = 0.2;   // neck and head
const double kLimbPriorSigma = 0.8;   // shoulders, elbows, hips and knees

class RotationPriorTerm CV_FINAL : public KeyframeTerm
{
public:
    RotationPriorTerm(const PoseLayout& layout, const Eigen::VectorXd& start, double hip_twist_sigma,
                      double shoulder_twist_sigma, bool towards_start)
        : centre_(start), inverse_sigma_(Eigen::VectorXd::Zero(layout.count())),
          towards_neutral_(layout.count(), 0)
    {
        for (const PoseLayout::Block& b : layout.blocks())
        {
            const int j = b.joint;
            const bool spine = j == JOINT_LUMBAR || j == JOINT_THORACIC || j == JOINT_L_CLAVICLE || j == JOINT_R_CLAVICLE;
            const bool neck = j == JOINT_NECK || j == JOINT_HEAD;
            const double sigma = spine ? kSpinePriorSigma : neck ? kNeckPriorSigma : kLimbPriorSigma;
            // A hip's or shoulder's twist (internal/external rotation) about neutral rather than the start.
            const bool hip = j == JOINT_L_HIP || j == JOINT_R_HIP;
            const bool shoulder = j == JOINT_L_SHOULDER || j == JOINT_R_SHOULDER;
            const double twist_sigma = hip ? hip_twist_sigma : shoulder ? shoulder_twist_sigma : 0.0;
            for (int k = 0; k < b.size; ++k)
            {
                const int c = b.offset + k;
                const bool neutral = b.type == JointLimit::BALL && k == 2 && twist_sigma > 0;
                if (!neutral && !towards_start)
                    continue;
                columns_.push_back(c);
                towards_neutral_[c] = neutral;
                inverse_sigma_[c] = neutral ? 1 / twist_sigma : 1 / sigma;
            }
        }
    }

    int rows() const CV_OVERRIDE { return (int)columns_.size(); }

    void evaluate(const KeyframeEvaluation& e, TermRows& out) const CV_OVERRIDE
    {
        for (size_t i = 0; i < columns_.size(); ++i)
        {
            const int c = columns_[i];
            const double centre = towards_neutral_[c] ? 0.0 : centre_[c];
            out.r[i] = (e.x[c] - centre) * inverse_sigma_[c];
            if (e.derivatives)
                out.J(i, c) = inverse_sigma_[c];
        }
    }

private:
    Eigen::VectorXd centre_, inverse_sigma_;
    std::vector<int> columns_;
    std::vector<uchar> towards_neutral_;
};

}  // namespace

std::unique_ptr<KeyframeTerm> makeRotationPriorTerm(const PoseLayout& layout, const Eigen::VectorXd& start,
                                                    double hip_twist_sigma, double shoulder_twist_sigma,
                                                    bool towards_start)
{
    return std::unique_ptr<KeyframeTerm>(
        new RotationPriorTerm(layout, start, hip_twist_sigma, shoulder_twist_sigma, towards_start));
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
