// This file is part of sportpose, a module in the style of OpenCV contrib.
// PosePrior: a Gaussian mixture over the directions of a limb's segments in the trunk's frame.
#include "precomp.hpp"

#include <algorithm>
#include <array>
#include <limits>

#include <opencv2/ml.hpp>

#include "opencv2/sportpose/pose_prior.hpp"
#include "shipped_pose_prior.hpp"
#include "fit/player_limbs.hpp"
#include "pose_prior_gradient.hpp"

namespace cv {
namespace sportpose {

namespace {

using detail::kPlacedLimbs;
using detail::LimbSpec;

constexpr int kDims = 6;  // two unit vectors
constexpr double kMinimumCap = 30;  // nats

bool unit(const Vec3d& v, Vec3d& out)
{
    const double n = norm(v);
    if (!(n > 1e-9) || !std::isfinite(n))
        return false;
    out = v / n;
    return true;
}

/* The limb's two segment directions in the trunk's frame (rows x, y, z of trunk_R_world), the left limbs mirrored
onto the right (x negated): false when an axis or a segment has no length. */
bool limbSample(const std::vector<Vec3d>& f, const LimbSpec& limb, double* sample)
{
    Vec3d x, z, upper, lower;
    const Vec3d across = !limb.leg ? f[FEATURE_R_SHOULDER] - f[FEATURE_L_SHOULDER] : f[FEATURE_R_HIP] - f[FEATURE_L_HIP];
    if (!unit(across, x))
        return false;
    Vec3d up = 0.5 * (f[FEATURE_L_SHOULDER] + f[FEATURE_R_SHOULDER]) - f[FEATURE_PELVIS];
    up -= x * x.dot(up);
    if (!unit(up, z) || !unit(f[limb.mid] - f[limb.root], upper) || !unit(f[limb.end] - f[limb.mid], lower))
        return false;
    const Vec3d y = z.cross(x);
    const double sign = limb.left ? -1.0 : 1.0;
    const Vec3d segments[2] = {upper, lower};
    for (int s = 0; s < 2; ++s)
    {
        sample[3 * s + 0] = sign * x.dot(segments[s]);
        sample[3 * s + 1] = y.dot(segments[s]);
        sample[3 * s + 2] = z.dot(segments[s]);
    }
    return true;
}

double quantile(std::vector<double> values, double q)
{
    CV_Assert(!values.empty());
    const size_t i = std::min(values.size() - 1, static_cast<size_t>(q * static_cast<double>(values.size())));
    std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(i), values.end());
    return values[i];
}

/* A Gaussian mixture with each covariance widened by kSmoothing^2 on its diagonal: EM fits the training subjects'
limbs tightly, and another subject's limb a few degrees off them would otherwise cost as much as its mirror image.
Evaluated here, not by cv::ml::EM, whose covariances cannot be widened after training. */
struct Mixture
{
    static constexpr double kSmoothing = 0.15;  // about 9 degrees of a segment's direction

    Mat weights, means;                  // 1 x K; K x kDims (CV_64F)
    std::vector<Mat> covariances;        // K of kDims x kDims, widened
    std::vector<double> log_normalisers; // log(weight) - log(det) / 2 of each
    // The means and the covariances' inverses as fixed-size matrices: negLogLikelihood() runs in every residual
    // evaluation of the whole-body refinement (PlayerFitter::Params::pose_prior_refinement_weight) and allocates
    // nothing.
    std::vector<Vec<double, kDims> > mean_vectors;
    std::vector<Matx<double, kDims, kDims> > inverse_matrices;
    double reference = 0;                // the negative log-likelihood that costs 0
    double cap = 0;                      // the largest cost

    bool trained() const { return !means.empty(); }

    // From EM's mixture (its own covariances) or from a file (already widened: widen = false).
    void set(const Mat& w, const Mat& m, const std::vector<Mat>& covs, bool widen)
    {
        w.convertTo(weights, CV_64F);
        m.convertTo(means, CV_64F);
        covariances.clear(), log_normalisers.clear();
        mean_vectors.clear(), inverse_matrices.clear();
        for (int k = 0; k < means.rows; ++k)
        {
            Mat c;
            covs[static_cast<size_t>(k)].convertTo(c, CV_64F);
            if (widen)
                c += Mat::eye(kDims, kDims, CV_64F) * (kSmoothing * kSmoothing);
            Mat inverse;
            const double det = determinant(c);
            if (!(det > 0) || invert(c, inverse, DECOMP_CHOLESKY) == 0 || !(weights.at<double>(k) > 0))
                CV_Error(Error::StsBadArg, "PosePrior: a component of the mixture has no positive-definite covariance");
            covariances.push_back(c);
            log_normalisers.push_back(std::log(weights.at<double>(k)) - 0.5 * std::log(det));
            mean_vectors.push_back(Vec<double, kDims>(means.ptr<double>(k)));
            inverse_matrices.push_back(Matx<double, kDims, kDims>(inverse.ptr<double>()));
        }
    }

