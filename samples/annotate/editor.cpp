// This file is part of sportpose. The annotator's event handlers (see editor.hpp).
#include "editor.hpp"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <sstream>

#include <opencv2/highgui.hpp>
#include <opencv2/sportpose/body_model.hpp>

namespace sportpose_annotate {

using namespace cv::sportpose;

int normalizeKey(int raw)
{
    if (raw < 0)
        return KEY_NONE;
    // GTK (OpenCV 4.6 window_gtk.cpp): the key value in the low 16 bits, the modifier state from bit 16 on.
    const int code = raw & 0xffff;
    const bool ctrl = (raw >> 16) & 0x4;
    const bool shift = (raw >> 16) & 0x1;
    switch (code)
    {
    case 0xff51: return KEY_LEFT;
    case 0xff52: return KEY_UP;
    case 0xff53: return KEY_RIGHT;
    case 0xff54: return KEY_DOWN;
    case 0xff50: return KEY_HOME;
    case 0xff57: return KEY_END;
    case 0xff09: case 0xfe20: case '\t': return KEY_TAB;  // Tab, Shift+Tab (ISO_Left_Tab)
    case 0xff0d: case 0xff8d: case '\r': case '\n': return KEY_ENTER;
    case 0xff1b: case 27: return KEY_ESCAPE;
    case 0xff08: case 8: return KEY_BACKSPACE;
    case 0xffff: case 127: return KEY_DELETE;
    default: break;
    }
    if (code >= 0xff00)
        return KEY_NONE;  // modifiers alone, function keys
    if (ctrl)
    {
        const int c = std::tolower(code);
        if (c == 'z' || c == 26)
            return shift ? KEY_REDO : KEY_UNDO;
        if (c == 'y' || c == 25)
            return KEY_REDO;
        if (c == 's' || c == 19)
            return KEY_SAVE;
        return KEY_NONE;
    }
    if (code == 26)
        return KEY_UNDO;  // some back-ends send the control character itself
    if (code == 25)
        return KEY_REDO;
    if (code == 19)
        return KEY_SAVE;
    return code < 0x80 ? code : KEY_NONE;
}

int keyFromName(const std::string& name)
{
    if (name.size() == 1)
        return static_cast<unsigned char>(name[0]);
    static const struct { const char* name; int key; } names[] = {
        {"Left", KEY_LEFT}, {"Right", KEY_RIGHT}, {"Up", KEY_UP}, {"Down", KEY_DOWN}, {"Home", KEY_HOME},
        {"End", KEY_END}, {"Tab", KEY_TAB}, {"Return", KEY_ENTER}, {"Enter", KEY_ENTER}, {"Escape", KEY_ESCAPE},
        {"BackSpace", KEY_BACKSPACE}, {"Delete", KEY_DELETE}, {"space", ' '}, {"ctrl+z", KEY_UNDO},
        {"ctrl+y", KEY_REDO}, {"ctrl+shift+z", KEY_REDO}, {"ctrl+s", KEY_SAVE}};
    for (const auto& n : names)
        if (name == n.name)
            return n.key;
    return KEY_NONE;
}

Editor::Editor(Document& document, int frame_count, cv::Size image_size)
    : doc_(document), frame_count_(std::max(1, frame_count)), image_size_(image_size)
{
    if (!doc_.scene().players.empty())
        player_ = 0;
    if (!doc_.scene().balls.empty())
        ball_ = 0;
}

void Editor::setFrame(int frame)
{
    frame = std::max(0, std::min(frame_count_ - 1, frame));
    if (frame == frame_)
        return;
    frame_ = frame;
    if (!dragging_)
        selection_ = PointRef();
    // Marking goes on at the new frame: the player's next unmarked key-point there.
    if (mode_ == MODE_PLAYER)
        startPlayer(false);
    else if (mode_ == MODE_FLOOR)
        step_ = 0;
    else if (mode_ == MODE_BALL)
        step_ = 0;
    else if (mode_ == MODE_LINE)
        line_ = -1;
}

bool Editor::takeSaveRequest()
{
    const bool s = save_;
    save_ = false;
    return s;
}

cv::Point2d Editor::clampToImage(int x, int y) const
{
    // The scene reader refuses marks far outside the image; a drag past the border stops at it.
    return cv::Point2d(std::max(0, std::min(image_size_.width - 1, x)),
                       std::max(0, std::min(image_size_.height - 1, y)));
}

std::string Editor::prompt() const
{
    const Scene& s = doc_.scene();
    std::ostringstream o;
    switch (mode_)
    {
    case MODE_FLOOR:
        o << "floor: click corner c" << step_ + 1 << " of 4 (in order around the rectangle); ";
        if (const FloorProposal* proposal = currentFloorProposal())
            o << "Enter: accept the floor carried from frame " << proposal->from << " (hollow); ";
        else if (wantsFloorProposal() && floor_proposal_ && floor_proposal_->frame == frame_ &&
                 !floor_proposal_->why_not.empty())
            o << "(nothing proposed: " << floor_proposal_->why_not << ") ";
        o << "Esc: stop";
        break;
    case MODE_PLAYER:
        o << "player " << s.players[player_].id << ": click " << posingFeatureName(cursor_) << " (" << cursor_ + 1
          << "/14); s: occluded, BackSpace: back, h: hint, c: contact, Esc: stop";
        break;
    case MODE_LINE: {
        const int l = currentLine();
        const int kf = floorKeyframeIndex(s, frame_);
        const size_t n = l >= 0 ? s.floor_keyframes[kf].features.lines[l].image.size() : 0;
        o << "line " << s.field.lines[template_line_].name << " (j/k: which template line): click points along it ("
          << n << " so far); Enter: next line, BackSpace: drop the last, Esc: stop";
        break;
    }
    case MODE_BALL:
        if (step_ == 0)
            o << s.balls[ball_].id << ": click the ball; Esc: stop";
        else
            o << s.balls[ball_].id << ": click the floor point under it; s: it lies on the floor";
        break;
    case MODE_TEXT:
        o << (text_purpose_ == TEXT_RECTANGLE ? "rectangle size |c1c2| |c1c4| in metres: "
                                              : "stature in metres (empty: unknown): ")
          << text_ << "_   (Enter: done, Esc: cancel)";
        break;
    default:
    {
        const std::vector<Proposal> proposals = currentProposals();
        bool proposed = !proposals.empty();
        for (const ScenePlayer& player : s.players)
            for (const ScenePlayerKeyframe& k : player.keyframes)
                proposed = proposed || (k.frame == frame_ && k.proposed);
        if (proposed)
            o << "proposed (hollow): Enter accepts the current player's, drag one to correct it, ? = lost by the "
                 "tracker; Tab: next player";
        else
            o << "f: floor  g: lines  p/a: mark/add player  b/l: mark/add ball  drag: move  u/y: undo/redo  w: save  "
                 "?: help";
        break;
    }
    }
    return o.str();
}

void Editor::handleMouse(int event, int x, int y, int flags)
{
    const cv::Point2d p = clampToImage(x, y);
    if (event == cv::EVENT_LBUTTONDOWN)
    {
        if (mode_ == MODE_TEXT)
            return;
        if (mode_ != MODE_NAVIGATE)
        {
            click(p);
            return;
        }
        selection_ = pointNear(doc_.scene(), frame_, p, pick_radius_);
        proposal_drag_ = false;
        int feature = -1;
        if (!selection_.valid() && proposalNear(p, dragged_, feature))
        {
            proposal_drag_ = true;
            selection_ = {POINT_PLAYER, dragged_.player, feature, frame_};
        }
        dragging_ = selection_.valid();
        drag_moved_ = false;
        if (selection_.valid())
            status_.clear();
        return;
    }
    if (event == cv::EVENT_MOUSEMOVE && dragging_ && (flags & cv::EVENT_FLAG_LBUTTON))
    {
        // The first move of a drag is one undo step; the following ones continue it.
        Scene& scene = drag_moved_ ? doc_.continueEdit() : doc_.beginEdit();
        if (proposal_drag_ && !drag_moved_)
        {
            // Correcting one proposed point: the player's proposal becomes a proposed key-frame, this point moved.
            ScenePlayerKeyframe& kf = playerKeyframe(scene, dragged_.player, frame_);
            for (int f = 0; f < FEATURE_COUNT; ++f)
                if (dragged_.state[f] == PROPOSAL_TRACKED || dragged_.state[f] == PROPOSAL_FITTED)
                {
                    kf.keypoints[f] = dragged_.points[f];
                    kf.marked[f] = 1;
                }
            kf.proposed = true;
        }
        setPointPosition(scene, selection_, p);
        drag_moved_ = true;
        return;
    }
    if (event == cv::EVENT_LBUTTONUP && dragging_)
    {
        if (drag_moved_)
            setPointPosition(doc_.continueEdit(), selection_, p);
        else if (proposal_drag_)
            selection_ = PointRef();  // a click on a proposal selects nothing: it is not a mark yet
        dragging_ = false;
        proposal_drag_ = false;
    }
}

void Editor::click(const cv::Point2d& p)
{
    Scene& scene = doc_.beginEdit();
    switch (mode_)
    {
    case MODE_LINE:
        lineClick(scene, p);
        break;
    case MODE_FLOOR: {
        SceneFloorKeyframe& kf = floorKeyframe(scene, frame_);
        if (step_ == 0)
            kf.corners.clear();  // marking the floor again at this frame starts over
        kf.corners.resize(step_);
        kf.corners.push_back(p);
        selection_ = {POINT_FLOOR_CORNER, -1, step_, frame_};
        if (++step_ == 4)
        {
            if (scene.rectangle.width > 0 && scene.rectangle.height > 0)
            {
                mode_ = MODE_NAVIGATE;
                status_ = "floor marked at frame " + std::to_string(frame_);
            }
            else
            {
                mode_ = MODE_TEXT;
                text_return_ = MODE_NAVIGATE;
                text_purpose_ = TEXT_RECTANGLE;
                text_.clear();
            }
        }
        break;
    }
    case MODE_PLAYER:
        selection_ = {POINT_PLAYER, player_, cursor_, frame_};
        setPointPosition(scene, selection_, p);
        advanceCursor();
        if (cursor_ >= FEATURE_COUNT)
        {
            mode_ = MODE_NAVIGATE;
            fill_.clear();
            status_ = "player " + scene.players[player_].id + " marked at frame " + std::to_string(frame_) + ": " +
                      std::to_string(scene.players[player_].keyframes[playerKeyframeIndex(scene, player_, frame_)]
                                         .markedCount()) + " of 14 key-points";
        }
        break;
    case MODE_BALL:
        selection_ = {step_ == 0 ? POINT_BALL_IMAGE : POINT_BALL_GROUND, ball_, 0, frame_};
        setPointPosition(scene, selection_, p);
        if (step_ == 0)
        {
            ballKeyframe(scene, ball_, frame_).has_ground = false;
            step_ = 1;
        }
        else
        {
            mode_ = MODE_NAVIGATE;
            status_ = scene.balls[ball_].id + " marked at frame " + std::to_string(frame_);
        }
        break;
    default:
        break;
    }
}

void Editor::startPlayer(bool add_new)
{
    if (add_new || doc_.scene().players.empty())
    {
        Scene& scene = doc_.beginEdit();
        ScenePlayer player;
        player.id = newPlayerId(scene);
        scene.players.push_back(player);
        player_ = static_cast<int>(scene.players.size()) - 1;
        status_ = "added player " + player.id;
    }
    if (player_ < 0)
        player_ = 0;
    fill_.clear();
    // Go on with the first key-point not marked yet at this frame (all 14 marked: start over at pelvis).
    cursor_ = 0;
    const int k = playerKeyframeIndex(doc_.scene(), player_, frame_);
    if (k >= 0)
    {
        const ScenePlayerKeyframe& kf = doc_.scene().players[player_].keyframes[k];
        while (cursor_ < FEATURE_COUNT && kf.marked[cursor_])
            ++cursor_;
        if (cursor_ == FEATURE_COUNT)
            cursor_ = 0;
    }
    mode_ = MODE_PLAYER;
}

void Editor::startBall(bool add_new)
{
    if (add_new || doc_.scene().balls.empty())
    {
        Scene& scene = doc_.beginEdit();
        SceneBall ball;
        ball.id = newBallId(scene);
        scene.balls.push_back(ball);
        ball_ = static_cast<int>(scene.balls.size()) - 1;
        status_ = "added " + ball.id;
    }
    if (ball_ < 0)
        ball_ = 0;
    step_ = 0;
    mode_ = MODE_BALL;
}

void Editor::stopMarking()
{
    mode_ = MODE_NAVIGATE;
    step_ = 0;
    fill_.clear();
    line_ = -1;
}

void Editor::advanceCursor()
{
    if (fill_.empty())
    {
        ++cursor_;
        return;
    }
    // After an accept only the lost points are asked for, in order.
    auto it = std::upper_bound(fill_.begin(), fill_.end(), cursor_);
    cursor_ = it == fill_.end() ? static_cast<int>(FEATURE_COUNT) : *it;
}

bool Editor::wantsFloorProposal() const
{
    return mode_ == MODE_FLOOR && step_ == 0 && floorKeyframeIndex(doc_.scene(), frame_) < 0;
}

const FloorProposal* Editor::currentFloorProposal() const
{
    if (!wantsFloorProposal() || !floor_proposal_ || floor_proposal_->frame != frame_ || !floor_proposal_->valid())
        return nullptr;
    return floor_proposal_;
}

void Editor::acceptFloorProposal()
{
    const FloorProposal* proposal = currentFloorProposal();
    if (!proposal)
    {
        status_ = "no floor proposed here: click the corners";
        return;
    }
    Scene& scene = doc_.beginEdit();
    SceneFloorKeyframe& kf = floorKeyframe(scene, frame_);
    kf = proposal->marks;
    kf.frame = frame_;
    mode_ = MODE_NAVIGATE;
    status_ = "floor carried from frame " + std::to_string(proposal->from) + " accepted at frame " +
              std::to_string(frame_) + " (drag a point to correct it)";
}

std::vector<Proposal> Editor::currentProposals() const
{
    std::vector<Proposal> out;
    if (proposals_)
        for (const Proposal& p : *proposals_)
            if (p.frame == frame_ && playerKeyframeIndex(doc_.scene(), p.player, frame_) < 0)
                out.push_back(p);
    return out;
}

bool Editor::proposalNear(const cv::Point2d& p, Proposal& proposal, int& feature) const
{
    double best = pick_radius_;
    bool found = false;
    for (const Proposal& candidate : currentProposals())
        for (int f = 0; f < FEATURE_COUNT; ++f)
        {
            if (candidate.state[f] == PROPOSAL_NONE)
                continue;
            const double d = cv::norm(candidate.points[f] - p);
            if (d <= best)
            {
                best = d;
                proposal = candidate;
                feature = f;
                found = true;
            }
        }
    return found;
}

void Editor::acceptProposals()
{
    // The current player's: another player on this frame may be hidden, and is accepted after Tab.
    std::vector<Proposal> proposals;
    for (const Proposal& p : currentProposals())
        if (p.player == player_)
            proposals.push_back(p);
    std::vector<int> proposed_keyframes;
    const int k = playerKeyframeIndex(doc_.scene(), player_, frame_);
    if (k >= 0 && doc_.scene().players[player_].keyframes[k].proposed)
        proposed_keyframes.push_back(player_);
    if (proposals.empty() && proposed_keyframes.empty())
    {
        status_ = player_ < 0 ? std::string("no player yet (a adds one)")
                              : "nothing proposed for " + doc_.scene().players[player_].id +
                                    " here (proposals come from its marked key-frames; Tab: next player)";
        return;
    }
    Scene& scene = doc_.beginEdit();
    int first_lost_player = -1;
    std::vector<int> lost;
    std::string names;
    for (const Proposal& proposal : proposals)
    {
        ScenePlayerKeyframe& kf = playerKeyframe(scene, proposal.player, frame_);
        std::vector<int> lost_here;
        for (int f = 0; f < FEATURE_COUNT; ++f)
        {
            if (proposal.state[f] == PROPOSAL_TRACKED || proposal.state[f] == PROPOSAL_FITTED)
            {
                kf.keypoints[f] = proposal.points[f];
                kf.marked[f] = 1;
            }
            else if (proposal.state[f] == PROPOSAL_LOST)
                lost_here.push_back(f);
        }
        if (kf.markedCount() == 0)
            scene.players[proposal.player].keyframes.erase(scene.players[proposal.player].keyframes.begin() +
                                                           playerKeyframeIndex(scene, proposal.player, frame_));
        if (!lost_here.empty() && first_lost_player < 0)
        {
            first_lost_player = proposal.player;
            lost = lost_here;
        }
        names += (names.empty() ? "" : ", ") + scene.players[proposal.player].id;
    }
    for (int p : proposed_keyframes)
    {
        ScenePlayerKeyframe& kf = scene.players[p].keyframes[playerKeyframeIndex(scene, p, frame_)];
        kf.proposed = false;
        names += (names.empty() ? "" : ", ") + scene.players[p].id;
        // Its unmarked points are asked for: those the tracker lost when a drag made it from a proposal here,
        // else every one (a key-frame proposed by a tool does not say which it lost).
        std::vector<int> lost_here;
        const bool from_drag = dragged_.player == p && dragged_.frame == frame_;
        for (int f = 0; f < FEATURE_COUNT; ++f)
            if (!kf.marked[f] && (!from_drag || dragged_.state[f] == PROPOSAL_LOST))
                lost_here.push_back(f);
        if (!lost_here.empty() && first_lost_player < 0)
        {
            first_lost_player = p;
            lost = lost_here;
        }
    }
    status_ = "accepted the proposals of " + names;
    if (first_lost_player >= 0)
    {
        // The points the tracker lost are asked for at once: a click each, s when it is hidden.
        player_ = first_lost_player;
        mode_ = MODE_PLAYER;
        fill_ = lost;
        cursor_ = fill_.front();
        status_ += "; now the " + std::to_string(lost.size()) + " point(s) it lost";
    }
}

void Editor::startLines()
{
    if (doc_.scene().field.lines.empty())
    {
        status_ = "no field template to pick lines from: start with --template FILE (samples/data/fields/)";
        return;
    }
    mode_ = MODE_LINE;
    line_ = -1;
    template_line_ = std::min(template_line_, static_cast<int>(doc_.scene().field.lines.size()) - 1);
}

// The line being marked at this frame, or -1 (none yet, or undone away).
int Editor::currentLine() const
{
    const Scene& s = doc_.scene();
    const int kf = floorKeyframeIndex(s, frame_);
    if (line_ < 0 || kf < 0 || line_ >= static_cast<int>(s.floor_keyframes[kf].features.lines.size()))
        return -1;
    return line_;
}

void Editor::lineClick(Scene& scene, const cv::Point2d& p)
{
    SceneFloorKeyframe& kf = floorKeyframe(scene, frame_);
    if (currentLine() < 0)
    {
        const cv::sportpose::FieldLine& t = scene.field.lines[template_line_];
        kf.features.lines.push_back(cv::sportpose::FloorLineFeature{t.a, t.b, {}, t.name});
        line_ = static_cast<int>(kf.features.lines.size()) - 1;
    }
    kf.features.lines[line_].image.push_back(p);
}

// The keys of MODE_LINE; false for a key it leaves to the others.
bool Editor::lineKey(int k)
{
    const Scene& s = doc_.scene();
    const int n = static_cast<int>(s.field.lines.size());
    switch (k)
    {
    case 'j':
    case 'k': {
        // Which template line the points are on: the current line, or the next one started.
        template_line_ = (template_line_ + (k == 'k' ? 1 : n - 1)) % n;
        const cv::sportpose::FieldLine& t = s.field.lines[template_line_];
        const int l = currentLine();
        if (l >= 0)
        {
            Scene& edit = doc_.beginEdit();
            cv::sportpose::FloorLineFeature& line = edit.floor_keyframes[floorKeyframeIndex(edit, frame_)].features.lines[l];
            line.name = t.name;
            line.floor_a = t.a;
            line.floor_b = t.b;
        }
        status_ = "template line " + t.name;
        return true;
    }
    case KEY_ENTER: {
        const int l = currentLine();
        if (l >= 0)
        {
            const int kf = floorKeyframeIndex(s, frame_);
            status_ = s.floor_keyframes[kf].features.lines[l].name + ": " +
                      std::to_string(s.floor_keyframes[kf].features.lines[l].image.size()) + " points";
        }
        line_ = -1;
        return true;
    }
    case KEY_BACKSPACE: {
        const int l = currentLine();
        if (l < 0)
            return true;
        Scene& edit = doc_.beginEdit();
        const int kf = floorKeyframeIndex(edit, frame_);
        std::vector<cv::Point2d>& image = edit.floor_keyframes[kf].features.lines[l].image;
        image.pop_back();
        if (image.empty())
        {
            edit.floor_keyframes[kf].features.lines.erase(edit.floor_keyframes[kf].features.lines.begin() + l);
            line_ = -1;
            const SceneFloorKeyframe& f = edit.floor_keyframes[kf];
            if (f.corners.empty() && f.features.markCount() == 0)
                edit.floor_keyframes.erase(edit.floor_keyframes.begin() + kf);
        }
        return true;
    }
    default:
        return false;
    }
}

void Editor::cycleHint()
{
    if (selection_.kind != POINT_PLAYER)
    {
        status_ = "select a player's key-point first (click it) to give it a depth hint";
        return;
    }
    const std::string name = posingFeatureName(selection_.index);
    const int parent = depthHintParent(selection_.index);
    if (parent < 0)
    {
        status_ = name + " has no parent to be nearer or farther than (hints go on elbows, wrists, knees, ankles)";
        return;
    }
    Scene& scene = doc_.beginEdit();
    ScenePlayerKeyframe& kf = playerKeyframe(scene, selection_.track, selection_.frame);
    kf.same_depth.resize(FEATURE_COUNT, 0);
    int& hint = kf.depth_hints[selection_.index];
    uchar& same = kf.same_depth[selection_.index];
    // none -> nearer -> farther -> at the same depth -> none
    if (same)
        same = 0;
    else if (hint == -1)
        hint = 0, same = 1;
    else
        hint = hint == 0 ? 1 : -1;
    status_ = name + (hint == 1    ? ": nearer the camera than " + posingFeatureName(parent)
                      : hint == -1 ? ": farther from the camera than " + posingFeatureName(parent)
                      : same       ? ": at the same depth as " + posingFeatureName(parent) + " (seen at full length)"
                                   : std::string(": no depth hint"));
}

void Editor::toggleContact()
{
    if (selection_.kind != POINT_PLAYER)
    {
        status_ = "select a player's key-point first (click it) to mark a floor contact";
        return;
    }
    Scene& scene = doc_.beginEdit();
    uchar& contact = playerKeyframe(scene, selection_.track, selection_.frame).contacts[selection_.index];
    contact = contact ? 0 : 1;
    status_ = posingFeatureName(selection_.index) + (contact ? " touches the floor" : ": no floor contact");
}

void Editor::jumpKeyframe(int direction)
{
    const std::set<int> frames = keyframeFrames(doc_.scene());
    if (direction > 0)
    {
        auto it = frames.upper_bound(frame_);
        if (it != frames.end())
            setFrame(*it);
        else
            status_ = "no key-frame after this one";
    }
    else
    {
        auto it = frames.lower_bound(frame_);
        if (it != frames.begin())
            setFrame(*std::prev(it));
        else
            status_ = "no key-frame before this one";
    }
}

void Editor::handleKey(int k)
{
    if (k == KEY_NONE)
        return;
    if (mode_ == MODE_TEXT)
    {
        textKey(k);
        return;
    }
    if (k != 'q' && k != KEY_ESCAPE)
        quit_armed_ = false;
    key(k);
}

void Editor::textKey(int k)
{
    if (k == KEY_ENTER)
        commitText();
    else if (k == KEY_ESCAPE)
    {
        mode_ = text_return_;
        status_ = "cancelled";
    }
    else if (k == KEY_BACKSPACE)
    {
        if (!text_.empty())
            text_.pop_back();
    }
    else if (k < 0x80 && (std::isdigit(k) || k == '.' || k == ' ' || k == 'x' || k == ','))
        text_.push_back(static_cast<char>(k));
}

void Editor::commitText()
{
    std::string t = text_;
    std::replace(t.begin(), t.end(), 'x', ' ');
    std::replace(t.begin(), t.end(), ',', ' ');
    std::istringstream in(t);
    std::vector<double> values;
    double v;
    while (in >> v)
        values.push_back(v);
    const bool clean = in.eof();
    if (text_purpose_ == TEXT_RECTANGLE)
    {
        if (!clean || values.size() != 2 || !(values[0] > 0) || !(values[1] > 0))
        {
            status_ = "the rectangle size is two positive numbers in metres, e.g. 40 20";
            return;
        }
        doc_.beginEdit().rectangle = cv::Size2d(values[0], values[1]);
        status_ = "floor rectangle " + cv::format("%g x %g m", values[0], values[1]);
    }
    else
    {
        if (!clean || values.size() > 1 || (values.size() == 1 && !(values[0] >= 0.3 && values[0] <= 3.0)))
        {
            status_ = "a stature is one number in metres between 0.3 and 3 (empty: unknown)";
            return;
        }
        ScenePlayer& player = doc_.beginEdit().players[player_];
        player.stature = values.empty() ? 0.0 : values[0];
        status_ = "player " + player.id + (values.empty() ? ": stature unknown" : cv::format(": stature %g m", values[0]));
    }
    mode_ = text_return_;
}

void Editor::key(int k)
{
    if (mode_ == MODE_LINE && lineKey(k))
        return;
    switch (k)
    {
    case KEY_RIGHT: case '.': setFrame(frame_ + 1); return;
    case KEY_LEFT: case ',': setFrame(frame_ - 1); return;
    case KEY_UP: setFrame(frame_ + 10); return;
    case KEY_DOWN: setFrame(frame_ - 10); return;
    case KEY_HOME: setFrame(0); return;
    case KEY_END: setFrame(frame_count_ - 1); return;
    case ']': jumpKeyframe(+1); return;
    case '[': jumpKeyframe(-1); return;
    case 'u': case KEY_UNDO:
        if (!doc_.undo())
            status_ = "nothing to undo";
        else
        {
            status_ = "undone";
            if (mode_ == MODE_PLAYER)
            {
                // Back to the key-point the undone click placed: the nearest unmarked one before the cursor.
                const int kf = playerKeyframeIndex(doc_.scene(), player_, frame_);
                for (int f = std::min(cursor_, static_cast<int>(FEATURE_COUNT)) - 1; f >= 0; --f)
                    if (kf < 0 || !doc_.scene().players[player_].keyframes[kf].marked[f])
                    {
                        cursor_ = f;
                        break;
                    }
            }
            if (mode_ == MODE_FLOOR && step_ > 0)
                --step_;
            if (mode_ == MODE_BALL && step_ > 0)
                --step_;
            if (player_ >= static_cast<int>(doc_.scene().players.size()))
            {
                player_ = static_cast<int>(doc_.scene().players.size()) - 1;
                if (mode_ == MODE_PLAYER)
                    stopMarking();
            }
            if (ball_ >= static_cast<int>(doc_.scene().balls.size()))
            {
                ball_ = static_cast<int>(doc_.scene().balls.size()) - 1;
                if (mode_ == MODE_BALL)
                    stopMarking();
            }
            cv::Point2d unused;
            if (!pointPosition(doc_.scene(), selection_, unused))
                selection_ = PointRef();
        }
        return;
    case 'y': case KEY_REDO:
        if (!doc_.redo())
            status_ = "nothing to redo";
        else
            status_ = "redone";
        if (player_ < 0 && !doc_.scene().players.empty())
            player_ = 0;
        if (ball_ < 0 && !doc_.scene().balls.empty())
            ball_ = 0;
        return;
    case 'w': case KEY_SAVE: save_ = true; return;
    case '?': help_ = !help_; return;
    default: break;
    }

    if (k == KEY_ESCAPE && mode_ != MODE_NAVIGATE)
    {
        stopMarking();
        status_ = "stopped marking";
        return;
    }
    if (k == 'q' || k == KEY_ESCAPE)
    {
        if (doc_.dirty() && !quit_armed_)
        {
            quit_armed_ = true;
            status_ = "unsaved changes: press q again to quit without saving, w to save";
            return;
        }
        quit_ = true;
        return;
    }

    switch (k)
    {
    case 'f':
        mode_ = MODE_FLOOR;
        step_ = 0;
        return;
    case 'g': startLines(); return;
    case 'p': startPlayer(false); return;
    case 'P': case 'a': startPlayer(true); return;  // 'a' too: a Qt highgui delivers Shift+p as p
    case 'b': startBall(false); return;
    case 'B': case 'l': startBall(true); return;
    case KEY_TAB:
        if (doc_.scene().players.empty())
        {
            status_ = "no player yet (a adds one)";
            return;
        }
        player_ = (player_ + 1) % static_cast<int>(doc_.scene().players.size());
        status_ = "current player " + doc_.scene().players[player_].id;
        if (mode_ == MODE_PLAYER)
            startPlayer(false);
        return;
    case 'n':
        if (doc_.scene().balls.empty())
        {
            status_ = "no ball yet (l adds one)";
            return;
        }
        ball_ = (ball_ + 1) % static_cast<int>(doc_.scene().balls.size());
        status_ = "current ball " + doc_.scene().balls[ball_].id;
        return;
    case 's':
        if (mode_ == MODE_PLAYER)
        {
            // Occluded: leave it unmarked (and unmark it if it was marked before).
            if (playerKeyframeIndex(doc_.scene(), player_, frame_) >= 0)
            {
                const PointRef ref{POINT_PLAYER, player_, cursor_, frame_};
                cv::Point2d unused;
                if (pointPosition(doc_.scene(), ref, unused))
                    removePoint(doc_.beginEdit(), ref);
            }
            advanceCursor();
            if (cursor_ >= FEATURE_COUNT)
                stopMarking();
        }
        else if (mode_ == MODE_BALL && step_ == 1)
        {
            stopMarking();
            status_ = doc_.scene().balls[ball_].id + " lies on the floor at frame " + std::to_string(frame_);
        }
        return;
    case KEY_BACKSPACE:
        if (mode_ == MODE_PLAYER && cursor_ > 0)
            --cursor_;
        return;
    case KEY_ENTER:
        if (mode_ == MODE_NAVIGATE)
            acceptProposals();
        else if (mode_ == MODE_FLOOR && step_ == 0)
            acceptFloorProposal();
        return;
    case 'h': cycleHint(); return;
    case 'c': toggleContact(); return;
    case 'x': case KEY_DELETE:
        if (!selection_.valid())
        {
            status_ = "nothing selected (click a point first)";
            return;
        }
        removePoint(doc_.beginEdit(), selection_);
        selection_ = PointRef();
        status_ = "point removed";
        return;
    case 'r':
        mode_ = MODE_TEXT;
        text_return_ = MODE_NAVIGATE;
        text_purpose_ = TEXT_RECTANGLE;
        text_.clear();
        return;
    case 't':
        if (player_ < 0)
        {
            status_ = "no player yet (a adds one)";
            return;
        }
        text_return_ = mode_;
        mode_ = MODE_TEXT;
        text_purpose_ = TEXT_STATURE;
        text_.clear();
        return;
    default:
        return;
    }
}

}  // namespace sportpose_annotate
