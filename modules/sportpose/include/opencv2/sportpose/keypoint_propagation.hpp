// This file is part of sportpose, a module in the style of OpenCV contrib.
#ifndef OPENCV_SPORTPOSE_KEYPOINT_PROPAGATION_HPP
#define OPENCV_SPORTPOSE_KEYPOINT_PROPAGATION_HPP

#include <opencv2/core.hpp>

namespace cv {
namespace sportpose {

//! @addtogroup sportpose
//! @{

/** @brief Parameters of propagateKeypoints(): the pyramidal Lucas–Kanade tracker @cite Bouguet2000 and the
forward–backward check @cite Kalal2010 that decides which points were carried. */
struct CV_EXPORTS_W_SIMPLE KeypointPropagationParams
{
    CV_WRAP KeypointPropagationParams();
    /** Side of the square window each point is matched with, pixels, odd, in [5, 101] (default 9): a joint's
    window holds two segments and background, and a larger one drifts towards whichever fills more of it (on
    synthetic figures 180 px tall, 21 carried a quarter fewer joints within 3 px than 9). */
    CV_PROP_RW int window_size;
    /** Pyramid levels above the frame, in [0, 8] (default 3): each level doubles the motion the window can
    follow from one frame to the next (about window_size * 2^levels / 2 pixels). */
    CV_PROP_RW int max_level;
    /** Largest distance, pixels, > 0, between a point and where it comes back to when it is tracked forward one
    frame and then backward (default 1.0): a point that does not come back was occluded, left its texture or
    slid along an edge. */
    CV_PROP_RW double max_forward_backward_px;
    //! Lucas–Kanade iterations per pyramid level, in [1, 1000] (default 30).
    CV_PROP_RW int max_iterations;
    //! Lucas–Kanade stops when the update is below this, pixels, > 0 (default 0.01).
    CV_PROP_RW double epsilon;
    /** Smallest eigenvalue of the window's gradient matrix, over the window's pixel count, in [0, 1)
    (default 1e-4, cv::calcOpticalFlowPyrLK's): a flat window (plain shirt, sky) cannot be tracked. */
    CV_PROP_RW double min_eigen_threshold;
    /** Points tracked along each bone, between its two joints, in [0, 10] (default 3): propagateSkeleton()
    moves a bone by the motion of its own texture, which keeps a joint at the end of a thin limb (a wrist, an
    ankle) from locking onto the background behind it. */
    CV_PROP_RW int samples_per_bone;
    /** Largest median distance, pixels, > 0, between a bone's tracked points and where its fitted rigid motion
    (rotation, scale, translation) puts them (default 1.5): more means the bone bent, was occluded or was
    mistracked, and it does not carry its joints on that frame. */
    CV_PROP_RW double max_bone_residual_px;
    /** RANSAC threshold, pixels, > 0, of the trunk's motion in propagateSkeleton() (default 0.5): the grid points
    over the trunk that move with it within this are its own; an arm or thigh passing in front moves otherwise. */
    CV_PROP_RW double trunk_inlier_px;
    /** Half the width of the strip along a limb segment whose texture propagateSkeleton() matches, as a fraction
    of the segment's length, in (0, 0.25] (default 0.035, at least a pixel): a limb is about a fifth as wide as it
    is long, and the strip must stay on it as it turns. */
    CV_PROP_RW double limb_strip_half_width;
    /** Largest ratio, in (0, 1], of a limb segment's best match to a wrong turn's (the median cost of the turns
    searched) for propagateSkeleton() to carry the segment's far joint (default 0.35): a segment hidden behind
    another, or without texture of its own, matches no turn clearly better than the rest. */
    CV_PROP_RW double max_limb_cost_ratio;

