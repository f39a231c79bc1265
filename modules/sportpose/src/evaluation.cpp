// This file is part of sportpose, a module in the style of OpenCV contrib.
// Scores of a 3D pose against the truth: MPJPE, root-relative and Procrustes-aligned (Umeyama).
#include "precomp.hpp"

#include "opencv2/sportpose/evaluation.hpp"

namespace cv {
namespace sportpose {

namespace {

// 3D points of any accepted layout as doubles; `what` names the argument in errors.
std::vector<Vec3d> points3d(InputArray a, const char* what)
{
    Mat m = a.getMat();
    int n = m.checkVector(3, CV_64F);
    if (n < 0)
    {
        n = m.checkVector(3, CV_32F);
        if (n < 0)
            CV_Error(Error::StsBadArg,
                     std::string(what) + ": expected N 3D points (CV_64F or CV_32F, 3 channels or 3 columns)");
    }
    std::vector<Vec3d> p;
    if (m.depth() == CV_64F)
        m.reshape(3, n).copyTo(p);
    else
    {
        Mat d;
        m.reshape(3, n).convertTo(d, CV_64FC3);
        d.copyTo(p);
    }
    for (const Vec3d& v : p)
        if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2]))
            CV_Error(Error::StsBadArg, std::string(what) + ": a point is NaN or infinite");
    return p;
}

void checkPair(const std::vector<Vec3d>& a, const std::vector<Vec3d>& b)
{
    CV_CheckEQ(a.size(), b.size(), "predicted and target must hold the same number of points");
    CV_CheckGT(a.size(), (size_t)0, "at least one point is needed");
}

double meanDistance(const std::vector<Vec3d>& a, const std::vector<Vec3d>& b, OutputArray errors)
{
    Mat e((int)a.size(), 1, CV_64F);
    double sum = 0;
    for (size_t i = 0; i < a.size(); ++i)
    {
        e.at<double>((int)i) = norm(a[i] - b[i]);
        sum += e.at<double>((int)i);
    }
    if (errors.needed())
        e.copyTo(errors);
    return sum / a.size();
}

Vec3d centroid(const std::vector<Vec3d>& p)
{
    Vec3d c;
    for (const Vec3d& v : p)
        c += v;
    return c * (1.0 / p.size());
}

}  // namespace

SimilarityTransform procrustesAlign(InputArray source_, InputArray target_, bool with_scale)
{
    const std::vector<Vec3d> source = points3d(source_, "procrustesAlign: source");
    const std::vector<Vec3d> target = points3d(target_, "procrustesAlign: target");
    checkPair(source, target);
    const Vec3d mu_s = centroid(source), mu_t = centroid(target);
    // Cross-covariance target x source (Umeyama 1991, eq. 38) and the source variance (eq. 36).
    Matx33d cov = Matx33d::zeros();
    double var_s = 0;
    for (size_t i = 0; i < source.size(); ++i)
    {
        const Vec3d s = source[i] - mu_s, t = target[i] - mu_t;
        cov += Matx33d(t[0] * s[0], t[0] * s[1], t[0] * s[2],
                       t[1] * s[0], t[1] * s[1], t[1] * s[2],
                       t[2] * s[0], t[2] * s[1], t[2] * s[2]);
        var_s += s.dot(s);
    }
    const double n = (double)source.size();
    cov *= 1.0 / n;
    var_s /= n;

    SimilarityTransform T;
    if (var_s <= std::numeric_limits<double>::min())
    {
        // All source points coincide: only the translation is defined.
        T.t = mu_t - mu_s;
        return T;
    }
    Matx33d U, Vt;
    Matx31d w;
    SVD::compute(cov, w, U, Vt);
    // A reflection is not a pose: flip the smallest singular direction when det(U V') < 0 (eq. 39, 40).
    Matx33d S = Matx33d::eye();
    if (determinant(U) * determinant(Vt) < 0)
        S(2, 2) = -1;
    T.R = U * S * Vt;
    T.scale = with_scale ? (w(0) * S(0, 0) + w(1) * S(1, 1) + w(2) * S(2, 2)) / var_s : 1.0;
    if (!(T.scale > 0))
        T.scale = 1.0;  // fully degenerate target: keep the rotation meaningful, do not collapse the pose
    T.t = mu_t - T.scale * (T.R * mu_s);
    return T;
}

void jointErrors(InputArray predicted_, InputArray target_, OutputArray errors)
{
    const std::vector<Vec3d> predicted = points3d(predicted_, "jointErrors: predicted");
    const std::vector<Vec3d> target = points3d(target_, "jointErrors: target");
    checkPair(predicted, target);
    meanDistance(predicted, target, errors);
}

double mpjpe(InputArray predicted_, InputArray target_)
{
    const std::vector<Vec3d> predicted = points3d(predicted_, "mpjpe: predicted");
    const std::vector<Vec3d> target = points3d(target_, "mpjpe: target");
    checkPair(predicted, target);
    return meanDistance(predicted, target, noArray());
}

double rootRelativeMpjpe(InputArray predicted_, InputArray target_, int root, OutputArray errors)
{
    std::vector<Vec3d> predicted = points3d(predicted_, "rootRelativeMpjpe: predicted");
    std::vector<Vec3d> target = points3d(target_, "rootRelativeMpjpe: target");
    checkPair(predicted, target);
    CV_CheckGE(root, 0, "rootRelativeMpjpe: root must be a joint index");
    CV_CheckLT(root, (int)predicted.size(), "rootRelativeMpjpe: root must be a joint index");
    const Vec3d rp = predicted[root], rt = target[root];
    for (size_t i = 0; i < predicted.size(); ++i)
    {
        predicted[i] -= rp;
        target[i] -= rt;
    }
    return meanDistance(predicted, target, errors);
}

double procrustesMpjpe(InputArray predicted_, InputArray target_, OutputArray errors)
{
    std::vector<Vec3d> predicted = points3d(predicted_, "procrustesMpjpe: predicted");
    const std::vector<Vec3d> target = points3d(target_, "procrustesMpjpe: target");
    checkPair(predicted, target);
    CV_CheckGE((int)predicted.size(), 3, "procrustesMpjpe: at least 3 points are needed");
    const SimilarityTransform T = procrustesAlign(predicted, target, true);
    for (Vec3d& p : predicted)
        p = T.apply(p);
    return meanDistance(predicted, target, errors);
}

}  // namespace sportpose
}  // namespace cv
