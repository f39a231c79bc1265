// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: a key-frame whose trunk turns away from where its neighbours agree it is (PlayerFitter::Params::
// trunk_spike_deg), and the prior that the repair of such a key-frame weighs its candidates with.
#ifndef OPENCV_SPORTPOSE_TRUNK_SPIKES_HPP
#define OPENCV_SPORTPOSE_TRUNK_SPIKES_HPP

#include <vector>

#include <opencv2/core.hpp>

namespace cv {
namespace sportpose {
namespace detail {

/** The trunk's orientation as the posing features (PosingFeature order) show it, as a quaternion [w, x, y, z] of
world_R_trunk: X from the left hip and shoulder to the right ones, Z from the pelvis towards the shoulders'
midpoint (made orthogonal to X), Y = Z x X forwards. Unlike the root orientation it follows the shoulders too: a
spine that bends away from a wrongly turned pelvis does not hide the turn. */
Vec4d trunkFrame(const std::vector<Vec3d>& features);

//! A key-frame whose trunk turns away from its neighbours' agreement (findTrunkSpikes()).
struct TrunkSpike
{
    size_t before = 0, at = 0, after = 0;  //!< indices into the key-frames given, in time order; at an end of the
                                           //!< sequence `before` and `after` are both its one neighbour
    double t = 0;                          //!< where `at` lies between `before` (0) and `after` (1) in time
    Vec4d expected;                        //!< the neighbours' trunk frames interpolated at t (SLERP)
    double deviation = 0;                  //!< radians between the key-frame's trunk frame and `expected`
    double prior_scale = 1;                //!< how loosely the repair holds the candidates to the neighbours: the
                                           //!< factor on trunkSpikePrior()'s sigma (2 at an end, whose one
                                           //!< neighbour may itself be wrong: a quarter of the weight, so that it
                                           //!< breaks a tie between mirror images but does not outweigh the marks)
};

/** The key-frames (each between two others, @p frames increasing) whose trunk frame lies more than @p spike_rad
from the SLERP of their neighbours' at their time and farther from it than the neighbours are from each other:
a trunk that turns 80 degrees and back within two key-frame steps, while the two around it nearly agree, is a
choice between the trunk's mirror images (the planar ambiguity) or a local minimum, far more often than a real
motion. A steady turn, however fast, is not one: its middle lies on the SLERP. The first and the last key-frame
have one neighbour: each is a spike where its trunk frame lies more than twice @p spike_rad from that neighbour's
and more than twice as far as the neighbour's own turn from the next key-frame in, scaled to the gap, would take it
(an end key-frame flipped 130-170 degrees, while its neighbours agree, was left by the middle's test: motion
capture, Bandai kick and CMU martial arts, doc/accuracy.md). @p frame_features: the posing features of each
key-frame. */
std::vector<TrunkSpike> findTrunkSpikes(const std::vector<std::vector<Vec3d> >& frame_features,
                                        const std::vector<int>& frames, double spike_rad);

/** How far a candidate's trunk is from the neighbours' of a spike: half the sum of the squared distances, in units
of @p sigma (metres), of its head, hips and shoulders relative to its pelvis from the linear interpolation (at @p t)
of the neighbours' relative ones. The shoulders and head count, so that a trunk turned back to its neighbours by a
bent spine, the upper body still turned away, is no cheaper. */
double trunkSpikePrior(const std::vector<Vec3d>& features, const std::vector<Vec3d>& before,
                       const std::vector<Vec3d>& after, double t, double sigma);

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