    double negLogLikelihood(const double* sample) const
    {
        // -log sum_k exp(t_k), accumulated in one pass about the largest t_k so far (none overflows)
        const Vec<double, kDims> x(sample);
        double largest = -std::numeric_limits<double>::infinity(), sum = 0;
        for (size_t k = 0; k < mean_vectors.size(); ++k)
        {
            const Vec<double, kDims> d = x - mean_vectors[k];
            const double t = log_normalisers[k] - 0.5 * d.dot(inverse_matrices[k] * d);
            if (t > largest)
            {
                sum = sum * std::exp(largest - t) + 1;
                largest = t;
            }
            else
                sum += std::exp(t - largest);
        }
        return -(largest + std::log(sum));
    }

    //! The gradient of negLogLikelihood() at @p sample: each component's P_k (x - mu_k) by its responsibility.
    void negLogLikelihoodGradient(const double* sample, double* gradient) const
    {
        const Vec<double, kDims> x(sample);
        double largest = -std::numeric_limits<double>::infinity();
        std::vector<double> t(mean_vectors.size());
        std::vector<Vec<double, kDims> > pulled(mean_vectors.size());
        for (size_t k = 0; k < mean_vectors.size(); ++k)
        {
            const Vec<double, kDims> d = x - mean_vectors[k];
            pulled[k] = inverse_matrices[k] * d;
            t[k] = log_normalisers[k] - 0.5 * d.dot(pulled[k]);
            largest = std::max(largest, t[k]);
        }
        double sum = 0;
        Vec<double, kDims> g;
        for (size_t k = 0; k < mean_vectors.size(); ++k)
        {
            const double w = std::exp(t[k] - largest);
            sum += w;
            g += w * pulled[k];
        }
        for (int i = 0; i < kDims; ++i)
            gradient[i] = g[i] / sum;
    }
};

class PosePriorImpl CV_FINAL : public PosePrior
{
public:
    explicit PosePriorImpl(int components) : components_(components)
    {
        CV_CheckGE(components, 1, "PosePrior: components must be in [1, 64]");
        CV_CheckLE(components, 64, "PosePrior: components must be in [1, 64]");
    }

