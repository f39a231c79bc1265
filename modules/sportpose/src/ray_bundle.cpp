// This file is part of sportpose, a module in the style of OpenCV contrib.
// The joint adjustment of a player's key-frames on the camera rays of the marks (doc/multibody_fit.md).
#include "ray_bundle.hpp"
#include "body_parameters.hpp"

#include "opencv2/sportpose/trunk_fitter.hpp"

namespace cv {
namespace sportpose {
namespace detail {

namespace {

struct BundleLimb
{
    int root, mid, end;
    double BodyDimensions::*upper;
    double BodyDimensions::*lower;
};

const BundleLimb kBundleLimbs[4] = {
    {FEATURE_L_HIP, FEATURE_L_KNEE, FEATURE_L_ANKLE, &BodyDimensions::thigh, &BodyDimensions::shank},
    {FEATURE_R_HIP, FEATURE_R_KNEE, FEATURE_R_ANKLE, &BodyDimensions::thigh, &BodyDimensions::shank},
    {FEATURE_L_SHOULDER, FEATURE_L_ELBOW, FEATURE_L_WRIST, &BodyDimensions::upper_arm, &BodyDimensions::forearm},
    {FEATURE_R_SHOULDER, FEATURE_R_ELBOW, FEATURE_R_WRIST, &BodyDimensions::upper_arm, &BodyDimensions::forearm},
};

bool isAnkle(int f)
{
    return f == FEATURE_L_ANKLE || f == FEATURE_R_ANKLE;
}

// Zero inside [lo, hi], the distance outside: a bound as a residual.
double outside(double v, double lo, double hi)
{
    return v < lo ? v - lo : v > hi ? v - hi : 0.0;
}

// What changes with the body parameters and is shared by every key-frame.
struct BodyCache
{
    BodyDimensions body;
    std::vector<Vec3d> rest;  // trunk features in the pelvis frame
};

class RayBundleCallback CV_FINAL : public LMSolver::Callback
{
public:
    RayBundleCallback(const std::vector<RayBundleKeyframe>& keyframes, const BodyDimensions& body,
                      const RayBundleOptions& o)
        : kfs_(keyframes), fixed_body_(body), o_(o)
    {
        sigma_ = shape_.proportionSigmas(o.proportion_sigma, o.trunk_proportion_sigma, o.width_proportion_sigma);
        n_body_ = o.fit_body ? shape_.count() : 0;
        int col = n_body_, row = o.fit_body ? shape_.count() + 1 : 0;
        for (const RayBundleKeyframe& k : kfs_)
        {
            col0_.push_back(col);
            row0_.push_back(row);
            std::array<int, FEATURE_COUNT> off;
            off.fill(-1);
            int c = 6;
            for (const BundleLimb& l : kBundleLimbs)
                for (int f : {l.mid, l.end})
                {
                    if (!k.marks->marked[f])
                        continue;
                    off[f] = c;
                    c += 1;
                }
            offsets_.push_back(off);
            col += c;
            row += keyframeRows(k);
        }
        col0_.push_back(col);
        row0_.push_back(row);
        n_params_ = col;
        n_rows_ = row;
        // Bones may stretch by the lateral uncertainty of their two marks at the player's distance.
        for (const RayBundleKeyframe& k : kfs_)
        {
            const double depth = std::max(k.camera.toCamera(k.world_t_pelvis)[2], 1e-3);
            bone_sigma_.push_back(std::sqrt(2.0) * o.point_sigma_px * depth / k.camera.fx + 0.003);
        }
    }

    int parameterCount() const { return n_params_; }

    Mat start(const BodyDimensions& body) const
    {
        Mat p(n_params_, 1, CV_64F, Scalar(0));
        if (o_.fit_body)
        {
            shape_.fromBody(body, p.ptr<double>());
        }
        for (size_t k = 0; k < kfs_.size(); ++k)
            for (int f = 0; f < FEATURE_COUNT; ++f)
                if (offsets_[k][f] >= 0)
                    p.at<double>(col0_[k] + offsets_[k][f]) =
                        kfs_[k].camera.rayDirection(kfs_[k].marks->keypoints[f]).dot(kfs_[k].points[f] -
                                                                                     kfs_[k].camera.position());
        return p;
    }

    BodyDimensions bodyOf(const double* p) const
    {
        if (!o_.fit_body)
            return fixed_body_;
        return shape_.toBody(p);
    }

