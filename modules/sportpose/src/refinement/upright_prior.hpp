// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: the prior on a trunk's tilt from the vertical (PlayerFitter::Params::upright_sigma_deg).
#ifndef OPENCV_SPORTPOSE_UPRIGHT_PRIOR_HPP
#define OPENCV_SPORTPOSE_UPRIGHT_PRIOR_HPP

#include <cmath>

#include <opencv2/core.hpp>

namespace cv {
namespace sportpose {
namespace detail {

/** The tilt of the trunk (pelvis to neck, world z up) as two least-squares residuals whose squares sum to
log(1 + u^2), u = sin(tilt) / sin(sigma): a Cauchy prior. Near upright it is a Gaussian of spread sigma, where a
telephoto view hardly sees the lean towards or away from the camera (the trunk's image shortens by the cosine of
the lean); its heavy tail gives way to a lean the marks show. Isotropic about the vertical: gravity says nothing
of the camera's direction. @p sin_sigma > 0. */
inline void uprightResiduals(const Vec3d& pelvis, const Vec3d& neck, double sin_sigma, double* r)
{
    const Vec3d up = normalize(neck - pelvis);
    const double ux = up[0] / sin_sigma, uy = up[1] / sin_sigma, u2 = ux * ux + uy * uy;
    // log1p(u2) / u2 -> 1 at upright, where the residuals are the Gaussian's.
    const double scale = u2 > 1e-12 ? std::sqrt(std::log1p(u2) / u2) : 1.0;
    r[0] = ux * scale;
    r[1] = uy * scale;
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
