// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "floor_homography.hpp"

#include <Eigen/Dense>

namespace cv {
namespace sportpose {
namespace detail {

namespace {

// Similarity that moves the centroid to the origin and the mean distance to sqrt(2) (H&Z 4.4.4).
Matx33d normalisingTransform(const Point2d* points, int n, double& mean_distance)
{
    Point2d centroid(0, 0);
    for (int i = 0; i < n; ++i)
        centroid += points[i];
    centroid *= 1.0 / n;
    mean_distance = 0;
    for (int i = 0; i < n; ++i)
        mean_distance += norm(points[i] - centroid);
    mean_distance /= n;
    const double s = mean_distance > 0 ? std::sqrt(2.0) / mean_distance : 1.0;
    return Matx33d(s, 0, -s * centroid.x, 0, s, -s * centroid.y, 0, 0, 1);
}

Point2d apply(const Matx33d& T, const Point2d& p)
{
    return Point2d(T(0, 0) * p.x + T(0, 1) * p.y + T(0, 2), T(1, 0) * p.x + T(1, 1) * p.y + T(1, 2));
}

// Twice the signed area of the triangle p q r.
double cross(const Point2d& p, const Point2d& q, const Point2d& r)
{
    return (q.x - p.x) * (r.y - p.y) - (q.y - p.y) * (r.x - p.x);
}

// The two DLT rows of one correspondence, floor point X -> image point x (both normalised).
void dltRows(const Point2d& X, const Point2d& x, Eigen::Matrix<double, 1, 9>& row0, Eigen::Matrix<double, 1, 9>& row1)
{
    row0 << 0, 0, 0, -X.x, -X.y, -1, x.y * X.x, x.y * X.y, x.y;
    row1 << X.x, X.y, 1, 0, 0, 0, -x.x * X.x, -x.x * X.y, -x.x;
}

}  // namespace

void checkViewPointCounts(int n_image_points, int n_floor_points, const char* what)
{
    if (n_floor_points != n_image_points)
        CV_Error_(Error::StsBadSize, ("%s: %d image points but %d floor points", what, n_image_points, n_floor_points));
    if (n_image_points < 4)
        CV_Error_(Error::StsBadSize, ("%s: at least 4 floor points are needed, got %d", what, n_image_points));
}

void checkFirstFourInGeneralPosition(const Point2d* pts, const char* what, const char* suffix)
{
    double extent = 0;
    for (int i = 0; i < 4; ++i)
        for (int j = i + 1; j < 4; ++j)
            extent = std::max(extent, norm(pts[i] - pts[j]));
    for (int i = 0; i < 4; ++i)
        for (int j = i + 1; j < 4; ++j)
        {
            if (norm(pts[i] - pts[j]) <= 1e-9 * extent || extent == 0)
                CV_Error_(ERROR_UNSOLVABLE_GEOMETRY, ("%s%s: points %d and %d coincide", what, suffix, i + 1, j + 1));
            for (int k = j + 1; k < 4; ++k)
                if (std::abs(cross(pts[i], pts[j], pts[k])) <= 1e-9 * extent * extent)
                    CV_Error_(ERROR_UNSOLVABLE_GEOMETRY,
                              ("%s%s: points %d, %d and %d are collinear", what, suffix, i + 1, j + 1, k + 1));
        }
}

Matx33d floorHomographyDLT(const Point2d* floor_points, const Point2d* image_points, int n, const char* what)
{
    CV_CheckGE(n, 4, "a homography needs at least 4 points");

    double floor_spread = 0, image_spread = 0;
    const Matx33d T_floor = normalisingTransform(floor_points, n, floor_spread);
    const Matx33d T_image = normalisingTransform(image_points, n, image_spread);
    if (!(floor_spread > 0) || !(image_spread > 0))
        CV_Error_(ERROR_UNSOLVABLE_GEOMETRY, ("%s: all points coincide", what));

    Eigen::Matrix<double, 1, 9> row0, row1;
    Eigen::Matrix<double, 9, 1> h;
    if (n == 4)
    {
        // Four points fix H exactly. In normalised coordinates the floor centroid (the origin) is imaged at a
        // finite point, so h9 != 0 and the 8 x 8 system with h9 = 1 is well posed; it is an order of magnitude
        // cheaper than the eigen-decomposition below, which matters on the interactive path.
        Eigen::Matrix<double, 8, 9> A;
        for (int i = 0; i < 4; ++i)
        {
            dltRows(apply(T_floor, floor_points[i]), apply(T_image, image_points[i]), row0, row1);
            A.row(2 * i) = row0;
            A.row(2 * i + 1) = row1;
        }
        const Eigen::FullPivLU<Eigen::Matrix<double, 8, 8>> lu(A.leftCols<8>());
        if (!(lu.rank() == 8 && std::abs(lu.determinant()) > 1e-12))
            CV_Error_(ERROR_UNSOLVABLE_GEOMETRY,
                      ("%s: the points do not determine the floor homography (three of them are collinear or two "
                       "coincide)", what));
        h.head<8>() = lu.solve(-A.col(8));
        h(8) = 1;
    }
    else
    {
        // The null vector of A (2n x 9), from the eigenvectors of A'A, accumulated row by row so that no 2n x 9
        // matrix is ever stored.
        Eigen::Matrix<double, 9, 9> AtA = Eigen::Matrix<double, 9, 9>::Zero();
        for (int i = 0; i < n; ++i)
        {
            dltRows(apply(T_floor, floor_points[i]), apply(T_image, image_points[i]), row0, row1);
            AtA.noalias() += row0.transpose() * row0;
            AtA.noalias() += row1.transpose() * row1;
        }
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
    const Matx33d H = T_image.inv() * Hn * T_floor;
    return H * (1.0 / norm(H, NORM_L2));
}

void checkAllOnOneSideOfTheHorizon(const Matx33d& H, const Point2d* floor_points, int n, const char* what)
{
    int sign = 0;
    for (int i = 0; i < n; ++i)
    {
        const Point2d& X = floor_points[i];
        const double w = H(2, 0) * X.x + H(2, 1) * X.y + H(2, 2);
        const int s = w > 0 ? 1 : -1;
        if (sign == 0)
            sign = s;
        else if (s != sign)
            CV_Error_(Error::StsBadArg,
                      ("%s: the points cannot all lie on a floor in front of the camera (are the corners given in "
                       "order around the rectangle?)", what));
    }
}

void addFocalConstraints(const Matx33d& H, FocalNormalEquation& equation)
{
    // Columns h1 = (a1, b1, c1), h2 = (a2, b2, c2); omega = diag(u, u, 1).
    const double a1 = H(0, 0), b1 = H(1, 0), c1 = H(2, 0);
    const double a2 = H(0, 1), b2 = H(1, 1), c2 = H(2, 1);
    // h1' w h2 = 0: vanishes when a rectangle side is parallel to the image plane (c1 c2 = 0)
    const double alpha_orthogonal = a1 * a2 + b1 * b2, beta_orthogonal = c1 * c2;
    // h1' w h1 = h2' w h2: vanishes when both sides are equally inclined (c1^2 = c2^2)
    const double alpha_equal = a1 * a1 + b1 * b1 - a2 * a2 - b2 * b2, beta_equal = c1 * c1 - c2 * c2;
    equation.aa += alpha_orthogonal * alpha_orthogonal;
    equation.ab += alpha_orthogonal * beta_orthogonal;
    equation.aa += alpha_equal * alpha_equal;
    equation.ab += alpha_equal * beta_equal;
}

double focalFromConstraints(const FocalNormalEquation& equation, double scale)
{
    // Both equations vanish when the floor is parallel to the image plane: then the focal cannot be seen.
    if (!(equation.aa > 1e-24))
        return 0.0;
    const double u = -equation.ab / equation.aa;
    if (!(u > 0) || !std::isfinite(u))
        return 0.0;
    return scale / std::sqrt(u);
}

Matx33d centredScaledHomography(const Matx33d& image_H_floor, const Point2d& pp, double pixel_scale)
{
    const Matx33d centre_and_scale(1 / pixel_scale, 0, -pp.x / pixel_scale, 0, 1 / pixel_scale, -pp.y / pixel_scale,
                                   0, 0, 1);
    Matx33d Hn = centre_and_scale * image_H_floor;
    Hn *= 1.0 / norm(Hn, NORM_L2);
    return Hn;
}

double closedFormFocal(const Matx33d& image_H_floor, const Point2d& pp, double pixel_scale)
{
    FocalNormalEquation equation;
    addFocalConstraints(centredScaledHomography(image_H_floor, pp, pixel_scale), equation);
    return focalFromConstraints(equation, pixel_scale);
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
