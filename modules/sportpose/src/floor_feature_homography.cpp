// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "floor_feature_homography.hpp"

namespace cv {
namespace sportpose {
namespace detail {

namespace {

// Hartley's normalisation: centroid to the origin, mean distance sqrt(2).
Matx33d normalisingTransform(const std::vector<Point2d>& points)
{
    Point2d m(0, 0);
    for (const Point2d& p : points)
        m += p;
    m *= 1.0 / std::max<size_t>(points.size(), 1);
    double d = 0;
    for (const Point2d& p : points)
        d += norm(p - m);
    d /= std::max<size_t>(points.size(), 1);
    const double s = d > 0 ? std::sqrt(2.0) / d : 1.0;
    return Matx33d(s, 0, -s * m.x, 0, s, -s * m.y, 0, 0, 1);
}

Vec3d homog(const Point2d& p)
{
    return Vec3d(p.x, p.y, 1.0);
}

//! A general conic through >= 5 points (algebraic least squares); false when it is no ellipse.
bool fitEllipseConic(const std::vector<Vec3d>& points, Matx33d& C)
{
    if (points.size() < 5)
        return false;
    Mat A((int)points.size(), 6, CV_64F);
    for (int i = 0; i < A.rows; ++i)
    {
        const double x = points[i][0] / points[i][2], y = points[i][1] / points[i][2];
        double* a = A.ptr<double>(i);
        a[0] = x * x;
        a[1] = x * y;
        a[2] = y * y;
        a[3] = x;
        a[4] = y;
        a[5] = 1;
    }
    Mat w, u, vt;
    SVD::compute(A, w, u, vt, SVD::FULL_UV);
    const double* c = vt.ptr<double>(5);
    if (!(c[1] * c[1] - 4 * c[0] * c[2] < 0))
        return false;
    C = Matx33d(c[0], c[1] / 2, c[3] / 2, c[1] / 2, c[2], c[4] / 2, c[3] / 2, c[4] / 2, c[5]);
    return std::abs(determinant(C)) > 1e-12 * std::pow(norm(C, NORM_L2), 3);
}

// The DLT's equations on g = floor_H_image (row-major, in normalised coordinates).
struct DltRows
{
    std::vector<Vec<double, 9>> rows;

    //! X ~ G x: the three rows of X x (G x) = 0 (rank 2), with both sides scaled to unit length.
    void correspondence(Vec3d X, Vec3d x)
    {
        X *= 1.0 / norm(X);
        x *= 1.0 / norm(x);
        // (X x y)_k with y_i = g_i . x
        const int idx[3][2] = {{1, 2}, {2, 0}, {0, 1}};
        for (const auto& ij : idx)
        {
            Vec<double, 9> r;
            const int i = ij[0], j = ij[1];
            // X_i y_j - X_j y_i
            for (int c = 0; c < 3; ++c)
            {
                r[3 * j + c] += X[i] * x[c];
                r[3 * i + c] -= X[j] * x[c];
            }
            rows.push_back(r);
        }
    }

