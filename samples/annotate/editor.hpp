// This file is part of sportpose. The annotator's event handlers: mouse and key events (from the window or
// from a replay) turned into edits of the Document and into the editor's own state (frame, mode, selection).
#ifndef SPORTPOSE_ANNOTATE_EDITOR_HPP
#define SPORTPOSE_ANNOTATE_EDITOR_HPP

#include <string>

#include <opencv2/core.hpp>

#include "document.hpp"
#include "proposals.hpp"

namespace sportpose_annotate {

/** Key codes the editor understands: printable ASCII as itself, the rest below. The window's raw codes
(cv::waitKeyEx, GTK key values with modifier bits) are turned into these by normalizeKey(). */
enum Key
{
    KEY_TAB = '\t',
    KEY_ENTER = '\n',
    KEY_ESCAPE = 27,
    KEY_BACKSPACE = 8,
    KEY_DELETE = 127,
    KEY_LEFT = 0x110000,
    KEY_RIGHT,
    KEY_UP,
    KEY_DOWN,
    KEY_HOME,
    KEY_END,
    KEY_UNDO,  //!< Ctrl+Z
    KEY_REDO,  //!< Ctrl+Y, Ctrl+Shift+Z
    KEY_SAVE,  //!< Ctrl+S
    KEY_NONE = -1
};

//! The editor's key code of a raw cv::waitKeyEx() code (GTK), KEY_NONE for keys it ignores (a lone Shift).
int normalizeKey(int raw);
//! The key code of a name: one character ("f"), or "Left", "Right", "Up", "Down", "Home", "End", "Tab",
//! "Return", "Escape", "BackSpace", "Delete", "ctrl+z", "ctrl+y", "ctrl+s"; KEY_NONE for an unknown name.
int keyFromName(const std::string& name);

//! What a click does now.
enum Mode
{
    MODE_NAVIGATE = 0,  //!< select and drag points
    MODE_FLOOR,         //!< clicks place the floor corners c1..c4
    MODE_PLAYER,        //!< clicks place the current player's key-points in PosingFeature order
    MODE_BALL,          //!< clicks place the ball, then the floor point under it
    MODE_LINE,          //!< clicks place points along a line of the field template (j/k: which line)
    MODE_TEXT           //!< typing a number (the rectangle size, a stature)
};

/** @brief The event handlers of the annotator.

Mouse events take cv::EVENT_* and cv::EVENT_FLAG_* values with coordinates in image pixels (highgui's mouse
callback already maps a scaled window back to the image). Every change to the scene goes through the Document,
so it can be undone; the frame, mode, cursor and selection are the editor's own and are not undone.
*/
class Editor
{
public:
    Editor(Document& document, int frame_count, cv::Size image_size);

    void handleMouse(int event, int x, int y, int flags);
    void handleKey(int key);

    int frame() const { return frame_; }
    void setFrame(int frame);
    int frameCount() const { return frame_count_; }
    Mode mode() const { return mode_; }
    //! The player being marked (index into Scene::players), -1 when there is none.
    int currentPlayer() const { return player_; }
    int currentBall() const { return ball_; }
    //! In MODE_PLAYER: the key-point (PosingFeature) the next click places.
    int cursor() const { return cursor_; }
    //! In MODE_FLOOR: the corner the next click places (0..3); in MODE_BALL: 0 the ball, 1 its ground point.
    int step() const { return step_; }
    //! In MODE_LINE: the field template line (index into Scene::field.lines) the clicks are on.
    int templateLine() const { return template_line_; }
    const PointRef& selection() const { return selection_; }
    const std::string& textBuffer() const { return text_; }
    //! What the current mode asks for, one line ("click l_knee (5/14); s: occluded, Esc: stop").
    std::string prompt() const;
    //! The last message for the user (an action done, a refusal); empty when none.
    const std::string& status() const { return status_; }
    void setStatus(const std::string& message) { status_ = message; }
    bool helpVisible() const { return help_; }
    bool quitRequested() const { return quit_; }
    //! True once after a save was asked for (key w or Ctrl+S); the caller saves.
    bool takeSaveRequest();
    /** The proposals of the current frame (owned by the session, recomputed after every event; may be null).
    Enter accepts the current player's (all its points, or its proposed key-frame of this frame) as marks, then
    asks for the points the tracker lost; a drag on one corrects it (the player's proposal becomes a proposed
    key-frame, which Enter accepts). */
    void setProposals(const std::vector<Proposal>* proposals) { proposals_ = proposals; }
    //! The proposals of the current frame (empty when there are none or they are of another frame).
    std::vector<Proposal> currentProposals() const;
    /** The floor proposal of the current frame (owned by the session; may be null). In MODE_FLOOR before the first
    corner, Enter accepts it: the frame becomes a floor key-frame with those marks, which drags then correct. */
    void setFloorProposal(const FloorProposal* proposal) { floor_proposal_ = proposal; }
    //! Whether a floor proposal is wanted: in MODE_FLOOR, no corner clicked yet, on a frame with no floor marks.
    bool wantsFloorProposal() const;
    //! The floor proposal of the current frame, or null (none, or of another frame, or not wanted now).
    const FloorProposal* currentFloorProposal() const;
    //! In MODE_PLAYER after accepting proposals: only the points the tracker lost are asked for.
    bool fillingLostPoints() const { return !fill_.empty(); }
    //! How near (image pixels) a click must be to a point to pick it.
    void setPickRadius(double radius) { pick_radius_ = radius; }
    double pickRadius() const { return pick_radius_; }
    const Document& document() const { return doc_; }

private:
    void key(int key);
    void textKey(int key);
    void commitText();
    void click(const cv::Point2d& p);
    void startPlayer(bool add_new);
    void startBall(bool add_new);
    void stopMarking();
    void startLines();
    bool lineKey(int key);
    void lineClick(Scene& scene, const cv::Point2d& p);
    int currentLine() const;
    void cycleHint();
    void toggleContact();
    void jumpKeyframe(int direction);
    void acceptProposals();
    void acceptFloorProposal();
    void advanceCursor();
    bool proposalNear(const cv::Point2d& p, Proposal& proposal, int& feature) const;
    cv::Point2d clampToImage(int x, int y) const;

    Document& doc_;
    int frame_count_;
    cv::Size image_size_;
    int frame_ = 0;
    Mode mode_ = MODE_NAVIGATE;
    Mode text_return_ = MODE_NAVIGATE;
    enum TextPurpose { TEXT_RECTANGLE, TEXT_STATURE } text_purpose_ = TEXT_RECTANGLE;
    std::string text_;
    int player_ = -1, ball_ = -1, cursor_ = 0, step_ = 0;
    int template_line_ = 0;  //!< MODE_LINE: which template line the current line is
    int line_ = -1;          //!< MODE_LINE: the current line (index into the floor key-frame's lines), -1: none yet
    PointRef selection_;
    bool dragging_ = false, drag_moved_ = false;
    double pick_radius_ = 10;
    const std::vector<Proposal>* proposals_ = nullptr;
    const FloorProposal* floor_proposal_ = nullptr;
    bool proposal_drag_ = false;  // the drag began on a proposal, not yet in the document
    Proposal dragged_;
    std::vector<int> fill_;       // the features still to mark after an accept (the lost ones), in order
    std::string status_;
    bool help_ = false, quit_ = false, quit_armed_ = false, save_ = false;
};

}  // namespace sportpose_annotate

#endif
