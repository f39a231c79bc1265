// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "floor_single_view.hpp"

#include "floor_extrinsics.hpp"
#include "floor_homography.hpp"
#include "floor_single_view_lm.hpp"
#include "floor_view_reprojection.hpp"

namespace cv {
namespace sportpose {
namespace detail {

namespace {

// [(J'J)^-1]_00 by a Cholesky factorisation of the small normal matrix; infinite when J'J is not positive
// definite, i.e. the first parameter is not observed.
template <int N>
double firstParameterVariance(const Eigen::Matrix<double, N, N>& JtJ)
{
    FixedCholesky<N> cholesky;
    if (!cholesky.compute(JtJ))
        return std::numeric_limits<double>::infinity();
    const double var = cholesky.solve(Eigen::Matrix<double, N, 1>::Unit(0))(0);
    return var > 0 && std::isfinite(var) ? var : std::numeric_limits<double>::infinity();
}

// Refines the camera of `out` (focal `focal0`, rvec, tvec from the closed form) and fills the quality figures.
template <int NParams>
void refine(const Point2d* floor_points, const Point2d* image_points, int n, const FloorCalibrator::Params& params,
            const Point2d& pp, double focal0, const char* what, FloorCalibration& out)
{
    using Problem = FloorViewReprojection<NParams>;
    const Problem problem(floor_points, image_points, n, out.floor_y_sign, pp, focal0);
    typename Problem::Vector x;
    const int pose = Problem::kFreeFocal ? 1 : 0;
    if (Problem::kFreeFocal)
        x(0) = 1.0;
    for (int k = 0; k < 3; ++k)
    {
        x(pose + k) = out.camera.rvec[k];
        x(pose + 3 + k) = out.camera.tvec[k];
    }
    NormalEquations<NParams> at_x;
    const LMOutcome outcome = runFixedSizeLM(problem, x, params.max_iterations, kFloorStepTolerance, at_x);
    if (!x.allFinite())
        CV_Error_(ERROR_UNSOLVABLE_GEOMETRY, ("%s: the camera refinement diverged", what));

    const double f = problem.focal(x);
    if (!(f > 0))
        CV_Error_(ERROR_UNSOLVABLE_GEOMETRY,
                  ("%s: the refined focal length is not positive: the focal cannot be observed; give it", what));
    out.camera.fx = out.camera.fy = f;
    out.camera.cx = pp.x;
    out.camera.cy = pp.y;
    const Eigen::Vector3d r = Problem::rvec(x), t = Problem::tvec(x);
    out.camera.rvec = Vec3d(r(0), r(1), r(2));
    out.camera.tvec = Vec3d(t(0), t(1), t(2));
    out.rms_px = std::sqrt(at_x.cost / n);
    out.iterations = outcome.iterations;
    out.converged = outcome.converged;
    out.focal_std_px = std::numeric_limits<double>::quiet_NaN();
    if (Problem::kFreeFocal)
    {
        // Focal covariance sigma^2 (J'J)^-1 with the focal in pixels: its ff element only.
        out.focal_std_px = params.point_noise_px * std::sqrt(firstParameterVariance<NParams>(at_x.JtJ)) * focal0;
        if (!(out.focal_std_px <= params.max_relative_focal_std * f))
            CV_Error_(ERROR_UNSOLVABLE_GEOMETRY,
                      ("%s: the focal length is not observable from this view (%.0f px +- %.0f px at %g px point "
                       "noise); give the focal", what, f, out.focal_std_px, params.point_noise_px));
    }
    const Eigen::Matrix3d camera_R_world = rotationFromRvec(r);
    for (int i = 0; i < n; ++i)
        if (!((camera_R_world * problem.worldPoint(i) + t)(2) > 0))
            CV_Error_(ERROR_UNSOLVABLE_GEOMETRY, ("%s: after refinement a floor point lies behind the camera", what));
}

}  // namespace

FloorCalibration calibrateSingleView(const Point2d* floor_points, const Point2d* image_points, int n,
                                     const FloorCalibrator::Params& params, const Point2d& pp, const char* what)
{
    checkFirstFourInGeneralPosition(floor_points, what, " (floor coordinates)");
    checkFirstFourInGeneralPosition(image_points, what);
    const Matx33d image_H_floor = floorHomographyDLT(floor_points, image_points, n, what);
    checkAllOnOneSideOfTheHorizon(image_H_floor, floor_points, n, what);

    const bool fixed_focal = params.focal > 0;
    // Pixels are divided by this scale in the closed form so that its equations are well conditioned.
    const double pixel_scale = std::max(params.image_size.width, params.image_size.height);
    const double focal0 = fixed_focal ? params.focal : closedFormFocal(image_H_floor, pp, pixel_scale);
    if (!(focal0 > 0))
        CV_Error_(ERROR_UNSOLVABLE_GEOMETRY, ("%s: the focal length cannot be observed (the floor is seen nearly "
                                              "parallel to the image plane); give the focal", what));

    FloorCalibration out;
    const Matx33d K(focal0, 0, pp.x, 0, focal0, pp.y, 0, 0, 1);
    out.floor_y_sign = extrinsicsFromHomography(image_H_floor, K, floor_points[0], out.camera.rvec, out.camera.tvec);
    if (fixed_focal)
        refine<6>(floor_points, image_points, n, params, pp, focal0, what, out);
    else
        refine<7>(floor_points, image_points, n, params, pp, focal0, what, out);
    return out;
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
