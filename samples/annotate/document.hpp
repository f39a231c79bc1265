// This file is part of sportpose. The annotator's document: the scene being marked, edited only through
// Document so that every change can be undone and redone, and the scene queries the editor needs.
#ifndef SPORTPOSE_ANNOTATE_DOCUMENT_HPP
#define SPORTPOSE_ANNOTATE_DOCUMENT_HPP

#include <deque>
#include <set>
#include <string>

#include <opencv2/sportpose/scene.hpp>

namespace sportpose_annotate {

using cv::sportpose::Scene;

//! What kind of marked point a PointRef names.
enum PointKind
{
    POINT_NONE = 0,
    POINT_FLOOR_CORNER,  //!< corner `index` (0..3) of the floor key-frame at `frame`
    POINT_PLAYER,        //!< key-point `index` (a PosingFeature) of player `track` at `frame`
    POINT_BALL_IMAGE,    //!< the ball `track` at `frame`
    POINT_BALL_GROUND    //!< the floor point under ball `track` at `frame`
};

//! A marked point of the scene, by what it is (not by its position), so it survives undo and re-sorting.
struct PointRef
{
    PointKind kind = POINT_NONE;
    int track = -1;  //!< player or ball index; unused for floor corners
    int index = -1;  //!< corner or feature index
    int frame = 0;
    bool valid() const { return kind != POINT_NONE; }
    bool operator==(const PointRef& o) const
    {
        return kind == o.kind && track == o.track && index == o.index && frame == o.frame;
    }
};

/** @brief The scene being marked with an undo and a redo stack of whole-scene snapshots.

A scene is a few kilobytes even with hundreds of key-frames, so snapshots are simpler and safer than inverse
commands, and undo restores exactly what was there. An edit is begun with beginEdit() (one undo step); a drag
continues the same step with continueEdit() so that undo puts the point back where the drag started.
*/
class Document
{
public:
    explicit Document(const Scene& scene = Scene());

    const Scene& scene() const { return scene_; }
    //! Starts one undoable change and returns the scene to change.
    Scene& beginEdit();
    //! Continues the change begun last (a drag); a no-op for the undo stacks.
    Scene& continueEdit();
    bool undo();
    bool redo();
    bool canUndo() const { return !undo_.empty(); }
    bool canRedo() const { return !redo_.empty(); }
    //! Incremented by every change, undo and redo: what the live fit and the autosave watch.
    long revision() const { return revision_; }
    //! Whether there are changes not yet saved.
    bool dirty() const { return revision_ != saved_revision_; }
    void markSaved() { saved_revision_ = revision_; }

private:
    Scene scene_;
    std::deque<Scene> undo_, redo_;
    long revision_ = 0, saved_revision_ = 0;
};

// ---- queries and edits on a scene (free functions: they hold no state) ----

//! The floor key-frame at @p frame, or -1.
int floorKeyframeIndex(const Scene& scene, int frame);
//! The key-frame of player @p player at @p frame, or -1.
int playerKeyframeIndex(const Scene& scene, int player, int frame);
//! The key-frame of ball @p ball at @p frame, or -1.
int ballKeyframeIndex(const Scene& scene, int ball, int frame);
//! The key-frame of player @p player at @p frame, created empty (in frame order) when there is none.
cv::sportpose::ScenePlayerKeyframe& playerKeyframe(Scene& scene, int player, int frame);
//! The floor key-frame at @p frame, created with no corners (in frame order) when there is none.
cv::sportpose::SceneFloorKeyframe& floorKeyframe(Scene& scene, int frame);
//! The ball key-frame at @p frame, created (in frame order) when there is none.
cv::sportpose::SceneBallKeyframe& ballKeyframe(Scene& scene, int ball, int frame);
//! Every frame that is a key-frame of any track (floor, given camera, player, ball).
std::set<int> keyframeFrames(const Scene& scene);
//! Where a marked point is; false when it is not marked.
bool pointPosition(const Scene& scene, const PointRef& ref, cv::Point2d& position);
//! Moves (or marks) a point; creates the key-frame it belongs to when needed.
void setPointPosition(Scene& scene, const PointRef& ref, const cv::Point2d& position);
//! Unmarks a point (a player key-point becomes occluded, a ball's ground point is dropped, a floor corner
//! drops its whole floor key-frame since a floor needs all four); empty key-frames are removed.
void removePoint(Scene& scene, const PointRef& ref);
//! Every marked point at @p frame.
std::vector<PointRef> pointsAtFrame(const Scene& scene, int frame);
//! The marked point nearest @p position within @p radius pixels at @p frame (an invalid ref when none).
PointRef pointNear(const Scene& scene, int frame, const cv::Point2d& position, double radius);
//! A new id "p<n>" (or "ball<n>") not yet used by a player (ball).
std::string newPlayerId(const Scene& scene);
std::string newBallId(const Scene& scene);

}  // namespace sportpose_annotate

#endif
