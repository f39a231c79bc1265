// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: the floor features' calibration as a cv::LMSolver problem (one view or several under a camera model).
#ifndef OPENCV_SPORTPOSE_FLOOR_FEATURE_VIEWS_CALLBACK_HPP
#define OPENCV_SPORTPOSE_FLOOR_FEATURE_VIEWS_CALLBACK_HPP

#include "precomp.hpp"
#include "floor_extrinsics.hpp"
#include "floor_feature_homography.hpp"

#include "opencv2/sportpose/floor_features.hpp"

#include <Eigen/Dense>

namespace cv {
namespace sportpose {
namespace detail {

// The camera of a view as the LM moves it: focal (pixels), rotation camera_R_world (Rodrigues) and centre (world).
struct ViewCamera
{
    double focal = 0;
    Vec3d rvec, centre;
};

inline PinholeCamera pinhole(const ViewCamera& v, const Point2d& pp)
{
    PinholeCamera c;
    c.fx = c.fy = v.focal;
    c.cx = pp.x;
    c.cy = pp.y;
    c.rvec = v.rvec;
    Matx33d R;
    Rodrigues(v.rvec, R);
    c.tvec = -(R * v.centre);
    return c;
}

inline ViewCamera viewCamera(const PinholeCamera& c)
{
    ViewCamera v;
    v.focal = c.fx;
    v.rvec = c.rvec;
    v.centre = c.position();
    return v;
}

// cameraFloorHomography(pinhole(v, pp), floor_y_sign) with the rotation built once and in closed form: two
// cv::Rodrigues calls through InputArray cost more than the residuals themselves.
inline void featureResiduals(const FloorFeatures& f, int floor_y_sign, const ViewCamera& v, const Point2d& pp,
                             std::vector<double>& out)
{
    const Eigen::Matrix3d R = rotationFromRvec(Eigen::Vector3d(v.rvec[0], v.rvec[1], v.rvec[2]));
    const Eigen::Vector3d t = -(R * Eigen::Vector3d(v.centre[0], v.centre[1], v.centre[2]));
    const Matx33d Rt(R(0, 0), floor_y_sign * R(0, 1), t(0), R(1, 0), floor_y_sign * R(1, 1), t(1), R(2, 0),
                     floor_y_sign * R(2, 1), t(2));
    const Matx33d K(v.focal, 0, pp.x, 0, v.focal, pp.y, 0, 0, 1);
    out.clear();
    homographyResiduals(f, K * Rt, out);
}

/* The joint problem. Parameters: [focal factors | centres (3 each) | rotations (3 each) | principal point (2)]; a
focal is focal_unit * factor and the principal point's offset from its prior's centre is in units of the prior's
standard deviation, so that every parameter is of order one. Which block a view uses depends on the model: one
centre for PTZ and STATIC, one rotation for STATIC, one focal unless per-view (none when fixed); the principal point,
when estimated, is one for all views (one lens), and two residuals after the views' hold it to its prior. Each
view's Jacobian block is taken by central differences over its camera numbers: the residuals of lines and circles
have no short closed-form derivative, and a view's block costs 14-18 evaluations of a few dozen residuals. */
class FeatureViewsCallback CV_FINAL : public LMSolver::Callback
{
public:
    /* pp_sigma_px: the principal point's prior standard deviation about `pp`, pixels (0: held at `pp`);
    noise_px: the marks' noise, which weighs the prior against them. */
    FeatureViewsCallback(const std::vector<FloorFeatures>& views, const std::vector<int>& signs, const Point2d& pp,
                         int model, int focal_mode, double focal_unit, double pp_sigma_px, double noise_px)
        : views_(views), signs_(signs), pp_(pp), model_(model), focal_mode_(focal_mode), focal_unit_(focal_unit),
          pp_sigma_px_(pp_sigma_px), noise_px_(noise_px)
    {
        const int n = (int)views.size();
        n_focals_ = focal_mode == kFixed ? 0 : (focal_mode == kShared ? 1 : n);
        n_centres_ = model == CAMERA_MODEL_FREE ? n : 1;
        n_rotations_ = model == CAMERA_MODEL_STATIC ? 1 : n;
        for (const FloorFeatures& v : views)
        {
            offsets_.push_back(n_residuals_);
            n_residuals_ += featureResidualCount(v);
        }
        if (estimatesPrincipalPoint())
            n_residuals_ += 2;
    }