    //! Writes the adjusted parameters back into the key-frames.
    void store(const Mat& p, const BodyCache& cache, std::vector<RayBundleKeyframe>& out) const
    {
        for (size_t k = 0; k < out.size(); ++k)
        {
            const double* q = p.ptr<double>() + col0_[k];
            Matx33d dR;
            Rodrigues(Vec3d(q[0], q[1], q[2]), dR);
            out[k].world_R_pelvis = dR * kfs_[k].world_R_pelvis;
            out[k].world_t_pelvis = kfs_[k].world_t_pelvis + Vec3d(q[3], q[4], q[5]);
            std::array<Vec3d, FEATURE_COUNT> X;
            std::vector<double> unused(row0_[k + 1] - row0_[k]);
            keyframeResiduals((int)k, cache, q, unused.data(), &X);
            for (int f = 0; f < FEATURE_COUNT; ++f)
                if (offsets_[k][f] >= 0)
                    out[k].points[f] = X[f];
        }
    }

    //! The body of the parameters, for store().
    bool cacheOf(const Mat& p, BodyCache& cache) const
    {
        try
        {
            cache.body = bodyOf(p.ptr<double>());
        }
        catch (const cv::Exception&)
        {
            return false;
        }
        cache.rest = restPelvisFrameFeatures(cache.body);
        return true;
    }

    bool compute(InputArray param_in, OutputArray err_out, OutputArray J_out) const CV_OVERRIDE
    {
        const Mat param = param_in.getMat().clone();
        err_out.create(n_rows_, 1, CV_64F);
        Mat err = err_out.getMat();
        BodyCache cache;
        if (!all(param.ptr<double>(), cache, err.ptr<double>()))
            return false;
        if (!J_out.needed())
            return true;
        J_out.create(n_rows_, n_params_, CV_64F);
        Mat J = J_out.getMat();
        J.setTo(0);
        const double h = 1e-7;
        std::vector<double> shifted(n_rows_);
        Mat p = param.clone();
        double* q = p.ptr<double>();
        // Body columns touch every row; a key-frame's columns only its own rows.
        for (int j = 0; j < n_body_; ++j)
        {
            q[j] += h;
            BodyCache c;
            if (!all(q, c, shifted.data()))
                return false;
            q[j] -= h;
            for (int i = 0; i < n_rows_; ++i)
                J.at<double>(i, j) = (shifted[i] - err.at<double>(i)) / h;
        }
        for (size_t k = 0; k < kfs_.size(); ++k)
        {
            const int r0 = row0_[k], r1 = row0_[k + 1];
            for (int j = col0_[k]; j < col0_[k + 1]; ++j)
            {
                q[j] += h;
                keyframeResiduals((int)k, cache, q + col0_[k], shifted.data() + r0);
                q[j] -= h;
                for (int i = r0; i < r1; ++i)
                    J.at<double>(i, j) = (shifted[i] - err.at<double>(i)) / h;
            }
        }
        return true;
    }

private:
    bool all(const double* p, BodyCache& cache, double* r) const
    {
        try
        {
            cache.body = bodyOf(p);
        }
        catch (const cv::Exception&)
        {
            return false;
        }
        cache.rest = restPelvisFrameFeatures(cache.body);
        int row = 0;
        if (o_.fit_body)
        {
            const double log_stature = p[shape_.count() - 1];
            for (size_t i = 0; i < shape_.free.size(); ++i)
                r[row++] = shape_.proportion(p, (int)i) / sigma_[i];
            r[row++] = (std::log(cache.body.stature()) - log_stature) / 0.005;
            r[row++] = (log_stature - std::log(o_.stature)) / o_.stature_sigma;
        }
        for (size_t k = 0; k < kfs_.size(); ++k)
            keyframeResiduals((int)k, cache, p + col0_[k], r + row0_[k]);
        for (int i = 0; i < n_rows_; ++i)
            if (!std::isfinite(r[i]))
                return false;
        return true;
    }

    int keyframeRows(const RayBundleKeyframe& k) const
    {
        const ScenePlayerKeyframe& m = *k.marks;
        int rows = 0;
        for (int f : trunkFeatures())
            rows += m.marked[f] ? 2 : 0;
        for (const BundleLimb& l : kBundleLimbs)
        {
            for (int f : {l.mid, l.end})
                if (m.marked[f])
                    rows += 1 /* bone or reach */ + 1 /* hint */ + 1 /* contact */ + 1 /* floor */;
        }
        return rows;
    }

