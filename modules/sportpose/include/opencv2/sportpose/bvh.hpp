// This file is part of sportpose, a module in the style of OpenCV contrib.
#ifndef OPENCV_SPORTPOSE_BVH_HPP
#define OPENCV_SPORTPOSE_BVH_HPP

#include <opencv2/core.hpp>

#include <vector>

#include "opencv2/sportpose/body_model.hpp"
#include "opencv2/sportpose/reconstruction.hpp"

namespace cv {
namespace sportpose {

//! @addtogroup sportpose
//! @{

//! @brief The six BVH channel kinds.
enum BvhChannel
{
    BVH_X_POSITION = 0,  //!< "Xposition"
    BVH_Y_POSITION,      //!< "Yposition"
    BVH_Z_POSITION,      //!< "Zposition"
    BVH_X_ROTATION,      //!< "Xrotation" (degrees in the file)
    BVH_Y_ROTATION,      //!< "Yrotation"
    BVH_Z_ROTATION       //!< "Zrotation"
};

/** @brief One joint of a BVH hierarchy, as written in the file (file units and axes). */
struct CV_EXPORTS BvhJoint
{
    String name;                 //!< the joint's name ("Hips", "LeftUpLeg", ...)
    int parent = -1;             //!< index of the parent joint in BvhClip::joints, -1 for a root
    Vec3d offset;                //!< OFFSET: the joint origin in its parent's frame (used where no position channel)
    std::vector<int> channels;   //!< BvhChannel values in the file's order (rotation order included)
    int first_channel = 0;       //!< index of this joint's first value in a motion line
    bool has_end_site = false;   //!< true when the joint has an "End Site" child
    Vec3d end_site;              //!< the End Site OFFSET in this joint's frame
};

/** @brief A BVH clip: hierarchy and motion, exactly as in the file.

`motion` holds one row per frame and one CV_64F column per channel (the order of the joints' `channels`,
joints in file order); rotations are in degrees, positions in file units.
*/
struct CV_EXPORTS BvhClip
{
    String name;                  //!< where it came from (file path or the name given to parseBvh())
    std::vector<BvhJoint> joints; //!< joints in file order (a parent before its children)
    double frame_time = 0;        //!< "Frame Time", seconds
    Mat motion;                   //!< frames x channels, CV_64F