    enum FocalMode
    {
        kFixed,
        kShared,
        kPerView
    };

    bool estimatesPrincipalPoint() const { return pp_sigma_px_ > 0; }
    int paramCount() const { return principalPointIndex() + (estimatesPrincipalPoint() ? 2 : 0); }
    int principalPointIndex() const { return n_focals_ + 3 * (n_centres_ + n_rotations_); }
    int residualCount() const { return n_residuals_; }
    int focalIndex(int v) const { return n_focals_ == 0 ? -1 : (n_focals_ == 1 ? 0 : v); }
    int centreIndex(int v) const { return n_focals_ + 3 * (n_centres_ == 1 ? 0 : v); }
    int rotationIndex(int v) const { return n_focals_ + 3 * n_centres_ + 3 * (n_rotations_ == 1 ? 0 : v); }
    int residualOffset(int v) const { return offsets_[v]; }

    /* The parameters view v alone moves, in this layout's order: its own focal, centre and rotation, where the
    model gives it one of its own. */
    std::vector<int> ownParameters(int v) const
    {
        const int n = (int)views_.size();
        std::vector<int> own;
        if (n > 1 && n_focals_ == n)
            own.push_back(focalIndex(v));
        for (int k = 0; n > 1 && n_centres_ == n && k < 3; ++k)
            own.push_back(centreIndex(v) + k);
        for (int k = 0; n > 1 && n_rotations_ == n && k < 3; ++k)
            own.push_back(rotationIndex(v) + k);
        return own;
    }

    //! View v's residuals at the parameters p (its rows of compute()).
    void viewResiduals(const double* p, int v, std::vector<double>& r) const
    {
        featureResiduals(views_[v], signs_[v], camera(p, v), principalPoint(p), r);
    }

    //! The central-difference step of parameter i at p, as compute() takes it.
    double differenceStep(const double* p, int i) const
    {
        if (i < n_focals_)
            return 1e-6 * p[i];  // 1e-6 of the focal
        if (i < n_focals_ + 3 * n_centres_)
        {
            const int c = n_focals_ + 3 * ((i - n_focals_) / 3);
            return 1e-6 * std::max(1.0, std::sqrt(p[c] * p[c] + p[c + 1] * p[c + 1] + p[c + 2] * p[c + 2]));
        }
        if (i < principalPointIndex())
            return 1e-7;
        return 1e-3 / pp_sigma_px_;  // 1e-3 pixels
    }

    int viewCount() const { return (int)views_.size(); }
    double noisePx() const { return noise_px_; }

    Point2d principalPoint(const double* p) const
    {
        if (!estimatesPrincipalPoint())
            return pp_;
        const int i = principalPointIndex();
        return pp_ + pp_sigma_px_ * Point2d(p[i], p[i + 1]);
    }

    void storePrincipalPoint(const Point2d& pp, double* p) const
    {
        if (!estimatesPrincipalPoint())
            return;
        const int i = principalPointIndex();
        p[i] = (pp.x - pp_.x) / pp_sigma_px_;
        p[i + 1] = (pp.y - pp_.y) / pp_sigma_px_;
    }

    ViewCamera camera(const double* p, int v) const
    {
        ViewCamera c;
        const int fi = focalIndex(v);
        c.focal = fi >= 0 ? p[fi] * focal_unit_ : focal_unit_;
        const int ci = centreIndex(v), ri = rotationIndex(v);
        c.centre = Vec3d(p[ci], p[ci + 1], p[ci + 2]);
        c.rvec = Vec3d(p[ri], p[ri + 1], p[ri + 2]);
        return c;
    }

    void store(const ViewCamera& c, int v, double* p) const
    {
        const int fi = focalIndex(v);
        if (fi >= 0)
            p[fi] = c.focal / focal_unit_;
        const int ci = centreIndex(v), ri = rotationIndex(v);
        for (int k = 0; k < 3; ++k)
        {
            p[ci + k] = c.centre[k];
            p[ri + k] = c.rvec[k];
        }
    }

