// This file is part of sportpose, a module in the style of OpenCV contrib.
// The reprojection of every marked key-point, in units of the point noise, under a Huber loss per point.
#include "precomp.hpp"
#include "refinement/terms.hpp"

namespace cv {
namespace sportpose {
namespace detail {

namespace {

// The residual of a mark whose joint is behind the camera: large, and flat (no direction to follow).
const double kBehindCamera = 1e3;

class ReprojectionTerm CV_FINAL : public KeyframeTerm
{
public:
    ReprojectionTerm(const KeyframeView& view, double sigma_px, double huber)
        : view_(view), inv_sigma_(1.0 / sigma_px), huber_(huber)
    {
        for (int f = 0; f < FEATURE_COUNT; ++f)
            if (view.marks.marked[f])
                features_.push_back(f);
    }

    int rows() const CV_OVERRIDE { return 2 * (int)features_.size(); }

    void evaluate(const KeyframeEvaluation& e, TermRows& out) const CV_OVERRIDE
    {
        const PinholeCamera& c = view_.camera;
        int row = 0;
        for (int f : features_)
        {
            const KeyframePoint& p = e.features[f];
            const Vec3 q = view_.camera_R_world * p.position + view_.camera_t;
            const Point2d& mark = view_.marks.keypoints[f];
            if (!(q.z() > 1e-3))
            {
                out.r[row] = out.r[row + 1] = kBehindCamera;
                row += 2;
                continue;
            }
            const double iz = 1.0 / q.z();
            out.r[row] = (c.fx * q.x() * iz + c.cx - mark.x) * inv_sigma_;
            out.r[row + 1] = (c.fy * q.y() * iz + c.cy - mark.y) * inv_sigma_;
            if (e.derivatives)
            {
                // d(u, v) / d(world point): the projection's derivative in the camera frame, turned into the world.
                Eigen::Matrix<double, 2, 3> d;
                d << c.fx * iz, 0, -c.fx * q.x() * iz * iz, 0, c.fy * iz, -c.fy * q.y() * iz * iz;
                const Eigen::Matrix<double, 2, 3> dw = inv_sigma_ * d * view_.camera_R_world;
                out.J.middleRows<2>(row).noalias() = dw * p.J;
                if (out.Jb.cols() > 0)
                    out.Jb.middleRows<2>(row).noalias() = dw * p.Jb;
            }
            robustify(out, row, e.derivatives);
            row += 2;
        }
    }

private:
    // The point's two rows r (squared length s) become phi(s) r with phi^2 s = rho(s), Huber's loss of threshold
    // h: rho(s) = s up to h^2, 2 h sqrt(s) - h^2 beyond. Their derivative is (phi I + 2 phi' r r^T) times the plain
    // rows', so that Gauss-Newton sees the loss it is minimising.
    void robustify(TermRows& out, int row, bool derivatives) const
    {
        Eigen::Map<Eigen::Vector2d> r(out.r + row);
        const double s = r.squaredNorm();
        if (!(huber_ > 0) || s <= huber_ * huber_)
            return;
        const double root = std::sqrt(s);
        const double phi = std::sqrt((2 * huber_ * root - huber_ * huber_) / s);
        const double dphi = (huber_ * huber_ / (s * s) - huber_ / (s * root)) / (2 * phi);
        if (derivatives)
        {
            const Eigen::Matrix2d M = phi * Eigen::Matrix2d::Identity() + 2 * dphi * r * r.transpose();
            out.J.middleRows<2>(row) = M * out.J.middleRows<2>(row);
            if (out.Jb.cols() > 0)
                out.Jb.middleRows<2>(row) = M * out.Jb.middleRows<2>(row);
        }
        r *= phi;
    }

    const KeyframeView& view_;
    double inv_sigma_;
    double huber_;
    std::vector<int> features_;
};

}  // namespace

std::unique_ptr<KeyframeTerm> makeReprojectionTerm(const KeyframeView& view, double sigma_px, double huber)
{
    CV_Assert(sigma_px > 0 && huber >= 0);
    return std::unique_ptr<KeyframeTerm>(new ReprojectionTerm(view, sigma_px, huber));
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