    int frameCount() const { return motion.rows; }   //!< number of frames
    int channelCount() const;                        //!< total number of channels
    int findJoint(const String& joint_name) const;   //!< index of a joint by exact name, -1 when absent
};

/** @brief Reads a BVH file.
Throws cv::Exception (StsParseError) naming the file, the line and the problem for anything malformed or
truncated: unknown keywords, bad channel names or counts, non-finite numbers, a motion line with the wrong number
of values, fewer frames than announced. Rotation channels may come in any order per joint; every joint may have
position channels (they replace its OFFSET). */
CV_EXPORTS BvhClip readBvh(const String& path);
/** @brief Parses BVH text; @p name is used in error messages and as BvhClip::name. Same rules as readBvh(). */
CV_EXPORTS BvhClip parseBvh(const String& text, const String& name = "<bvh>");

/** @brief Forward kinematics of one frame: `world_T_joint` (4x4 rigid transform, file units) of every joint.

A joint's local transform is the translation (its OFFSET, or its position channel values, which replace the
OFFSET component by component) followed by its rotation channels multiplied in channel order
(intrinsic: `Zrotation Yrotation Xrotation` is Rz * Ry * Rx). */
CV_EXPORTS std::vector<Matx44d> bvhJointTransforms(const BvhClip& clip, int frame);
/** @brief World position (file units and axes) of every joint of @p clip at @p frame, in joint order. */
CV_EXPORTS std::vector<Vec3d> bvhJointPositions(const BvhClip& clip, int frame);
/** @brief World position of every joint's End Site at @p frame (file units); the joint's own position for a
joint without one. */
CV_EXPORTS std::vector<Vec3d> bvhEndSitePositions(const BvhClip& clip, int frame);

/** @brief A BVH point (file units, Y up) in the sportpose world frame (metres, Z up):
world (x, y, z) = (bvh_x, -bvh_z, bvh_y) * unit. The inverse of the export (doc/bvh.md:
BVH = 100 * world (x, z, -y)) for unit = 0.01. */
CV_EXPORTS Vec3d bvhToWorld(const Vec3d& bvh_point, double unit);

/** @brief Which BVH joints give the 14 posing features (PosingFeature) of a recognised skeleton.

Recognised skeletons (by joint names; the first that matches):
- "cmu-131": CMU cgspeed subject 131 (`LeftHip, LeftKnee, LeftAnkle, LeftShoulder, LeftElbow, LeftWrist, Head`;
  here `LeftShoulder` is the gleno-humeral joint, `LeftCollar` the clavicle);
- "cmu": CMU cgspeed and cmuGolf (`LeftUpLeg, LeftLeg, LeftFoot, LeftArm, LeftForeArm, LeftHand, Head`): the hip
  is `LeftUpLeg`, the upper-leg joint's origin (the femoral head), not `LHipJoint` (which sits at the root);
- "daz": CMU martial arts (`lThigh, lShin, lFoot, lShldr, lForeArm, lHand, head`);
- "bandai": Bandai-Namco (`UpperLeg_L, LowerLeg_L, Foot_L, UpperArm_L, LowerArm_L, Hand_L, Head`);
- "sportpose": what bvhFromPoses() writes, the kinematic model's own joints (`l_hip, l_knee, ..., head`), in
  centimetres; its head feature is the head joint's End Site (the head centre), exactly as in the model.
pelvis = midpoint of the two hip joints. head = the midpoint of the head joint and its End Site when that End
Site is not at the joint (CMU: upper neck to the top of the skull, so the midpoint is the skull's centre);
otherwise the head joint itself (Bandai, whose head End Site is zero; martial arts, whose head ends in eyes).
*/
struct CV_EXPORTS BvhFeatureMap
{
    String skeleton;             //!< "cmu-131", "cmu", "daz" or "bandai"
    std::vector<int> joints;     //!< FEATURE_COUNT BVH joint indices (for FEATURE_PELVIS: -1, midpoint of hips)
    bool head_uses_end_site = false;  //!< true: head = a point between the head joint and its End Site
    double head_end_site_weight = 0.5; //!< where between them, 0 the joint, 1 the End Site (1 for "sportpose")
    double unit = 0;             //!< metres per BVH unit
};

/** @brief Recognises the skeleton of @p clip and chooses its unit.
@param clip a clip read by readBvh()
@param unit metres per BVH unit (> 0), or 0 to detect it from the skeleton: the rest length hip-to-knee plus
       knee-to-ankle (OFFSETs) is matched to an adult leg of 0.85 m among metres, CMU units (0.05644 m),
       inches, centimetres and millimetres. That gives CMU units for `13_*`, `131_*`, centimetres for `cmuGolf`,
       `martial_*`, Bandai, and metres for `scaled_131_01`.
Throws StsBadArg naming the clip when no recognised skeleton matches. */
CV_EXPORTS BvhFeatureMap bvhFeatureMap(const BvhClip& clip, double unit = 0);
/** @brief The 14 posing features (PosingFeature order) of one frame in the sportpose world frame (metres, Z up). */
CV_EXPORTS std::vector<Vec3d> bvhPosingFeatures(const BvhClip& clip, int frame, const BvhFeatureMap& map);
/** @brief The 14 posing features of every frame (world frame, metres); @p unit as in bvhFeatureMap(). */
CV_EXPORTS std::vector<std::vector<Vec3d> > bvhClipFeatures(const BvhClip& clip, double unit = 0);

/** @brief The kinematic model and its poses as a BVH clip (doc/bvh.md).

The hierarchy is the model's (JOINT_PELVIS the ROOT, joints named by jointName(), End Sites at the head centre,
the hand tips and the toes), with OFFSETs from @p body. Axes and units are BVH's usual ones: Y up, centimetres,
BVH (x, y, z) = 100 · world (x, z, −y), so every joint frame is the model's turned by that change of axes. The
ROOT has the channels `Xposition Yposition Zposition Yrotation Xrotation Zrotation` (heading first, so a player
turning round never meets the Euler singularity), every other joint `Zrotation Yrotation Xrotation` (the middle
angle, the twist about a limb at rest, stays well inside ±90°). One motion row per pose.
@param body the body dimensions (the OFFSETs)
@param poses one pose per frame (an empty `rotations` is the rest pose), at least one; every value finite
@param frame_time seconds per frame (> 0), 1 / fps
@param name the clip's name (BvhClip::name) */
CV_EXPORTS BvhClip bvhFromPoses(const BodyDimensions& body, const std::vector<BodyPose>& poses, double frame_time,
                                const String& name = "sportpose");
/** @brief One reconstructed player as a BVH clip: bvhFromPoses() of its body and of the pose of every frame.
@param player a player of a Reconstruction, with at least one frame
@param fps the reconstruction's frames per second (> 0) */
CV_EXPORTS BvhClip bvhFromPlayer(const ReconstructionPlayer& player, double fps);

/** @brief The BVH text of a clip: HIERARCHY with every joint's OFFSET, CHANNELS and End Site, then MOTION.
Any clip readBvh() returns can be written back; the joints must be in file order (a parent before its children,
depth first) and the motion must be frames × channels CV_64F with finite values. Numbers are written with 6
decimals (1e-6 cm, 1e-6 degrees). Throws cv::Exception (StsBadArg) naming the clip and the problem. */
CV_EXPORTS String formatBvh(const BvhClip& clip);
/** @brief Writes formatBvh() of @p clip to @p path: to a temporary file beside it, then renamed, so @p path is
never left half-written. */
CV_EXPORTS void writeBvh(const String& path, const BvhClip& clip);

//! @}

}  // namespace sportpose
}  // namespace cv

#endif
