// This file is part of sportpose. Property tests of the upright prior of the whole-body refinement
// (FitterSettings::upright_sigma_deg): zero at upright, a Cauchy density of the tilt, the same whichever way
// the trunk leans.
#include <gtest/gtest.h>

#include <cmath>

#include "refinement/upright_prior.hpp"

using namespace cv;
using cv::sportpose::detail::uprightResiduals;

namespace {

// The prior's cost (the sum of its squared residuals) for a trunk `tilt` radians from the vertical, leaning
// towards `heading` (radians about the vertical).
double cost(double tilt, double heading, double sin_sigma)
{
    const Vec3d pelvis(3.0, -2.0, 1.0);
    const Vec3d neck = pelvis + 0.5 * Vec3d(std::sin(tilt) * std::cos(heading), std::sin(tilt) * std::sin(heading),
                                            std::cos(tilt));
    double r[2];
    uprightResiduals(pelvis, neck, sin_sigma, r);
    EXPECT_TRUE(std::isfinite(r[0]) && std::isfinite(r[1]));
    return r[0] * r[0] + r[1] * r[1];
}

}  // namespace

TEST(Sportpose_UprightPrior, zeroAtUprightAndACauchyDensityOfTheTilt)
{
    const double sin_sigma = std::sin(25 * CV_PI / 180);
    EXPECT_EQ(cost(0, 0, sin_sigma), 0.0);
    for (double deg : {1e-7, 1.0, 10.0, 25.0, 60.0, 90.0, 150.0})
    {
        const double u = std::sin(deg * CV_PI / 180) / sin_sigma;
        EXPECT_NEAR(cost(deg * CV_PI / 180, 0.7, sin_sigma), std::log1p(u * u), 1e-12) << deg;
    }
    // Near upright it is the Gaussian of spread sigma (log(1 + u^2) = u^2 - u^4 / 2 + ...); far from it, much less
    // (the tail that gives way).
    const double small = 2 * CV_PI / 180, u_small = std::sin(small) / sin_sigma, u2 = u_small * u_small;
    EXPECT_NEAR(cost(small, 0, sin_sigma), u2, 0.6 * u2 * u2);
    EXPECT_LT(cost(small, 0, sin_sigma), u2);
    const double lean = 50 * CV_PI / 180, u_lean = std::sin(lean) / sin_sigma;
    EXPECT_LT(cost(lean, 0, sin_sigma), 0.5 * u_lean * u_lean);
}

TEST(Sportpose_UprightPrior, growsWithTheTiltAndIsTheSameWhicheverWayTheTrunkLeans)
{
    const double sin_sigma = std::sin(25 * CV_PI / 180);
    double previous = -1;
    for (double deg = 0; deg <= 90; deg += 5)
    {
        const double c = cost(deg * CV_PI / 180, 0, sin_sigma);
        EXPECT_GT(c, previous) << deg;
        previous = c;
        for (double heading = 0; heading < 2 * CV_PI; heading += 0.4)
            EXPECT_NEAR(cost(deg * CV_PI / 180, heading, sin_sigma), c, 1e-12) << deg << " " << heading;
    }
    // Its scale: the same tilt costs less under a wider prior.
    EXPECT_LT(cost(0.3, 0, std::sin(40 * CV_PI / 180)), cost(0.3, 0, sin_sigma));
}
