// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "precomp.hpp"
#include "fit/body_fit.hpp"
#include "fit/keyframe_parallel.hpp"
#include "refinement/body_parameters.hpp"

namespace cv {
namespace sportpose {
namespace detail {

namespace {

// Residuals of the body fit: reprojection of every marked key-point of every solvable key-frame (in units of
// the point noise), the segments' proportions (log ratio to their share of the stature) and the stature.
// Parameters: the log-lengths of the segments the posing features see, then the log-stature; the hand and foot
// segments, which no feature sees, follow the stature by their share.
class BodyFitCallback CV_FINAL : public LMSolver::Callback
{
public:
    BodyFitCallback(const FitContext& ctx, const ScenePlayer& player, const std::vector<int>& keyframes,
                    const std::vector<PinholeCamera>& all_cameras, const std::vector<PinholeCamera>& cameras,
                    const std::vector<KeyframeChoices>& choices, const std::vector<BodyPose>& poses)
        : ctx_(ctx), player_(player), keyframes_(keyframes), all_cameras_(all_cameras), cameras_(cameras),
          choices_(choices), poses_(poses)
    {
        const StaturePrior prior = ctx.staturePrior(player);
        log_stature_prior_ = std::log(prior.stature);
        stature_sigma_ = prior.sigma;
        proportion_sigmas_ =
            shape_.proportionSigmas(ctx.tuning.proportion_sigma, prior.trunk_sigma, ctx.tuning.width_sigma);
        n_residuals_ = (int)shape_.free.size() + 2;
        for (int k : keyframes_)
            n_residuals_ += 2 * player_.keyframes[k].markedCount();
    }

    int parameterCount() const { return shape_.count(); }

    //! The LM start of a body.
    Mat parametersOf(const BodyDimensions& body) const
    {
        Mat param(parameterCount(), 1, CV_64F);
        shape_.fromBody(body, param.ptr<double>());
        return param;
    }

    BodyDimensions bodyOf(const Mat& param) const
    {
        return shape_.toBody(param.ptr<double>());
    }

    bool residuals(const Mat& param, double* r) const
    {
        BodyDimensions body;
        try
        {
            body = bodyOf(param);
        }
        catch (const cv::Exception&)
        {
            return false;
        }
        int row = 0;
        const std::vector<double> stand = ctx_.standDistances(player_, all_cameras_, body);
        // The key-frames solved on OpenCV's threads, their rows written in order.
        std::vector<PlayerKeyframeFit> fits(keyframes_.size());
        forEachKeyframe(keyframes_.size(), [&](size_t i) {
            fits[i] = solveKeyframe(ctx_, player_.keyframes[keyframes_[i]], cameras_[i], body, poses_[i], &choices_[i],
                                    nullptr, nullptr, stand[keyframes_[i]]);
        });
        for (size_t i = 0; i < keyframes_.size(); ++i)
        {
            const ScenePlayerKeyframe& kf = player_.keyframes[keyframes_[i]];
            const PlayerKeyframeFit& fit = fits[i];
            if (!fit.ok)
                return false;
            for (int f = 0; f < FEATURE_COUNT; ++f)
            {
                if (!kf.marked[f])
                    continue;
                const Point2d d = cameras_[i].project(fit.features[f]) - kf.keypoints[f];
                r[row++] = d.x / ctx_.params.point_sigma_px;
                r[row++] = d.y / ctx_.params.point_sigma_px;
            }
        }
        const double log_stature = param.at<double>(shape_.count() - 1);
        for (size_t i = 0; i < shape_.free.size(); ++i)
            r[row++] = shape_.proportion(param.ptr<double>(), (int)i) / proportion_sigmas_[i];
        // The stature parameter is the body's own stature, and near the given (or typical) one.
        r[row++] = (std::log(body.stature()) - log_stature) / 0.005;
        r[row++] = (log_stature - log_stature_prior_) / stature_sigma_;
        return true;
    }

    bool compute(InputArray param_in, OutputArray err_out, OutputArray J_out) const CV_OVERRIDE
    {
        const Mat param = param_in.getMat().clone();
        err_out.create(n_residuals_, 1, CV_64F);
        Mat err = err_out.getMat();
        if (!residuals(param, err.ptr<double>()))
            return false;
        if (!J_out.needed())
            return true;
        // The key-frame fits (PnP refinement, IK) have no closed-form derivatives: forward differences in the
        // log-lengths, with the root choices fixed so that the residual is smooth.
        J_out.create(n_residuals_, param.rows, CV_64F);
        Mat J = J_out.getMat();
        std::vector<double> shifted(n_residuals_);
        const double h = 1e-5;
        for (int j = 0; j < param.rows; ++j)
        {
            Mat p = param.clone();
            p.at<double>(j) += h;
            if (!residuals(p, shifted.data()))
                return false;
            for (int i = 0; i < n_residuals_; ++i)
                J.at<double>(i, j) = (shifted[i] - err.at<double>(i)) / h;
        }
        return true;
    }

private:
    const FitContext& ctx_;
    const ScenePlayer& player_;
    const std::vector<int>& keyframes_;
    const std::vector<PinholeCamera>& all_cameras_;  // of every key-frame of the player
    const std::vector<PinholeCamera>& cameras_;      // of the solvable ones (keyframes_)
    const std::vector<KeyframeChoices>& choices_;
    const std::vector<BodyPose>& poses_;
    BodyParameters shape_;
    double log_stature_prior_ = 0, stature_sigma_ = 1;
    std::vector<double> proportion_sigmas_;  // of each free segment
    int n_residuals_ = 0;
};

}  // namespace

BodyDimensions fitBodyAroundSequence(const FitContext& ctx, const ScenePlayer& player,
                                     const std::vector<PinholeCamera>& cameras,
                                     const std::vector<PlayerKeyframeFit>& fits,
                                     const std::vector<KeyframeChoices>& choices, const BodyDimensions& body,
                                     int iterations)
{
    std::vector<int> solvable;
    std::vector<PinholeCamera> lm_cameras;
    std::vector<KeyframeChoices> lm_choices;
    std::vector<BodyPose> lm_poses;
    for (size_t k = 0; k < fits.size(); ++k)
    {
        if (!fits[k].ok)
            continue;
        solvable.push_back((int)k);
        lm_cameras.push_back(cameras[k]);
        lm_choices.push_back(choices[k]);
        lm_poses.push_back(fits[k].pose);
    }
    if (solvable.empty() || iterations <= 0)
        return body;
    Ptr<BodyFitCallback> callback =
        makePtr<BodyFitCallback>(ctx, player, solvable, cameras, lm_cameras, lm_choices, lm_poses);
    Mat param = callback->parametersOf(body);
    const int done = LMSolver::create(callback, iterations, 1e-6)->run(param);
    // A callback failure (-1) leaves the parameters wherever LM stood: the body stays as it was then.
    for (int i = 0; i < param.rows; ++i)
        if (!std::isfinite(param.at<double>(i)))
            return body;
    if (done == -1)
        return body;
    try
    {
        return callback->bodyOf(param);
    }
    catch (const cv::Exception&)
    {
        return body;
    }
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