    void train(const std::vector<std::vector<Vec3d> >& poses, uint64 seed) CV_OVERRIDE
    {
        CV_CheckGE(static_cast<int>(poses.size()), 20 * components_,
                   "PosePrior::train: too few poses for the mixture (at least 20 per component)");
        Mat samples[2] = {Mat(0, kDims, CV_64F), Mat(0, kDims, CV_64F)};  // legs, arms
        for (size_t p = 0; p < poses.size(); ++p)
        {
            const std::vector<Vec3d>& f = poses[p];
            CV_CheckEQ(static_cast<int>(f.size()), static_cast<int>(FEATURE_COUNT),
                       "PosePrior::train: every pose needs the 14 posing features");
            for (const Vec3d& v : f)
                if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2]))
                    CV_Error(Error::StsBadArg, format("PosePrior::train: pose %d has a feature that is not finite",
                                                      static_cast<int>(p)));
            for (const LimbSpec& limb : kPlacedLimbs)
            {
                double s[kDims];
                if (!limbSample(f, limb, s))
                    CV_Error(Error::StsBadArg, format("PosePrior::train: pose %d has a segment or a trunk axis of "
                                                      "zero length", static_cast<int>(p)));
                samples[!limb.leg ? 1 : 0].push_back(Mat(1, kDims, CV_64F, s));
            }
        }
        // EM starts from k-means++ on the thread's generator: seeded here, and given back as it was.
        RNG& rng = theRNG();
        const uint64 saved = rng.state;
        rng.state = seed ? seed : 1;
        Mixture trained[2];
        try
        {
            for (int m = 0; m < 2; ++m)
            {
                const Ptr<ml::EM> em = ml::EM::create();
                em->setClustersNumber(components_);
                em->setCovarianceMatrixType(ml::EM::COV_MAT_GENERIC);
                em->setTermCriteria(TermCriteria(TermCriteria::COUNT + TermCriteria::EPS, 200, 1e-5));
                if (!em->trainEM(samples[m]))
                    CV_Error(Error::StsNoConv, "PosePrior::train: the mixture's EM did not converge");
                std::vector<Mat> covs;
                em->getCovs(covs);
                trained[m].set(em->getWeights(), em->getMeans(), covs, true);
                std::vector<double> nll(static_cast<size_t>(samples[m].rows));
                for (int r = 0; r < samples[m].rows; ++r)
                    nll[static_cast<size_t>(r)] = trained[m].negLogLikelihood(samples[m].ptr<double>(r));
                trained[m].reference = quantile(nll, 0.01);
                // The cap is for limbs unlike any in the training: a narrow training set's own tail would put
                // it where the mirror images of a new subject's limbs all meet it, and judge none.
                trained[m].cap = std::max(quantile(nll, 0.999) - trained[m].reference, kMinimumCap);
            }
        }
        catch (...)
        {
            rng.state = saved;
            throw;
        }
        rng.state = saved;
        legs_ = trained[0];
        arms_ = trained[1];
        training_poses_ = static_cast<int>(poses.size());
    }

    bool isTrained() const CV_OVERRIDE { return legs_.trained() && arms_.trained(); }
    bool empty() const CV_OVERRIDE { return !isTrained(); }
    int getComponents() const CV_OVERRIDE { return components_; }
    int getTrainingPoses() const CV_OVERRIDE { return training_poses_; }
    String getDefaultName() const CV_OVERRIDE { return "sportpose_PosePrior"; }

    double limbCost(int end_feature, const std::vector<Vec3d>& features) const CV_OVERRIDE
    {
        CV_Assert(isTrained());
        CV_CheckEQ(static_cast<int>(features.size()), static_cast<int>(FEATURE_COUNT),
                   "PosePrior::limbCost: the 14 posing features are needed");
        const auto limb = std::find_if(kPlacedLimbs.begin(), kPlacedLimbs.end(),
                                       [&](const LimbSpec& l) { return l.end == end_feature; });
        if (limb == kPlacedLimbs.end())
            CV_Error(Error::StsBadArg, "PosePrior::limbCost: end_feature must be a wrist or an ankle");
        double s[kDims];
        if (!limbSample(features, *limb, s))
            return 0;  // no direction to judge
        const Mixture& m = !limb->leg ? arms_ : legs_;
        const double cost = m.negLogLikelihood(s) - m.reference;
        return std::isfinite(cost) ? std::min(std::max(cost, 0.0), m.cap) : m.cap;
    }

    // limbCost() and its gradient by the limb's two segment vectors (mid - root, end - mid), the trunk's frame held.
    double limbCostGradient(int end_feature, const std::vector<Vec3d>& features, Vec3d& d_upper, Vec3d& d_lower) const
    {
        d_upper = d_lower = Vec3d();
        const double cost = limbCost(end_feature, features);
        const auto limb = std::find_if(kPlacedLimbs.begin(), kPlacedLimbs.end(),
                                       [&](const LimbSpec& l) { return l.end == end_feature; });
        const Mixture& m = !limb->leg ? arms_ : legs_;
        double s[kDims];
        if (!limbSample(features, *limb, s) || !(cost > 0) || !(cost < m.cap))
            return cost;  // no direction to judge, or clamped: flat
        double g[kDims];
        m.negLogLikelihoodGradient(s, g);
        // The sample is (F u, F l) with F the trunk's frame (x signed for a left limb) and u, l the unit segments.
        Vec3d x, z;
        const Vec3d across =
            !limb->leg ? features[FEATURE_R_SHOULDER] - features[FEATURE_L_SHOULDER] : features[FEATURE_R_HIP] - features[FEATURE_L_HIP];
        unit(across, x);
        Vec3d up = 0.5 * (features[FEATURE_L_SHOULDER] + features[FEATURE_R_SHOULDER]) - features[FEATURE_PELVIS];
        up -= x * x.dot(up);
        unit(up, z);
        const Vec3d y = z.cross(x);
        const double sign = limb->left ? -1.0 : 1.0;
        const Vec3d segments[2] = {features[limb->mid] - features[limb->root], features[limb->end] - features[limb->mid]};
        Vec3d* out[2] = {&d_upper, &d_lower};
        for (int k = 0; k < 2; ++k)
        {
            const double length = norm(segments[k]);
            const Vec3d u = segments[k] / length;
            const Vec3d d_unit = sign * g[3 * k] * x + g[3 * k + 1] * y + g[3 * k + 2] * z;
            *out[k] = (d_unit - u * u.dot(d_unit)) / length;
        }
        return cost;
    }

    void write(FileStorage& fs) const CV_OVERRIDE
    {
        CV_Assert(isTrained());
        writeFormat(fs);
        fs << "components" << components_ << "training_poses" << training_poses_;
        const char* names[2] = {"legs", "arms"};
        const Mixture* mixtures[2] = {&legs_, &arms_};
        for (int m = 0; m < 2; ++m)
        {
            fs << names[m] << "{";
            fs << "reference" << mixtures[m]->reference << "cap" << mixtures[m]->cap;
            fs << "weights" << mixtures[m]->weights << "means" << mixtures[m]->means << "covariances" << "[";
            for (const Mat& c : mixtures[m]->covariances)
                fs << c;
            fs << "]";
            fs << "}";
        }
    }

    void read(const FileNode& fn) CV_OVERRIDE
    {
        const int components = static_cast<int>(fn["components"]);
        if (components < 1 || components > 64)
            CV_Error(Error::StsParseError, "PosePrior: 'components' missing or outside [1, 64]");
        const char* names[2] = {"legs", "arms"};
        Mixture read_mixtures[2];
        for (int m = 0; m < 2; ++m)
        {
            const FileNode node = fn[names[m]];
            if (!node.isMap())
                CV_Error(Error::StsParseError, format("PosePrior: the mixture '%s' is missing", names[m]));
            Mat weights, means;
            std::vector<Mat> covariances;
            node["weights"] >> weights;
            node["means"] >> means;
            for (const FileNode& c : node["covariances"])
            {
                Mat cov;
                c >> cov;
                covariances.push_back(cov);
            }
            if (weights.total() != static_cast<size_t>(components) || weights.channels() != 1 ||
                means.rows != components || means.cols != kDims || means.channels() != 1 ||
                covariances.size() != static_cast<size_t>(components))
                CV_Error(Error::StsParseError, format("PosePrior: the mixture '%s' is not a %d-component mixture over "
                                                      "%d dimensions", names[m], components, kDims));
            for (const Mat& c : covariances)
                if (c.rows != kDims || c.cols != kDims || c.channels() != 1)
                    CV_Error(Error::StsParseError, format("PosePrior: a covariance of '%s' is not %d x %d", names[m],
                                                          kDims, kDims));
            read_mixtures[m].set(weights.reshape(1, 1), means, covariances, false);
            read_mixtures[m].reference = static_cast<double>(node["reference"]);
            read_mixtures[m].cap = static_cast<double>(node["cap"]);
            if (!std::isfinite(read_mixtures[m].reference) || !(read_mixtures[m].cap >= 0) ||
                !std::isfinite(read_mixtures[m].cap) || !checkRange(means))
                CV_Error(Error::StsParseError, format("PosePrior: the mixture '%s' has values that are not finite",
                                                      names[m]));
        }
        components_ = components;
        training_poses_ = static_cast<int>(fn["training_poses"]);
        legs_ = read_mixtures[0];
        arms_ = read_mixtures[1];
    }

private:
    int components_;
    int training_poses_ = 0;
    Mixture legs_, arms_;
};

}  // namespace

namespace detail {

double limbCostGradient(const PosePrior& prior, int end_feature, const std::vector<Vec3d>& features, Vec3d& d_upper,
                        Vec3d& d_lower)
{
    const PosePriorImpl* impl = dynamic_cast<const PosePriorImpl*>(&prior);
    CV_Assert(impl);
    return impl->limbCostGradient(end_feature, features, d_upper, d_lower);
}

}  // namespace detail

Ptr<PosePrior> PosePrior::create(int components)
{
    return makePtr<PosePriorImpl>(components);
}

Ptr<PosePrior> PosePrior::createDefault()
{
    const Ptr<PosePrior> prior = Algorithm::loadFromString<PosePrior>(detail::kShippedPosePriorYaml);
    CV_Assert(prior && prior->isTrained());
    return prior;
}

namespace detail {

const Ptr<PosePrior>& shippedPosePrior()
{
    static const Ptr<PosePrior> prior = PosePrior::createDefault();  // read once: fitters only query it
    return prior;
}

}  // namespace detail

}  // namespace sportpose
}  // namespace cv
