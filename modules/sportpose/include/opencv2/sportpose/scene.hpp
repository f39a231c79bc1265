// This file is part of sportpose, a module in the style of OpenCV contrib.
#ifndef OPENCV_SPORTPOSE_SCENE_HPP
#define OPENCV_SPORTPOSE_SCENE_HPP

#include <opencv2/core.hpp>

#include <vector>

#include "opencv2/sportpose/body_model.hpp"
#include "opencv2/sportpose/camera.hpp"
#include "opencv2/sportpose/field_template.hpp"
#include "opencv2/sportpose/floor_features.hpp"

namespace cv {
namespace sportpose {

//! @addtogroup sportpose
//! @{

//! @brief A camera given by the user at a key-frame (`camera.keyframes`), used as it is.
struct CV_EXPORTS_W_SIMPLE SceneCameraKeyframe
{
    CV_PROP_RW int frame = 0;            //!< frame number
    CV_PROP_RW PinholeCamera camera;     //!< the camera at that frame
};

/** @brief What was marked on the floor at a key-frame: the four image corners c1..c4 of the floor rectangle,
and/or any floor features in view (points, points along lines and circles, in the rectangle's or the field
template's floor coordinates). */
struct CV_EXPORTS_W_SIMPLE SceneFloorKeyframe
{
    CV_PROP_RW int frame = 0;                 //!< frame number
    CV_PROP_RW std::vector<Point2d> corners;  //!< c1, c2, c3, c4 in order around the rectangle, pixels; or empty
    CV_PROP_RW FloorFeatures features;        //!< `points`, `lines` and `circles` marked (template names resolved)

    //! All the marks as features: the corners (as points of the rectangle of @p rectangle) and `features`.
    CV_WRAP FloorFeatures allFeatures(const Size2d& rectangle) const;
};

/** @brief What a user marked on one player at one key-frame. Every vector has FEATURE_COUNT entries in
PosingFeature order. */
struct CV_EXPORTS_W_SIMPLE ScenePlayerKeyframe
{
    CV_PROP_RW int frame = 0;                  //!< frame number
    CV_PROP_RW std::vector<Point2d> keypoints; //!< image positions (meaningful where `marked`)
    CV_PROP_RW std::vector<uchar> marked;      //!< 1 where the user marked the key-point, 0 where occluded
    /** +1: the joint is nearer the camera than its parent, -1: farther, 0: no hint. Only joints with a parent
    for depth hints may carry one: elbows (parent shoulder), wrists (elbow), knees (hip), ankles (knee). */
    CV_PROP_RW std::vector<int> depth_hints;
    CV_PROP_RW std::vector<uchar> contacts;    //!< 1 where the key-point touches the floor at this key-frame
    /** 1 where the user saw the joint at about its parent's depth (the third answer to "nearer or farther?": a
    bone seen at its full length), on the joints that may carry a depth hint; never together with a hint. The
    solver holds such a joint within PlayerFitter::Params::same_depth_tolerance of its parent's depth, which
    fixes the bone's length from its image. May be empty (nothing marked so). */
    CV_PROP_RW std::vector<uchar> same_depth;
    /** True when a tool put these key-points here and no one has confirmed them yet: carried from another
    key-frame by optical flow (propagateKeypoints(), `sportpose propose`) or read from a 2D detector
    (`sportpose import-keypoints`). The positions are as good as the tool's: the solver may weigh them as marks
    with a larger noise. The annotator shows them as proposals and clears the flag when the user accepts them. */
    CV_PROP_RW bool proposed = false;

    //! An empty key-frame: nothing marked.
    ScenePlayerKeyframe();
    //! The number of marked key-points.
    int markedCount() const;
    //! Whether the user marked @p feature at about its parent's depth (see same_depth).
    bool isSameDepth(int feature) const;
};

//! @brief One player: an id, an optional stature and the key-frames where the player was marked.
struct CV_EXPORTS_W_SIMPLE ScenePlayer
{
    CV_PROP_RW String id;                              //!< unique among the players
    CV_PROP_RW double stature = 0.0;                   //!< metres; 0 when unknown
    CV_PROP_RW std::vector<ScenePlayerKeyframe> keyframes;  //!< in frame order
};

//! @brief A ball marked at a key-frame: the ball itself and, optionally, the floor point under it.
struct CV_EXPORTS_W_SIMPLE SceneBallKeyframe
{
    CV_PROP_RW int frame = 0;        //!< frame number
    CV_PROP_RW Point2d image;        //!< the ball, pixels
    CV_PROP_RW bool has_ground = false;  //!< whether `ground` was marked; without it the ball lies on the floor
    CV_PROP_RW Point2d ground;       //!< the floor point under the ball, pixels
};

//! @brief One ball: an id and its key-frames.
struct CV_EXPORTS_W_SIMPLE SceneBall
{
    CV_PROP_RW String id;                              //!< unique among the balls
    CV_PROP_RW std::vector<SceneBallKeyframe> keyframes;  //!< in frame order
};

/** @brief What a user marked on a clip: the scene file of the command-line tool (`sportpose fit`).

Key-frames of the floor, of the given cameras, of each player and of each ball are independent frame sets,
each sorted by frame. Read with readScene(), which validates everything listed in the class members.
*/
struct CV_EXPORTS_W_SIMPLE Scene
{
    //! How the focal length may vary over the clip.
    enum Intrinsics
    {
        INTRINSICS_FIXED = 0,       //!< one focal for the whole clip, estimated jointly over the floor key-frames
        INTRINSICS_PER_KEYFRAME = 1 //!< one focal per floor key-frame (zoom)
    };
    //! How frames between key-frames are filled (`"interpolation"`; the values of KeyframeInterpolator::Mode).
    enum Interpolation
    {
        INTERPOLATION_LINEAR = 0,  //!< `"linear"` (default): positions linear, orientations SLERP (the paper's)
        INTERPOLATION_SMOOTH = 1   //!< `"smooth"`: positions Catmull–Rom, orientations squad, C1 in time
    };
    //! `camera_model` values besides the CameraModel ones.
    enum CameraModelChoice
    {
        /** none given: CAMERA_MODEL_PTZ when the floor is marked on two or more key-frames, else as
        CAMERA_MODEL_INDEPENDENT (sceneCameraModel()) */
        CAMERA_MODEL_DEFAULT = -1,
        /** `"independent"`: each floor key-frame its own camera, solved as before camera models existed (the
        corners alone as the rectangle), interpolated by KeyframeInterpolator; a player key-frame takes the nearest
        camera key-frame's camera */
        CAMERA_MODEL_INDEPENDENT = -2
    };

