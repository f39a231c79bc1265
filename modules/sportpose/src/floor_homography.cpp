// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "floor_homography.hpp"

#include <Eigen/Dense>

namespace cv {
namespace sportpose {
namespace detail {

namespace {

// Similarity that moves the centroid to the origin and the mean distance to sqrt(2) (H&Z 4.4.4).
Matx33d normalisingTransform(const std::vector<Point2d>& points, double& mean_distance)
{
    Point2d centroid(0, 0);
    for (const Point2d& p : points)
        centroid += p;
    centroid *= 1.0 / points.size();
    mean_distance = 0;
    for (const Point2d& p : points)
        mean_distance += norm(p - centroid);
    mean_distance /= points.size();
    const double s = mean_distance > 0 ? std::sqrt(2.0) / mean_distance : 1.0;
    return Matx33d(s, 0, -s * centroid.x, 0, s, -s * centroid.y, 0, 0, 1);
}

Point2d apply(const Matx33d& T, const Point2d& p)
{
    return Point2d(T(0, 0) * p.x + T(0, 1) * p.y + T(0, 2), T(1, 0) * p.x + T(1, 1) * p.y + T(1, 2));
}

}  // namespace

Matx33d floorHomographyDLT(const std::vector<Point2d>& floor_points, const std::vector<Point2d>& image_points,
                           const char* what)
{
    const int n = (int)floor_points.size();
    CV_CheckEQ(n, (int)image_points.size(), "floor and image point counts must match");
    CV_CheckGE(n, 4, "a homography needs at least 4 points");

    double floor_spread = 0, image_spread = 0;
    const Matx33d T_floor = normalisingTransform(floor_points, floor_spread);
    const Matx33d T_image = normalisingTransform(image_points, image_spread);
    if (!(floor_spread > 0) || !(image_spread > 0))
        CV_Error_(ERROR_UNSOLVABLE_GEOMETRY, ("%s: all points coincide", what));

    Eigen::Matrix<double, Eigen::Dynamic, 9> A(2 * n, 9);
    for (int i = 0; i < n; ++i)
    {
        const Point2d X = apply(T_floor, floor_points[i]);
        const Point2d x = apply(T_image, image_points[i]);
        A.row(2 * i) << 0, 0, 0, -X.x, -X.y, -1, x.y * X.x, x.y * X.y, x.y;
        A.row(2 * i + 1) << X.x, X.y, 1, 0, 0, 0, -x.x * X.x, -x.x * X.y, -x.x;
    }
    Eigen::Matrix<double, 9, 1> h;
    if (n == 4)
    {
        // Four points fix H exactly. In normalised coordinates the floor centroid (the origin) is imaged at a
        // finite point, so h9 != 0 and the 8 x 8 system with h9 = 1 is well posed; it is an order of magnitude
        // cheaper than the eigen-decomposition below, which matters on the interactive path.
        const Eigen::Matrix<double, 8, 8> A8 = A.leftCols<8>();
        const Eigen::FullPivLU<Eigen::Matrix<double, 8, 8>> lu(A8);
        if (!(lu.rank() == 8 && std::abs(lu.determinant()) > 1e-12))
            CV_Error_(ERROR_UNSOLVABLE_GEOMETRY,
                      ("%s: the points do not determine the floor homography (three of them are collinear or two "
                       "coincide)", what));
        h.head<8>() = lu.solve(-A.col(8));
        h(8) = 1;
    }
    else
    {
        // The null vector of A, from the eigenvectors of A'A (A is 2n x 9).
        const Eigen::Matrix<double, 9, 9> AtA = A.transpose() * A;
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> eig(AtA);
        const Eigen::Matrix<double, 9, 1> lambdas = eig.eigenvalues();  // ascending
        // A well-posed system has one (numerically) zero eigenvalue; a second small one means the points do
        // not pin the homography down: they lie on a line, or coincide.
        if (!(std::max(lambdas(1), 0.0) > 1e-14 * lambdas(8)))
            CV_Error_(ERROR_UNSOLVABLE_GEOMETRY,
                      ("%s: the points do not determine the floor homography (they are collinear or coincide)",
                       what));
        h = eig.eigenvectors().col(0);
    }
    const Matx33d Hn(h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8));
    Matx33d H = T_image.inv() * Hn * T_floor;
    const double scale = norm(H, NORM_L2);
    return H * (1.0 / scale);
}

void focalConstraints(const Matx33d& H, std::vector<double>& alphas, std::vector<double>& betas)
{
    // Columns h1 = (a1, b1, c1), h2 = (a2, b2, c2); omega = diag(u, u, 1).
    const double a1 = H(0, 0), b1 = H(1, 0), c1 = H(2, 0);
    const double a2 = H(0, 1), b2 = H(1, 1), c2 = H(2, 1);
    // h1' w h2 = 0: vanishes when a rectangle side is parallel to the image plane (c1 c2 = 0)
    alphas.push_back(a1 * a2 + b1 * b2);
    betas.push_back(c1 * c2);
    // h1' w h1 = h2' w h2: vanishes when both sides are equally inclined (c1^2 = c2^2)
    alphas.push_back(a1 * a1 + b1 * b1 - a2 * a2 - b2 * b2);
    betas.push_back(c1 * c1 - c2 * c2);
}

double focalFromConstraints(const std::vector<double>& alphas, const std::vector<double>& betas, double scale)
{
    double aa = 0, ab = 0;
    for (size_t i = 0; i < alphas.size(); ++i)
    {
        aa += alphas[i] * alphas[i];
        ab += alphas[i] * betas[i];
    }
    // Both equations vanish when the floor is parallel to the image plane: then the focal cannot be seen.
    if (!(aa > 1e-24))
        return 0.0;
    const double u = -ab / aa;
    if (!(u > 0) || !std::isfinite(u))
        return 0.0;
    return scale / std::sqrt(u);
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