    //! Writes the parameters into an open FileStorage map, one key per field.
    void write(FileStorage& fs) const;
    //! Reads parameters written by write(); a missing key keeps its default, a value out of range throws.
    void read(const FileNode& node);
};

/** @brief Carries image points through a run of frames by pyramidal Lucas–Kanade with a forward–backward check.

Each point is tracked from `frames[0]` to `frames[1]`, then on to `frames[2]` and so on, with
cv::calcOpticalFlowPyrLK; after every step it is tracked back one frame, and it is dropped when it does not come
back within `max_forward_backward_px` of where it was (@cite Kalal2010), when the tracker loses it, or when it
leaves the image (a point outside `frames[0]` is dropped at once). A dropped point is not tracked further. Give the frames in the order to carry the points: a
backward run (from a later key-frame to an earlier frame) is the frames in reverse.
@param frames two or more 8-bit images of one size, 1 or 3 channels (BGR), the points on the first
@param points the points on `frames[0]`, pixels (a vector of Point2f; may be empty)
@param carried where each point is on the last frame; for a dropped point, where it was last tracked
@param status 1 where the point was carried to the last frame, 0 where it was dropped (uchar per point)
@param errors if given: per point, the largest forward–backward distance of its steps, pixels (for a dropped
point, that of the step that dropped it; -1 where the tracker itself lost it)
@param params the tracker's parameters
*/
CV_EXPORTS_W void propagateKeypoints(InputArrayOfArrays frames, InputArray points, OutputArray carried,
                                     OutputArray status, OutputArray errors = noArray(),
                                     const KeypointPropagationParams& params = KeypointPropagationParams());

/** @brief Carries the joints of a skeleton through a run of frames: the trunk as one rigid body, each limb
segment turned about its parent joint until its own texture matches.

The bones are pairs of joints. A bone (a, b) whose joint b ends a chain (b is the second joint of no other bone and
the first of at most one) and whose joint a is in another bone too is a limb segment hanging from a (a thigh from
the hip, a shank from the knee); every other joint in a bone belongs to the trunk, and a joint in no bone is tracked
alone. On every frame:
- the trunk: a grid of points over the convex hull of its joints is tracked as propagateKeypoints() tracks points
  (pyramidal Lucas–Kanade, forward–backward check), and the rotation, scale and shift most of them agree on
  (cv::estimateAffinePartial2D, RANSAC within `trunk_inlier_px`) moves the trunk's joints;
- where the trunk's motion cannot be measured, and for the joints of no limb: each bone is sampled at
  `samples_per_bone` points between its joints, the joints and samples are tracked, and each bone's own rigid
  motion (least median of squares, unless its points disagree with it by more than `max_bone_residual_px`) places
  its two joints; a joint goes where its own track and its bones agree (their median);
- each limb segment, parents first, is turned about where its parent joint now is (within 35 degrees of its last
  turn, its length within 2 %) until a thin strip along it (15 % to 85 % of the way, `limb_strip_half_width` of
  its length either side of the axis) matches its strip on the frame before and on the first frame, each grey
  difference truncated so that a part hidden by another limb costs no more than a mismatch; its far joint goes
  to the end of the turned segment. Where the best turn does not match clearly better than a wrong one (its cost
  above `max_limb_cost_ratio` of the median cost of the turns searched) the far joint is dropped: the segment is
  hidden, or has no texture of its own.
Over a run of three frames or more, a limb segment that lay over the trunk (its middle inside the hull of the
trunk's joints) and moved with the trunk on every frame, while another segment moved on its own, cannot be told
from the trunk behind it (an arm on the far side of the body): its far joint is dropped, and the joints hanging from
it. A joint nothing places on some frame is dropped there and not carried further. Where propagateKeypoints() follows a
joint's window, which at the end of a thin limb is mostly background, this follows the texture of the limb.
@param frames two or more 8-bit images of one size, 1 or 3 channels (BGR), the points on the first
@param points the joints on `frames[0]`, pixels (a vector of Point2f)
@param bones pairs of indices into `points` (a vector of Vec2i); a joint in no bone is tracked alone
@param carried where each joint is on the last frame; for a dropped joint, where it was last placed
@param status 1 where the joint was carried to the last frame, 0 where it was dropped (uchar per joint)
@param errors if given: per joint, the largest distance on any frame between its own track and where its bones or
its limb segment placed it (0 where it had no own track), pixels; -1 for a dropped joint
@param params the tracker's parameters
*/
CV_EXPORTS_W void propagateSkeleton(InputArrayOfArrays frames, InputArray points, InputArray bones,
                                    OutputArray carried, OutputArray status, OutputArray errors = noArray(),
                                    const KeypointPropagationParams& params = KeypointPropagationParams());

/** @brief The bones between the 14 posing features (pairs of PosingFeature values) for propagateSkeleton():
each leg's thigh and shank, each arm's upper arm and forearm, the trunk's sides, hips and shoulders, and the
pelvis to the head. */
CV_EXPORTS_W std::vector<Vec2i> posingFeatureBones();

//! @}

}  // namespace sportpose
}  // namespace cv

#endif
