// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: a key-frame's trunk moved along its line of sight to stand on the ankles marked on the floor.
#ifndef OPENCV_SPORTPOSE_CONTACT_STANCE_HPP
#define OPENCV_SPORTPOSE_CONTACT_STANCE_HPP

#include <vector>

#include "opencv2/sportpose/body_model.hpp"
#include "opencv2/sportpose/camera.hpp"
#include "opencv2/sportpose/scene.hpp"
#include "opencv2/sportpose/trunk_fitter.hpp"

namespace cv {
namespace sportpose {
namespace detail {

//! Height above the floor of a joint that touches it: the ankle by its sole height, anything else by a few cm.
inline double contactHeight(int feature, const BodyDimensions& body)
{
    return (feature == FEATURE_L_ANKLE || feature == FEATURE_R_ANKLE) ? body.ankle_height : 0.05;
}

/** Moves the trunk along its line of sight (scales its position about the camera centre) until its hips stand, on
average, at the horizontal distance from the camera of the ankles marked on the floor (where their rays meet the
sole height): a leg on the floor is near vertical. Under a telephoto lens the trunk's size tells its depth only to
a few metres (CMU 13_39: 3 m short of its feet), and the limbs placed from a trunk that far off miss their hints
(the knees taken 0.3-0.4 m to the wrong side), which the whole-body refinement then had to undo against its prior
towards that start. The contacts are absolute. A key-frame without contacts is left as it is. @p rest:
restPelvisFrameFeatures(body). */
void standOverContacts(const ScenePlayerKeyframe& kf, const PinholeCamera& camera, const BodyDimensions& body,
                       const std::vector<Vec3d>& rest, TrunkFit& trunk);

/** The mean horizontal distance from the camera of the points where the rays of the key-frame's ankles marked on
the floor meet their sole height; NaN without such a contact. */
double contactDistance(const ScenePlayerKeyframe& kf, const PinholeCamera& camera, const BodyDimensions& body);

/** For each key-frame of @p player without a floor contact, the horizontal distance from its camera (@p cameras,
one per key-frame) at which its hips are expected: contactDistance() of the nearest key-frames in time with a
contact, interpolated linearly in time, or beyond the first or the last contact extrapolated by a line fitted to
the three nearest; NaN for a key-frame with a contact and where no key-frame has one. A key-frame in the air has nothing but its trunk's size to tell its depth, which
under a telephoto lens is metres off (Bandai run 2, seed 4: the first key-frame 52 m away and then 37 m, between
neighbours at 44 m), and the whole-body refinement does not undo a start that far: its trunk turns to fit there. */
std::vector<double> standDistances(const ScenePlayer& player, const std::vector<PinholeCamera>& cameras,
                                   const BodyDimensions& body);

/** Moves the trunk along its line of sight (scales its position about the camera centre, by at most a factor 2)
until its hips are, on average, @p distance (horizontal) from the camera. @p rest: restPelvisFrameFeatures(body). */
void standAtDistance(const PinholeCamera& camera, const std::vector<Vec3d>& rest, double distance, TrunkFit& trunk);

/** The least change of the trunk's distance from the camera (a scaling of its position about the camera centre)
that lets every leg with an ankle on the floor reach it. Under a telephoto lens the trunk's size tells its depth
only to a few metres; the contacts are absolute. @p rest: restPelvisFrameFeatures(body). */
void reachContacts(const ScenePlayerKeyframe& kf, const PinholeCamera& camera, const BodyDimensions& body,
                   const std::vector<Vec3d>& rest, TrunkFit& trunk);

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
