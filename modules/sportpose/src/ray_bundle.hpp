// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: the joint adjustment of a player's key-frames on the camera rays of the marks ("ray bundle").
#ifndef OPENCV_SPORTPOSE_RAY_BUNDLE_HPP
#define OPENCV_SPORTPOSE_RAY_BUNDLE_HPP

#include "precomp.hpp"

#include <array>
#include <vector>

#include "opencv2/sportpose/body_model.hpp"
#include "opencv2/sportpose/camera.hpp"
#include "opencv2/sportpose/scene.hpp"

namespace cv {
namespace sportpose {
namespace detail {

//! One key-frame of the adjustment: the rigid trunk's pose and every marked limb joint (knees, ankles, elbows,
//! wrists), which lies on the camera ray of its mark (its distance along the ray is adjusted).
struct RayBundleKeyframe
{
    const ScenePlayerKeyframe* marks = nullptr;  //!< what the user marked (not owned)
    PinholeCamera camera;                        //!< the key-frame's camera
    Matx33d world_R_pelvis;                      //!< the trunk's orientation (in: start, out: adjusted)
    Vec3d world_t_pelvis;                        //!< the trunk's position (in: start, out: adjusted)
    std::array<Vec3d, FEATURE_COUNT> points{};   //!< marked limb joints, world (in: start, out: adjusted)
};

//! Options of the adjustment (the PlayerFitter::Params meaning).
struct RayBundleOptions
{
    bool fit_body = true;             //!< adjust the body dimensions too (else they stay as given)
    double point_sigma_px = 2.0;      //!< key-point noise
    double proportion_sigma = 0.08;   //!< relative spread of a limb segment around its share of the stature
    double trunk_proportion_sigma = 0.08;  //!< the same for the trunk's segments (pelvis to head)
    double width_proportion_sigma = 0.20;  //!< the same for the pelvis's and the shoulders' widths
    double stature = 1.75;            //!< the stature prior (given or typical), metres
    double stature_sigma = 0.10;      //!< its relative spread
    int max_iterations = 100;         //!< LM iterations at most
};

/** Adjusts every key-frame's trunk pose and limb joints, and optionally the body dimensions, together with
cv::LMSolver. Residuals: the trunk marks' reprojection (in units of the point noise); every bone whose two ends
are known at its length, with the slack of its ends' lateral uncertainty (the limb joints stay on their rays, so
their marks are met exactly; an end joint without its middle joint only within reach of the root); a depth hint as a one-sided bound on its side of the parent; a
floor contact as the joint's height within [sole height, sole height + 5 cm] (an ankle that touches the floor);
the floor as a lower bound for every limb joint; and, for the body, the priors of PlayerFitter. The floor
contacts are what pin absolute depth, and with it the body's scale, under a telephoto lens.
@return the adjusted body (the given one when !fit_body) */
BodyDimensions adjustRayBundle(std::vector<RayBundleKeyframe>& keyframes, const BodyDimensions& body,
                               const RayBundleOptions& options);

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
