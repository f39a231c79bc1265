// This file is part of sportpose, a module in the style of OpenCV contrib.
#ifndef OPENCV_SPORTPOSE_BODY_MODEL_HPP
#define OPENCV_SPORTPOSE_BODY_MODEL_HPP

#include <opencv2/core.hpp>

#include <vector>

namespace cv {
namespace sportpose {

//! @addtogroup sportpose
//! @{

/** @brief The joints of the kinematic body model (paper Fig. 3), in hierarchy order (a parent before its children).

Every joint has a frame that, in the rest pose, is parallel to the pelvis frame: X towards the player's right,
Y forwards (where the player looks), Z up. A joint's local rotation `parent_R_joint` turns the joint's own
segment (the offset to its children) about the joint centre. The names (jointName()) are those of the
reconstruction's `rotations` and of the BVH hierarchy; see doc/skeleton.md.
*/
enum Joint
{
    JOINT_PELVIS = 0,      //!< "pelvis": the root, 6 DOF, at the midpoint of the two hip joint centres
    JOINT_LUMBAR,          //!< "lumbar": lumbosacral joint (L5/S1), parent pelvis
    JOINT_THORACIC,        //!< "thoracic": thoracolumbar joint (T12/L1), parent lumbar
    JOINT_NECK,            //!< "neck": cervicothoracic joint (C7/T1), parent thoracic
    JOINT_HEAD,            //!< "head": upper cervical joint (C0-C2), parent neck; its end site is the head centre
    JOINT_L_CLAVICLE,      //!< "l_clavicle": left sterno-clavicular joint, parent thoracic
    JOINT_L_SHOULDER,      //!< "l_shoulder": left gleno-humeral joint, parent l_clavicle
    JOINT_L_ELBOW,         //!< "l_elbow": left elbow (hinge), parent l_shoulder
    JOINT_L_WRIST,         //!< "l_wrist": left wrist (with forearm twist), parent l_elbow; end site: hand tip
    JOINT_R_CLAVICLE,      //!< "r_clavicle"
    JOINT_R_SHOULDER,      //!< "r_shoulder"
    JOINT_R_ELBOW,         //!< "r_elbow"
    JOINT_R_WRIST,         //!< "r_wrist"
    JOINT_L_HIP,           //!< "l_hip": left hip (femoral head), parent pelvis
    JOINT_L_KNEE,          //!< "l_knee": left knee (hinge), parent l_hip
    JOINT_L_ANKLE,         //!< "l_ankle": left ankle, parent l_knee; end site: toe
    JOINT_R_HIP,           //!< "r_hip"
    JOINT_R_KNEE,          //!< "r_knee"
    JOINT_R_ANKLE,         //!< "r_ankle"
    JOINT_COUNT            //!< number of joints (19)
};

/** @brief The 14 posing features, in the order of doc/formats.md ("The 14 posing features"). */
enum PosingFeature
{
    FEATURE_PELVIS = 0,  //!< "pelvis": midpoint of the two hip joint centres (the root)
    FEATURE_HEAD,        //!< "head": centre of the head (end site of JOINT_HEAD)
    FEATURE_L_HIP,       //!< "l_hip"
    FEATURE_R_HIP,       //!< "r_hip"
    FEATURE_L_KNEE,      //!< "l_knee"
    FEATURE_R_KNEE,      //!< "r_knee"
    FEATURE_L_ANKLE,     //!< "l_ankle"
    FEATURE_R_ANKLE,     //!< "r_ankle"
    FEATURE_L_SHOULDER,  //!< "l_shoulder"
    FEATURE_R_SHOULDER,  //!< "r_shoulder"
    FEATURE_L_ELBOW,     //!< "l_elbow"
    FEATURE_R_ELBOW,     //!< "r_elbow"
    FEATURE_L_WRIST,     //!< "l_wrist"
    FEATURE_R_WRIST,     //!< "r_wrist"
    FEATURE_COUNT        //!< 14
};

//! @brief The name of a joint ("pelvis", "lumbar", ...); throws for an index outside [0, JOINT_COUNT).
CV_EXPORTS String jointName(int joint);
//! @brief The index of a joint name, or -1 when the name is unknown.
CV_EXPORTS int jointIndex(const String& name);
//! @brief The parent joint of @p joint, -1 for the root.
CV_EXPORTS int jointParent(int joint);
//! @brief The name of a posing feature ("pelvis", "head", "l_hip", ...).
CV_EXPORTS String posingFeatureName(int feature);
//! @brief The index of a posing feature name, or -1 when the name is unknown.
CV_EXPORTS int posingFeatureIndex(const String& name);
//! @brief The joint whose centre a posing feature is; FEATURE_PELVIS -> JOINT_PELVIS, FEATURE_HEAD -> JOINT_HEAD
//! (whose end site the head feature is).
CV_EXPORTS int posingFeatureJoint(int feature);

/** @brief Body dimensions: named segment lengths in metres, left/right symmetric.

Initialised from a stature with the segment-length ratios of Drillis & Contini as tabulated by Winter
@cite Winter2009 (Fig. 4.1); the split of the trunk into pelvis, lumbar, thoracic, neck and head segments and the
hip joint separation are ours (doc/skeleton.md gives the table). The body-dimension fit uses toVector() /
fromVector() with the order of segmentNames().
*/
struct CV_EXPORTS_W_SIMPLE BodyDimensions
{
    /** @brief The body of a person of the given stature (metres, > 0), by the anthropometric ratios. */
    CV_WRAP explicit BodyDimensions(double stature = 1.75);