    bool compute(InputArray param_in, OutputArray err_out, OutputArray J_out) const CV_OVERRIDE
    {
        const Mat param = param_in.getMat();
        CV_Assert(param.type() == CV_64F && (int)param.total() == paramCount());
        const double* p = param.ptr<double>();
        err_out.create(n_residuals_, 1, CV_64F);
        Mat err = err_out.getMat();
        Mat J;
        if (J_out.needed())
        {
            J_out.create(n_residuals_, paramCount(), CV_64F);
            J = J_out.getMat();
            J.setTo(0);
        }
        std::vector<double> r, r_plus, r_minus;
        const Point2d pp = principalPoint(p);
        if (estimatesPrincipalPoint())
        {
            // The prior, in the marks' units: an offset of one standard deviation costs as much as a mark one
            // noise off.
            const int row = n_residuals_ - 2, column = principalPointIndex();
            for (int k = 0; k < 2; ++k)
            {
                err.at<double>(row + k) = noise_px_ * p[column + k];
                if (!J.empty())
                    J.at<double>(row + k, column + k) = noise_px_;
            }
        }
        for (int v = 0; v < (int)views_.size(); ++v)
        {
            const ViewCamera c = camera(p, v);
            featureResiduals(views_[v], signs_[v], c, pp, r);
            const int row0 = offsets_[v];
            for (size_t i = 0; i < r.size(); ++i)
                err.at<double>(row0 + (int)i) = r[i];
            if (J.empty())
                continue;
            // Local numbers: 0 focal (pixels), 1-3 centre, 4-6 rvec; their global columns and d(global)/d(local).
            const int fi = focalIndex(v), ci = centreIndex(v), ri = rotationIndex(v);
            for (int k = 0; k < 7; ++k)
            {
                if (k == 0 && fi < 0)
                    continue;
                ViewCamera plus = c, minus = c;
                double h;
                int column;
                double scale = 1;
                if (k == 0)
                {
                    h = 1e-6 * c.focal;
                    plus.focal += h;
                    minus.focal -= h;
                    column = fi;
                    scale = focal_unit_;  // d focal / d factor
                }
                else if (k <= 3)
                {
                    h = 1e-6 * std::max(1.0, norm(c.centre));
                    plus.centre[k - 1] += h;
                    minus.centre[k - 1] -= h;
                    column = ci + k - 1;
                }
                else
                {
                    h = 1e-7;
                    plus.rvec[k - 4] += h;
                    minus.rvec[k - 4] -= h;
                    column = ri + k - 4;
                }
                featureResiduals(views_[v], signs_[v], plus, pp, r_plus);
                featureResiduals(views_[v], signs_[v], minus, pp, r_minus);
                for (size_t i = 0; i < r.size(); ++i)
                    J.at<double>(row0 + (int)i, column) += scale * (r_plus[i] - r_minus[i]) / (2 * h);
            }
            if (!estimatesPrincipalPoint())
                continue;
            for (int k = 0; k < 2; ++k)
            {
                const double h = 1e-3;  // pixels
                const Point2d step(k == 0 ? h : 0.0, k == 1 ? h : 0.0);
                featureResiduals(views_[v], signs_[v], c, pp + step, r_plus);
                featureResiduals(views_[v], signs_[v], c, pp - step, r_minus);
                for (size_t i = 0; i < r.size(); ++i)
                    J.at<double>(row0 + (int)i, principalPointIndex() + k) +=
                        pp_sigma_px_ * (r_plus[i] - r_minus[i]) / (2 * h);
            }
        }
        return true;
    }

private:
    const std::vector<FloorFeatures>& views_;
    std::vector<int> signs_;
    Point2d pp_;
    int model_;
    int focal_mode_;
    double focal_unit_;
    double pp_sigma_px_, noise_px_;
    int n_focals_ = 0, n_centres_ = 0, n_rotations_ = 0, n_residuals_ = 0;
    std::vector<int> offsets_;
};

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