    //! L^T G x = 0: the floor point of image point x lies on floor line L.
    void onLine(Vec3d L, Vec3d x)
    {
        L *= 1.0 / norm(L);
        x *= 1.0 / norm(x);
        Vec<double, 9> r;
        for (int i = 0; i < 3; ++i)
            for (int c = 0; c < 3; ++c)
                r[3 * i + c] = L[i] * x[c];
        rows.push_back(r);
    }
};

// The right singular vectors of the rows, smallest singular value last.
Mat dltBasis(const DltRows& dlt)
{
    Mat A((int)dlt.rows.size(), 9, CV_64F, Scalar(0));
    for (int i = 0; i < A.rows; ++i)
        for (int c = 0; c < 9; ++c)
            A.at<double>(i, c) = dlt.rows[i][c];
    if (A.rows < 9)
        A.resize(9, Scalar(0));
    Mat w, u, vt;
    SVD::compute(A, w, u, vt, SVD::FULL_UV);
    return vt;
}

// Solves the rows; false when the null space is more than one-dimensional (the features leave freedom).
bool solveDlt(const DltRows& dlt, Matx33d& G)
{
    if (dlt.rows.size() < 8)
        return false;
    Mat A((int)dlt.rows.size(), 9, CV_64F);
    for (int i = 0; i < A.rows; ++i)
        for (int c = 0; c < 9; ++c)
            A.at<double>(i, c) = dlt.rows[i][c];
    Mat w, u, vt;
    SVD::compute(A, w, u, vt, SVD::FULL_UV);
    if (w.rows < 9 || !(w.at<double>(7) > 1e-9 * w.at<double>(0)))
        return false;
    for (int k = 0; k < 9; ++k)
        G(k / 3, k % 3) = vt.at<double>(8, k);
    return true;
}

double sumOfSquares(const std::vector<double>& r)
{
    double s = 0;
    for (double x : r)
        s += x * x;
    return s;
}

}  // namespace

int featureResidualCount(const FloorFeatures& f)
{
    int n = 2 * (int)f.points.size();
    for (const FloorLineFeature& l : f.lines)
        n += (int)l.image.size();
    for (const FloorCircleFeature& c : f.circles)
        n += (int)c.image.size();
    return n;
}

void homographyResiduals(const FloorFeatures& f, const Matx33d& H, std::vector<double>& out)
{
    for (const FloorPointFeature& p : f.points)
    {
        const Vec3d x = H * homog(p.floor);
        out.push_back(x[0] / x[2] - p.image.x);
        out.push_back(x[1] / x[2] - p.image.y);
    }
    for (const FloorLineFeature& l : f.lines)
    {
        Vec3d line = (H * homog(l.floor_a)).cross(H * homog(l.floor_b));
        line *= 1.0 / std::hypot(line[0], line[1]);
        for (const Point2d& p : l.image)
            out.push_back(line.dot(homog(p)));
    }
    bool have_circles = false;
    for (const FloorCircleFeature& c : f.circles)
        have_circles = have_circles || !c.image.empty();
    if (!have_circles)
        return;
    const Matx33d G = H.inv();
    for (const FloorCircleFeature& c : f.circles)
        for (const Point2d& p : c.image)
        {
            const Vec3d q = G * homog(p);
            const Point2d Q(q[0] / q[2], q[1] / q[2]);
            const Point2d d = Q - c.centre;
            const double r = norm(d);
            const Point2d dir = r > 1e-12 ? d * (1.0 / r) : Point2d(1, 0);
            const Vec3d y = H * homog(c.centre + c.radius * dir);
            const double e = norm(Point2d(y[0] / y[2], y[1] / y[2]) - p);
            out.push_back(r >= c.radius ? e : -e);
        }
}

Matx33d cameraFloorHomography(const PinholeCamera& camera, int floor_y_sign)
{
    const Matx33d R = camera.R();
    const Matx33d Rt(R(0, 0), floor_y_sign * R(0, 1), camera.tvec[0], R(1, 0), floor_y_sign * R(1, 1),
                     camera.tvec[1], R(2, 0), floor_y_sign * R(2, 1), camera.tvec[2]);
    return camera.K() * Rt;
}

bool featuresInFront(const FloorFeatures& f, const PinholeCamera& camera, int floor_y_sign)
{
    const auto world = [&](const Point2d& p) { return Vec3d(p.x, floor_y_sign * p.y, 0.0); };
    for (const FloorPointFeature& p : f.points)
        if (!(camera.toCamera(world(p.floor))[2] > 0))
            return false;
    // A point along a line or circle is in front when its camera ray goes down to the floor.
    const Vec3d C = camera.position();
    const auto meetsFloor = [&](const Point2d& image) {
        const Vec3d d = camera.rayDirection(image);
        return C[2] > 0 && d[2] < 0;
    };
    for (const FloorLineFeature& l : f.lines)
        for (const Point2d& p : l.image)
            if (!meetsFloor(p))
                return false;
    for (const FloorCircleFeature& c : f.circles)
        for (const Point2d& p : c.image)
            if (!meetsFloor(p))
                return false;
    return true;
}

namespace {

// Structural rank of the points' and lines' constraints: the same equations for the identity homography (floor
// points seen where they are), whose rank any homography shares: incidences do not depend on the view.
int structuralRank(const FloorFeatures& f, const Matx33d& Tf)
{
    DltRows rows;
    for (const FloorPointFeature& p : f.points)
        rows.correspondence(Tf * homog(p.floor), Tf * homog(p.floor));
    const Matx33d Tf_inv_t = Tf.inv().t();
    for (const FloorLineFeature& l : f.lines)
    {
        const Vec3d L = Tf_inv_t * homog(l.floor_a).cross(homog(l.floor_b));
        rows.onLine(L, Tf * homog(l.floor_a));
        rows.onLine(L, Tf * homog(l.floor_b));
    }
    if (rows.rows.empty())
        return 0;
    Mat A((int)rows.rows.size(), 9, CV_64F);
    for (int i = 0; i < A.rows; ++i)
        for (int c = 0; c < 9; ++c)
            A.at<double>(i, c) = rows.rows[i][c];
    Mat w;
    SVD::compute(A, w, SVD::NO_UV);
    int rank = 0;
    for (int i = 0; i < w.rows; ++i)
        rank += w.at<double>(i) > 1e-9 * w.at<double>(0) ? 1 : 0;
    return rank;
}

double homographyCost(const FloorFeatures& f, const Matx33d& H)
{
    std::vector<double> r;
    homographyResiduals(f, H, r);
    const double c = sumOfSquares(r);
    return std::isfinite(c) ? c : std::numeric_limits<double>::infinity();
}

// Whether H may be taken: any orientation when `sign` is 0, else the floor_y_sign it implies at image point `at`.
bool orientationAllowed(const Matx33d& H, int sign, const Point2d& at)
{
    return sign == 0 || homographyFloorYSign(H, at) == sign;
}

/* Every homography that maps a fitted image conic onto a floor circle: with the circle as the unit circle and
G0 the map of the conic onto it, they are Q G0 for Q preserving the unit circle: a hyperbolic translation taking
the image of the circle's centre (a point m inside the conic, the unit disc after G0) to the origin, then a
rotation and perhaps a reflection. These three numbers are searched on a grid against all the features; the best
are returned, cheapest first (none when the circle's points make no ellipse). */
std::vector<Matx33d> circleHomographies(const FloorFeatures& f, const FloorCircleFeature& circle, size_t count,
                                        int sign)
{
    std::vector<Vec3d> xs;
    const Matx33d Ti = normalisingTransform(circle.image);
    for (const Point2d& p : circle.image)
        xs.push_back(Ti * homog(p));
    Matx33d C;
    if (!fitEllipseConic(xs, C))
        return {};
    Matx33d V;
    Vec3d lambda;
    eigen(C, lambda, V);  // rows of V are eigenvectors, eigenvalues descending
    if (lambda[1] < 0)
    {
        C = -C;
        lambda = -lambda;
        // descending again: the negated values in reverse order
        std::swap(lambda[0], lambda[2]);
        const Matx13d v0 = V.row(0), v2 = V.row(2);
        for (int k = 0; k < 3; ++k)
        {
            V(0, k) = v2(0, k);
            V(2, k) = v0(0, k);
        }
    }
    if (!(lambda[0] > 0 && lambda[1] > 0 && lambda[2] < 0))
        return {};
    Matx33d G0;
    const double s[3] = {std::sqrt(lambda[0]), std::sqrt(lambda[1]), std::sqrt(-lambda[2])};
    for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 3; ++k)
            G0(r, k) = s[r] * V(r, k);
    // Unit circle -> floor: X = centre + radius * u.
    const Matx33d S_inv(circle.radius, 0, circle.centre.x, 0, circle.radius, circle.centre.y, 0, 0, 1);
    const Matx33d tail = G0 * Ti;
    std::vector<std::pair<double, Matx33d>> found;
    const double radii[] = {0, 0.2, 0.4, 0.55, 0.7, 0.8, 0.88, 0.94, 0.97};
    for (double rho : radii)
        for (int a = 0; a < (rho == 0 ? 1 : 16); ++a)
        {
            const double phi = 2 * CV_PI * a / 16;
            const Vec2d v(rho * std::cos(phi), rho * std::sin(phi));
            const double gamma = 1.0 / std::sqrt(1 - rho * rho);
            Matx33d B = Matx33d::eye();
            if (rho > 0)
            {
                const Vec2d n = v * (1.0 / rho);
                for (int i = 0; i < 2; ++i)
                    for (int j = 0; j < 2; ++j)
                        B(i, j) += (gamma - 1) * n[i] * n[j];
                for (int i = 0; i < 2; ++i)
                {
                    B(i, 2) = -gamma * v[i];
                    B(2, i) = -gamma * v[i];
                }
                B(2, 2) = gamma;
            }
            for (int mirror = 0; mirror < 2; ++mirror)
                for (int t = 0; t < 24; ++t)
                {
                    const double th = 2 * CV_PI * t / 24;
                    const double c = std::cos(th), sn = std::sin(th), m = mirror ? -1 : 1;
                    const Matx33d Q(c, -sn * m, 0, sn, c * m, 0, 0, 0, 1);
                    const Matx33d G = S_inv * Q * B * tail;
                    if (!(std::abs(determinant(G)) > 0))
                        continue;
                    const Matx33d H = G.inv();
                    if (!orientationAllowed(H, sign, circle.image[0]))
                        continue;
                    const double cost = homographyCost(f, H);
                    if (std::isfinite(cost))
                        found.emplace_back(cost, H);
                }
        }
    // The cheapest few, a grid cell apart at least (neighbours of one minimum would all be polished alike).
    std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    std::vector<Matx33d> out;
    for (const auto& c : found)
    {
        if (out.size() >= count)
            break;
        bool distinct = true;
        for (const Matx33d& H : out)
        {
            const Matx33d a = H * (1.0 / norm(H, NORM_L2)), b = c.second * (1.0 / norm(c.second, NORM_L2));
            distinct = distinct && std::min(norm(a - b, NORM_L2), norm(a + b, NORM_L2)) > 0.05;
        }
        if (distinct)
            out.push_back(c.second);
    }
    return out;
}

/* Points and lines that leave one or two degrees of freedom (six or seven independent constraints, e.g. three
lines): the homographies in the span of the DLT's three smallest singular vectors, searched on a grid of that
span's unit sphere against all the features (the circles fix what the lines leave), cheapest few first. */
std::vector<Matx33d> nullSpaceHomographies(const FloorFeatures& f, const DltRows& dlt, const Matx33d& Tf_inv,
                                           const Matx33d& Ti, size_t count, int sign, const Point2d& at)
{
    const Mat vt = dltBasis(dlt);
    std::vector<std::pair<double, Matx33d>> found;
    const int samples = 4000;
    for (int k = 0; k < samples; ++k)
    {
        // A Fibonacci lattice on the half sphere (a and -a are one homography).
        const double z = 1 - (k + 0.5) / samples;
        const double rho = std::sqrt(1 - z * z), phi = k * CV_PI * (3 - std::sqrt(5.0));
        const double a[3] = {z, rho * std::cos(phi), rho * std::sin(phi)};
        Matx33d G_n;
        for (int i = 0; i < 9; ++i)
            G_n(i / 3, i % 3) = a[0] * vt.at<double>(8, i) + a[1] * vt.at<double>(7, i) + a[2] * vt.at<double>(6, i);
        const Matx33d G = Tf_inv * G_n * Ti;
        if (!(std::abs(determinant(G)) > 1e-300))
            continue;
        const Matx33d H = G.inv();
        if (!orientationAllowed(H, sign, at))
            continue;
        const double cost = homographyCost(f, H);
        if (std::isfinite(cost))
            found.emplace_back(cost, H);
    }
    std::sort(found.begin(), found.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
    std::vector<Matx33d> out;
    for (const auto& c : found)
    {
        if (out.size() >= count)
            break;
        bool distinct = true;
        for (const Matx33d& H : out)
        {
            const Matx33d x = H * (1.0 / norm(H, NORM_L2)), y = c.second * (1.0 / norm(c.second, NORM_L2));
            distinct = distinct && std::min(norm(x - y, NORM_L2), norm(x + y, NORM_L2)) > 0.05;
        }
        if (distinct)
            out.push_back(c.second);
    }
    return out;
}

/* Levenberg-Marquardt on the homography's eight numbers (H = H0 (I + D), D_33 = 0) against all the features'
residuals, by central differences: polishes a start before the closed-form focal reads it. */
class HomographyCallback CV_FINAL : public LMSolver::Callback
{
public:
    HomographyCallback(const FloorFeatures& f, const Matx33d& H0) : f_(f), H0_(H0), n_(featureResidualCount(f)) {}

    Matx33d homography(const double* p) const
    {
        Matx33d D(p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], 0);
        return H0_ * (Matx33d::eye() + D);
    }

    bool compute(InputArray param_in, OutputArray err_out, OutputArray J_out) const CV_OVERRIDE
    {
        const Mat param = param_in.getMat();
        const double* p = param.ptr<double>();
        std::vector<double> r;
        homographyResiduals(f_, homography(p), r);
        err_out.create(n_, 1, CV_64F);
        Mat err = err_out.getMat();
        for (int i = 0; i < n_; ++i)
            err.at<double>(i) = r[i];
        if (!J_out.needed())
            return true;
        J_out.create(n_, 8, CV_64F);
        Mat J = J_out.getMat();
        double q[8];
        std::vector<double> rp, rm;
        for (int k = 0; k < 8; ++k)
        {
            std::copy(p, p + 8, q);
            const double h = 1e-7;
            q[k] = p[k] + h;
            rp.clear();
            homographyResiduals(f_, homography(q), rp);
            q[k] = p[k] - h;
            rm.clear();
            homographyResiduals(f_, homography(q), rm);
            for (int i = 0; i < n_; ++i)
                J.at<double>(i, k) = (rp[i] - rm[i]) / (2 * h);
        }
        return true;
    }

private:
    const FloorFeatures& f_;
    Matx33d H0_;
    int n_;
};

Matx33d polish(const FloorFeatures& f, const Matx33d& H0)
{
    const Ptr<HomographyCallback> cb = makePtr<HomographyCallback>(f, H0);
    Mat p(8, 1, CV_64F, Scalar(0));
    LMSolver::create(cb, 50, 1e-10)->run(p);
    if (!checkRange(p))
        return H0;
    const Matx33d H = cb->homography(p.ptr<double>());
    return homographyCost(f, H) <= homographyCost(f, H0) ? H : H0;
}

}  // namespace

int homographyFloorYSign(const Matx33d& H, const Point2d& image_point)
{
    // The Jacobian determinant of (a, b) -> (u, v) is det(H) / w^3: seen from above (Z up) with image v pointing
    // down, a floor frame that turns counter-clockwise (floor_y_sign +1) comes out mirrored.
    const Vec3d q = H.inv() * homog(image_point);
    const Vec3d x = H * Vec3d(q[0] / q[2], q[1] / q[2], 1.0);
    return determinant(H) / (x[2] * x[2] * x[2]) < 0 ? 1 : -1;
}

Matx33d featureHomography(const FloorFeatures& f, const char* what, int floor_y_sign)
{
    const Point2d at = !f.points.empty() ? f.points[0].image
                                         : (!f.lines.empty() ? f.lines[0].image[0] : f.circles[0].image[0]);
    std::vector<Point2d> image_all, floor_all;
    for (const FloorPointFeature& p : f.points)
    {
        image_all.push_back(p.image);
        floor_all.push_back(p.floor);
    }
    for (const FloorLineFeature& l : f.lines)
    {
        image_all.insert(image_all.end(), l.image.begin(), l.image.end());
        floor_all.push_back(l.floor_a);
        floor_all.push_back(l.floor_b);
    }
    for (const FloorCircleFeature& c : f.circles)
    {
        image_all.insert(image_all.end(), c.image.begin(), c.image.end());
        floor_all.push_back(c.centre + Point2d(c.radius, 0));
        floor_all.push_back(c.centre - Point2d(c.radius, 0));
        floor_all.push_back(c.centre + Point2d(0, c.radius));
        floor_all.push_back(c.centre - Point2d(0, c.radius));
    }
    const Matx33d Ti = normalisingTransform(image_all), Tf = normalisingTransform(floor_all);
    const Matx33d Tf_inv = Tf.inv();

    double best_cost = std::numeric_limits<double>::infinity();
    Matx33d best;
    const auto consider = [&](const Matx33d& H) {
        const Matx33d polished = polish(f, H * (1.0 / norm(H, NORM_L2)));
        if (!orientationAllowed(polished, floor_y_sign, at))
            return;
        const double cost = homographyCost(f, polished);
        if (cost < best_cost)
        {
            best_cost = cost;
            best = polished * (1.0 / norm(polished, NORM_L2));
        }
    };

    // Points and lines by the DLT, when they alone fix the floor; with the circles when they leave a little.
    DltRows dlt;
    for (const FloorPointFeature& p : f.points)
        dlt.correspondence(Tf * homog(p.floor), Ti * homog(p.image));
    for (const FloorLineFeature& l : f.lines)
    {
        const Vec3d L = Tf_inv.t() * homog(l.floor_a).cross(homog(l.floor_b));
        for (const Point2d& p : l.image)
            dlt.onLine(L, Ti * homog(p));
    }
    const int rank = structuralRank(f, Tf);
    if (rank >= 6 && rank < 8 && !f.circles.empty())
        for (const Matx33d& H : nullSpaceHomographies(f, dlt, Tf_inv, Ti, 6, floor_y_sign, at))
            consider(H);
    if (rank >= 8)
    {
        Matx33d G_n;
        if (solveDlt(dlt, G_n))
        {
            // floor_H_image = Tf^-1 G_n Ti; its inverse is the homography sought.
            const Matx33d G = Tf_inv * G_n * Ti;
            if (std::abs(determinant(G)) > 0)
                consider(G.inv());
        }
    }
    // Each circle with enough points: the homographies that map it onto its floor circle.
    for (const FloorCircleFeature& c : f.circles)
        for (const Matx33d& H : circleHomographies(f, c, 6, floor_y_sign))
            consider(H);
    if (!std::isfinite(best_cost) && floor_y_sign != 0)
        CV_Error_(ERROR_UNSOLVABLE_GEOMETRY,
                  ("%s: the features fix no floor of floor_y_sign %+d (floor coordinates turning %s seen from above)",
                   what, floor_y_sign, floor_y_sign > 0 ? "counter-clockwise" : "clockwise"));
    if (!std::isfinite(best_cost))
        CV_Error_(ERROR_UNSOLVABLE_GEOMETRY,
                  ("%s: the features do not fix the floor (parallel lines only, points on one line, or too few of "
                   "them); mark lines in two directions, more points, or five or more points along a circle", what));
    return best;
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