    CV_PROP_RW double pelvis_width;  //!< distance between the two hip joint centres
    CV_PROP_RW double sacrum;        //!< pelvis root to the lumbar joint, vertical
    CV_PROP_RW double lumbar;        //!< lumbar joint to the thoracic joint
    CV_PROP_RW double thoracic;      //!< thoracic joint to the neck joint
    CV_PROP_RW double neck;          //!< neck joint to the head joint
    CV_PROP_RW double head;          //!< head joint to the head centre
    CV_PROP_RW double sternum;       //!< thoracic joint to the height of the sterno-clavicular joints
    CV_PROP_RW double sc_width;      //!< distance between the two sterno-clavicular joints
    CV_PROP_RW double clavicle;      //!< sterno-clavicular joint to the shoulder (gleno-humeral) joint
    CV_PROP_RW double upper_arm;     //!< shoulder to elbow
    CV_PROP_RW double forearm;       //!< elbow to wrist
    CV_PROP_RW double hand;          //!< wrist to hand tip
    CV_PROP_RW double thigh;         //!< hip to knee
    CV_PROP_RW double shank;         //!< knee to ankle
    CV_PROP_RW double ankle_height;  //!< ankle above the sole (sole height of the floor constraint)
    CV_PROP_RW double foot_length;   //!< ankle to toe, along the foot
    CV_PROP_RW double heel;          //!< ankle to heel, backwards along the foot

    //! The stature these dimensions give in the rest pose (sole to head centre plus the head's upper half).
    CV_WRAP double stature() const;
    //! The head's upper half: head centre to the top of the skull, which no feature sees (a fixed share of `head`).
    CV_WRAP double headTop() const;
    //! The names of the segments, the order of toVector().
    static std::vector<String> segmentNames();
    //! The segment lengths in the order of segmentNames().
    std::vector<double> toVector() const;
    //! Dimensions from a vector in the order of segmentNames(); every value must be finite and > 0.
    static BodyDimensions fromVector(const std::vector<double>& lengths);
    //! One segment length by name; throws for an unknown name.
    double length(const String& name) const;
    //! Sets one segment length by name; throws for an unknown name or a value that is not finite and > 0.
    void setLength(const String& name, double value);