    void keyframeResiduals(int k, const BodyCache& cache, const double* q, double* r,
                           std::array<Vec3d, FEATURE_COUNT>* points = nullptr) const
    {
        const RayBundleKeyframe& kf = kfs_[k];
        const ScenePlayerKeyframe& m = *kf.marks;
        Matx33d dR;
        Rodrigues(Vec3d(q[0], q[1], q[2]), dR);
        const Matx33d R = dR * kf.world_R_pelvis;
        const Vec3d t = kf.world_t_pelvis + Vec3d(q[3], q[4], q[5]);
        const Vec3d eye = kf.camera.position();
        std::array<Vec3d, FEATURE_COUNT> X;
        int row = 0;
        for (int f : trunkFeatures())
        {
            X[f] = R * cache.rest[f] + t;
            if (!m.marked[f])
                continue;
            const Point2d d = kf.camera.project(X[f]) - m.keypoints[f];
            r[row++] = d.x / o_.point_sigma_px;
            r[row++] = d.y / o_.point_sigma_px;
        }
        const double sb = bone_sigma_[k], hard = 0.01;
        const double ankle = cache.body.ankle_height;
        for (const BundleLimb& l : kBundleLimbs)
        {
            const double upper = cache.body.*l.upper, lower = cache.body.*l.lower;
            for (int f : {l.mid, l.end})
            {
                if (!m.marked[f])
                    continue;
                const int c = offsets_[k][f];
                const bool is_mid = f == l.mid;
                const int parent = is_mid ? l.root : l.mid;
                const bool parent_known = is_mid || m.marked[l.mid];
                const Vec3d ray = kf.camera.rayDirection(m.keypoints[f]);
                // On its ray (its mark met exactly); a bone whose two ends are known at its length, an end without
                // its middle joint only within reach of the root.
                X[f] = eye + q[c] * ray;
                if (parent_known)
                    r[row++] = (norm(X[f] - X[parent]) - (is_mid ? upper : lower)) / sb;
                else
                    r[row++] = std::max(0.0, norm(X[f] - X[l.root]) - (upper + lower)) / sb;
                // Hint: +1 before the point of the joint's ray closest to the parent, -1 beyond it.
                const int hint = m.depth_hints[f];
                const double along = ray.dot(X[f] - eye) - ray.dot(X[parent_known ? parent : l.root] - eye);
                r[row++] = parent_known && hint != 0 ? (hint > 0 ? std::max(0.0, along) : std::min(0.0, along)) / hard
                                                     : 0.0;
                // Contact: touching the floor, an ankle at its sole height or a little above (heel raised).
                const double z = X[f][2];
                const double lo = isAnkle(f) ? ankle : 0.0, hi = lo + 0.05;
                r[row++] = m.contacts[f] ? outside(z, lo, hi) / hard : 0.0;
                // Floor: nothing below it (an ankle no lower than its sole height).
                r[row++] = std::min(0.0, z - (isAnkle(f) ? ankle : 0.0)) / hard;
            }
        }
        if (points)
            *points = X;
    }

    const std::vector<RayBundleKeyframe>& kfs_;
    BodyDimensions fixed_body_;
    RayBundleOptions o_;
    BodyParameters shape_;
    std::vector<double> sigma_;  // of each free segment's proportion
    std::vector<int> col0_, row0_;
    std::vector<std::array<int, FEATURE_COUNT> > offsets_;  // per key-frame: a limb joint's first parameter, or -1
    std::vector<double> bone_sigma_;
    int n_body_ = 0, n_params_ = 0, n_rows_ = 0;
};

}  // namespace

BodyDimensions adjustRayBundle(std::vector<RayBundleKeyframe>& keyframes, const BodyDimensions& body,
                               const RayBundleOptions& options)
{
    if (keyframes.empty())
        return body;
    Ptr<RayBundleCallback> cb = makePtr<RayBundleCallback>(keyframes, body, options);
    Mat p = cb->start(body);
    const Mat p0 = p.clone();
    const int iterations = LMSolver::create(cb, options.max_iterations, 1e-12)->run(p);
    bool usable = iterations != -1;
    for (int i = 0; i < p.rows && usable; ++i)
        usable = std::isfinite(p.at<double>(i));
    if (!usable)
        p = p0;
    BodyDimensions out = body;
    try
    {
        out = cb->bodyOf(p.ptr<double>());
    }
    catch (const cv::Exception&)
    {
        p = p0;
    }
    BodyCache cache;
    if (!cb->cacheOf(p, cache))
    {
        p = p0;
        out = body;
        cb->cacheOf(p, cache);
    }
    std::vector<RayBundleKeyframe> adjusted = keyframes;
    cb->store(p, cache, adjusted);
    keyframes = adjusted;
    return out;
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