    CV_PROP_RW Size image_size;                    //!< pixels
    CV_PROP_RW double fps = 25.0;                  //!< frames per second
    CV_PROP_RW String video;                       //!< the video file, as written in the scene (may be empty)
    /** `video` as a path to open: relative to the scene file's folder (readScene(), or parseScene() given the
    file's name), as written when absolute; empty without `video`. */
    CV_PROP_RW String video_path;
    CV_PROP_RW Vec2i frame_range;                  //!< first and last frame, inclusive (see readScene())
    CV_PROP_RW int intrinsics = INTRINSICS_FIXED;  //!< an Intrinsics value
    /** `camera.model`: a CameraModel, or a CameraModelChoice (CAMERA_MODEL_DEFAULT when the scene gives none);
    sceneCameraModel() says which model the cameras are solved on. */
    CV_PROP_RW int camera_model = CAMERA_MODEL_DEFAULT;
    /** `pixel_aspect`: the width of a pixel over its height (the stream's sample aspect ratio, 16/15 for PAL
    720 x 576 at 4:3); the solved cameras have fy = pixel_aspect * fx. 1: square pixels. */
    CV_PROP_RW double pixel_aspect = 1.0;
    CV_PROP_RW int interpolation = INTERPOLATION_LINEAR;  //!< an Interpolation value
    CV_PROP_RW bool has_principal_point = false;   //!< whether `principal_point` was given
    CV_PROP_RW Point2d principal_point;            //!< pixels; the image centre when not given
    CV_PROP_RW double focal = 0.0;                 //!< > 0: the focal is fixed to this value, pixels
    CV_PROP_RW std::vector<SceneCameraKeyframe> camera_keyframes;  //!< cameras given by the user
    CV_PROP_RW Size2d rectangle;                   //!< floor rectangle |c1c2| x |c1c4|, metres (0 x 0: none)
    CV_PROP_RW String floor_template;              //!< `floor.template` as written (a field template file)
    CV_PROP_RW FieldTemplate field;                //!< that template, read (empty when none)
    CV_PROP_RW std::vector<SceneFloorKeyframe> floor_keyframes;    //!< marked floor rectangles
    CV_PROP_RW std::vector<ScenePlayer> players;   //!< the players
    CV_PROP_RW std::vector<SceneBall> balls;       //!< the balls
};

/** @brief Reads and validates a scene file (JSON; YAML when the name ends in .yml or .yaml).

Unknown fields are ignored. Every problem is reported as a cv::Exception whose message names the file, the
field (as a path such as `players[0].keyframes[2].keypoints.l_wrist`) and what is wrong: a missing or
non-positive `image_size`, a rectangle with a zero side, other than four corners, a NaN or a string where a
number belongs, an unknown key-point name, a repeated key-frame, a depth hint other than +-1, no camera source,
nothing to solve (no player and no ball), image coordinates far outside the image, and so on.
`frame_range` defaults to the first and last key-frame of any track.
@param path the scene file
*/
CV_EXPORTS_W Scene readScene(const String& path);

/** @brief Parses and validates a scene held in memory; see readScene().
@param text the file contents
@param yaml true for YAML, false for JSON
@param name the name to use in error messages (usually the file name)
*/
CV_EXPORTS_W Scene parseScene(const String& text, bool yaml, const String& name = "scene");

/** @brief A scene file's text as JSON, not validated: YAML converted, JSON parsed and written again.

For tools that edit a scene (`sportpose propose`, `sportpose import-keypoints`): they change the tree this gives
and keep every other field as it was, also the fields this version does not read. Throws a cv::Exception naming
@p name on a syntax error, as parseScene() does.
@param text the file contents
@param yaml true for YAML, false for JSON
@param name the name to use in error messages (usually the file name)
*/
CV_EXPORTS_W String sceneTextAsJson(const String& text, bool yaml, const String& name = "scene");

/** @brief Every frame that is a key-frame of any track of @p scene (floor, given camera, player, ball), sorted,
each once. */
CV_EXPORTS_W std::vector<int> sceneKeyframeFrames(const Scene& scene);

/** @brief The camera model @p scene's cameras are solved on: its `camera_model` when it names a CameraModel;
without one, CAMERA_MODEL_PTZ when the floor is marked on two or more key-frames (a broadcast camera on its head);
else Scene::CAMERA_MODEL_INDEPENDENT. */
CV_EXPORTS_W int sceneCameraModel(const Scene& scene);

/** @brief The parent of a key-point for depth hints (doc/formats.md): elbow -> shoulder, wrist -> elbow,
knee -> hip, ankle -> knee; -1 for a key-point that cannot carry a depth hint.
@param feature a PosingFeature */
CV_EXPORTS_W int depthHintParent(int feature);

//! @}

}  // namespace sportpose
}  // namespace cv

#endif
