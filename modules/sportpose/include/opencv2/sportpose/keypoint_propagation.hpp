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

/** @brief Carries the joints of a skeleton through a run of frames: each bone moves rigidly with its own texture.

On every frame each bone (a pair of joints) is sampled at `samples_per_bone` points between its joints; the
joints and the samples are tracked one frame on as propagateKeypoints() tracks them (pyramidal Lucas–Kanade,
forward–backward check), and the rotation, scale and translation that best move each bone's tracked points
(cv::estimateAffinePartial2D, least median of squares) carry its two joints, unless its points disagree with it
by more than `max_bone_residual_px`. A joint goes where its own track and the bones that carry it agree (their
median); its own track is dropped when it is more than `max_forward_backward_px` from the bones' placement. A
joint neither its bones nor its own track carry on some frame is dropped there. Where propagateKeypoints()
follows a joint's window, which on a thin limb is mostly background, this follows the texture of the limb.
@param frames two or more 8-bit images of one size, 1 or 3 channels (BGR), the points on the first
@param points the joints on `frames[0]`, pixels (a vector of Point2f)
@param bones pairs of indices into `points` (a vector of Vec2i); a joint in no bone is tracked alone
@param carried where each joint is on the last frame; for a dropped joint, where it was last placed
@param status 1 where the joint was carried to the last frame, 0 where it was dropped (uchar per joint)
@param errors if given: per joint, the largest distance on any frame between its own track and its bones'
placement (0 where it had no bone, or no own track), pixels; -1 for a dropped joint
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