    //! Writes the segment lengths (one key per segment name) into an open FileStorage map.
    void write(FileStorage& fs) const;
    //! Reads dimensions written by write(); every segment must be present, finite and > 0.
    void read(const FileNode& node);
};

//! @brief Writes @p body as a map named @p name.
CV_EXPORTS void write(FileStorage& fs, const String& name, const BodyDimensions& body);
//! @brief Reads dimensions written by write(); an empty node yields @p default_value.
CV_EXPORTS void read(const FileNode& node, BodyDimensions& body,
                     const BodyDimensions& default_value = BodyDimensions());

/** @brief A body pose: the root (pelvis) pose in the world and a local rotation per joint.

`rotations[j]` is the unit quaternion [w, x, y, z] of `parent_R_j` for every joint but the root; for
JOINT_PELVIS it is `world_R_pelvis` (the same as rootOrientation()). The identity everywhere is the rest pose:
standing upright, facing +Y, arms hanging at the sides with the thumbs forwards, feet flat.
An empty `rotations` means the rest pose at `root_position`.
*/
struct CV_EXPORTS_W_SIMPLE BodyPose
{
    CV_WRAP BodyPose();
    CV_PROP_RW Vec3d root_position;         //!< world position of the pelvis root, metres
    CV_PROP_RW std::vector<Vec4d> rotations; //!< JOINT_COUNT quaternions [w, x, y, z] (see above)

    //! The rest pose standing on the floor at (x, y) = (0, 0), facing +Y, for @p body.
    CV_WRAP static BodyPose rest(const BodyDimensions& body);
    //! world_R_pelvis as [w, x, y, z].
    CV_WRAP Vec4d rootOrientation() const;
    //! Sets world_R_pelvis (normalised).
    CV_WRAP void setRootOrientation(const Vec4d& q);
    //! The local rotation [w, x, y, z] of a joint (identity when `rotations` is empty).
    CV_WRAP Vec4d rotation(int joint) const;
    //! Sets the local rotation of a joint (normalised; filling `rotations` with identities if it is empty).
    CV_WRAP void setRotation(int joint, const Vec4d& q);

    //! Writes the pose (root_position, rotations by joint name) into an open FileStorage map.
    void write(FileStorage& fs) const;
    //! Reads a pose written by write(); a joint that is missing keeps the identity.
    void read(const FileNode& node);
};

//! @brief Writes @p pose as a map named @p name.
CV_EXPORTS void write(FileStorage& fs, const String& name, const BodyPose& pose);
//! @brief Reads a pose written by write(); an empty node yields @p default_value.
CV_EXPORTS void read(const FileNode& node, BodyPose& pose, const BodyPose& default_value = BodyPose());

/** @brief The rest offset of a joint in its parent's frame (the BVH OFFSET), metres.
For JOINT_PELVIS it is zero. */
CV_EXPORTS Vec3d jointRestOffset(const BodyDimensions& body, int joint);
/** @brief The end-site offset of a leaf joint in its own frame (head centre, hand tip, toe), zero for a joint
with children. */
CV_EXPORTS Vec3d endSiteOffset(const BodyDimensions& body, int joint);

/** @brief World positions and orientations of every joint of a pose. */
struct CV_EXPORTS_W_SIMPLE BodyKinematics
{
    CV_PROP_RW std::vector<Vec3d> positions;     //!< JOINT_COUNT world joint centres
    CV_PROP_RW std::vector<Vec4d> orientations;  //!< JOINT_COUNT world_R_joint as [w, x, y, z]
    CV_PROP_RW std::vector<Vec3d> features;      //!< FEATURE_COUNT posing features, world frame
    /** The points held above the floor: all joint centres, the head centre, both hand tips, toes and heels
    (heel and toe at the sole). */
    CV_PROP_RW std::vector<Vec3d> floor_points;
};

//! @brief Forward kinematics: world joint positions, orientations and the 14 posing features of @p pose.
CV_EXPORTS_W BodyKinematics forwardKinematics(const BodyDimensions& body, const BodyPose& pose);
//! @brief The 14 posing features of @p pose in the world frame (FEATURE_COUNT, PosingFeature order).
CV_EXPORTS_W std::vector<Vec3d> posingFeatures(const BodyDimensions& body, const BodyPose& pose);
/** @brief The 14 posing features of the rest pose in the pelvis frame (root at the origin, identity
orientation). The trunk features (pelvis, head, hips, shoulders) form the rigid trunk of the trunk fitter. */
CV_EXPORTS_W std::vector<Vec3d> restPelvisFrameFeatures(const BodyDimensions& body);

//! @}

}  // namespace sportpose
}  // namespace cv

#endif
