// This file is part of sportpose. Drawing of the frame view (see frame_view.hpp).
#include "frame_view.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>
#include <opencv2/sportpose/body_model.hpp>
#include <opencv2/sportpose/floor_calibrator.hpp>

namespace sportpose_annotate {

using namespace cv::sportpose;

const std::vector<std::pair<int, int>>& skeletonBones()
{
    static const std::vector<std::pair<int, int>> bones = {
        {FEATURE_PELVIS, FEATURE_L_HIP},      {FEATURE_PELVIS, FEATURE_R_HIP},
        {FEATURE_L_HIP, FEATURE_L_KNEE},      {FEATURE_L_KNEE, FEATURE_L_ANKLE},
        {FEATURE_R_HIP, FEATURE_R_KNEE},      {FEATURE_R_KNEE, FEATURE_R_ANKLE},
        {FEATURE_L_SHOULDER, FEATURE_R_SHOULDER},
        {FEATURE_L_SHOULDER, FEATURE_L_ELBOW}, {FEATURE_L_ELBOW, FEATURE_L_WRIST},
        {FEATURE_R_SHOULDER, FEATURE_R_ELBOW}, {FEATURE_R_ELBOW, FEATURE_R_WRIST},
        {FEATURE_L_HIP, FEATURE_L_SHOULDER},  {FEATURE_R_HIP, FEATURE_R_SHOULDER},
        {FEATURE_PELVIS, FEATURE_HEAD}};
    return bones;
}

cv::Scalar trackColour(int i)
{
    static const cv::Scalar colours[] = {{60, 220, 60}, {255, 160, 40}, {60, 120, 255}, {220, 60, 220},
                                         {40, 220, 220}, {160, 100, 255}};
    return colours[((i % 6) + 6) % 6];
}

namespace {

struct Painter
{
    cv::Mat& img;
    double scale;  // of text and lines: the same on screen for a 640 px and a 1920 px frame
    int thick(double t) const { return std::max(1, static_cast<int>(std::lround(t * scale))); }
    void text(const std::string& s, cv::Point at, const cv::Scalar& colour, double size = 0.5) const
    {
        cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, size * scale, cv::Scalar(0, 0, 0), thick(3), cv::LINE_AA);
        cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, size * scale, colour, thick(1), cv::LINE_AA);
    }
    void band(int y0, int y1) const
    {
        cv::Mat roi = img(cv::Range(std::max(0, y0), std::min(img.rows, y1)), cv::Range::all());
        roi *= 0.35;  // darkened, not hidden: the frame stays readable under the text
    }
};

cv::Point px(const cv::Point2d& p) { return cv::Point(cvRound(p.x), cvRound(p.y)); }

bool inFront(const PinholeCamera& camera, const cv::Vec3d& world) { return camera.toCamera(world)[2] > 1e-3; }

const ReconstructionCamera* cameraAt(const Reconstruction& r, int frame)
{
    for (const ReconstructionCamera& c : r.cameras)
        if (c.frame == frame)
            return &c;
    return nullptr;
}

void drawFit(const Painter& pt, const Editor& editor, const FitResult& fit)
{
    const Scene& scene = editor.document().scene();
    const Reconstruction& r = fit.reconstruction;
    const ReconstructionCamera* rc = cameraAt(r, editor.frame());
    if (!rc)
        return;
    const PinholeCamera& camera = rc->camera;
    const cv::Scalar pole_colour(0, 230, 255);
    auto pole = [&](const cv::Vec3d& foot_world, double height) {
        if (!inFront(camera, foot_world) || !inFront(camera, foot_world + cv::Vec3d(0, 0, height)))
            return;
        cv::Point2d foot, top;
        verticalPoleImage(camera, foot_world, height, foot, top);
        cv::line(pt.img, px(foot), px(top), pole_colour, pt.thick(2), cv::LINE_AA);
        cv::circle(pt.img, px(top), pt.thick(3), pole_colour, cv::FILLED, cv::LINE_AA);
    };
    // The floor rectangle as the camera sees it and the paper's height check (Fig. 7): 1.8 m poles on it.
    if (r.world_corners.size() == 4)
    {
        for (int i = 0; i < 4; ++i)
            if (inFront(camera, r.world_corners[i]) && inFront(camera, r.world_corners[(i + 1) % 4]))
                cv::line(pt.img, px(camera.project(r.world_corners[i])), px(camera.project(r.world_corners[(i + 1) % 4])),
                         cv::Scalar(255, 255, 0), pt.thick(1), cv::LINE_AA);
        cv::Vec3d centre(0, 0, 0);
        for (const cv::Vec3d& c : r.world_corners)
        {
            pole(c, 1.8);
            centre += 0.25 * c;
        }
        pole(centre, 1.8);
    }
    for (size_t p = 0; p < r.players.size(); ++p)
    {
        const ReconstructionPlayer& player = r.players[p];
        const ReconstructionPlayerFrame* f = nullptr;
        for (const ReconstructionPlayerFrame& pf : player.frames)
            if (pf.frame == editor.frame())
                f = &pf;
        if (!f || f->joints.size() != FEATURE_COUNT)
            continue;
        // The player's own stature, standing where the pelvis is: compare it with the marked person.
        pole(cv::Vec3d(f->joints[FEATURE_PELVIS][0], f->joints[FEATURE_PELVIS][1], 0), player.body.stature());
        std::vector<cv::Point2d> image(FEATURE_COUNT);
        bool visible = true;
        for (int j = 0; j < FEATURE_COUNT; ++j)
        {
            visible = visible && inFront(camera, f->joints[j]);
            if (visible)
                image[j] = camera.project(f->joints[j]);
        }
        if (!visible)
            continue;
        const cv::Scalar colour = trackColour(static_cast<int>(p)) * 0.6 + cv::Scalar(100, 100, 100);
        for (const auto& bone : skeletonBones())
            cv::line(pt.img, px(image[bone.first]), px(image[bone.second]), colour, pt.thick(2), cv::LINE_AA);
        // Residual per marked point on this player's key-frame: marked -> reprojected, with its length.
        int scene_player = -1;
        for (size_t s = 0; s < scene.players.size(); ++s)
            if (scene.players[s].id == player.id)
                scene_player = static_cast<int>(s);
        const int k = playerKeyframeIndex(scene, scene_player, editor.frame());
        if (k < 0 || !f->keyframe)
            continue;
        const ScenePlayerKeyframe& kf = scene.players[scene_player].keyframes[k];
        for (int j = 0; j < FEATURE_COUNT; ++j)
        {
            if (!kf.marked[j])
                continue;
            const double residual = cv::norm(image[j] - kf.keypoints[j]);
            const cv::Scalar c = residual < 3 ? cv::Scalar(80, 255, 80) : residual < 8 ? cv::Scalar(0, 200, 255)
                                                                                        : cv::Scalar(40, 40, 255);
            cv::line(pt.img, px(kf.keypoints[j]), px(image[j]), c, pt.thick(1), cv::LINE_AA);
            cv::circle(pt.img, px(image[j]), pt.thick(2), c, cv::FILLED, cv::LINE_AA);
            if (residual >= 1)
                pt.text(cv::format("%.0f", residual), px(image[j]) + cv::Point(pt.thick(6), pt.thick(12)), c, 0.35);
        }
        pt.text(cv::format("%s: %.1f px", player.id.c_str(), f->reprojection_px),
                px(image[FEATURE_HEAD]) + cv::Point(pt.thick(8), -pt.thick(14)), colour, 0.45);
    }
    for (const ReconstructionBall& ball : r.balls)
        for (const ReconstructionBallFrame& bf : ball.frames)
            if (bf.frame == editor.frame() && inFront(camera, bf.position))
                cv::circle(pt.img, px(camera.project(bf.position)), pt.thick(7), cv::Scalar(255, 255, 255), pt.thick(1),
                           cv::LINE_AA);
}

void drawMarks(const Painter& pt, const Editor& editor)
{
    const Scene& scene = editor.document().scene();
    const int frame = editor.frame();
    const int f = floorKeyframeIndex(scene, frame);
    if (f >= 0)
    {
        const auto& corners = scene.floor_keyframes[f].corners;
        for (size_t i = 0; i + 1 < corners.size() || (corners.size() == 4 && i < 4); ++i)
            cv::line(pt.img, px(corners[i]), px(corners[(i + 1) % corners.size()]), cv::Scalar(255, 0, 255),
                     pt.thick(1), cv::LINE_AA);
        for (size_t i = 0; i < corners.size(); ++i)
        {
            cv::drawMarker(pt.img, px(corners[i]), cv::Scalar(255, 0, 255), cv::MARKER_CROSS, pt.thick(14), pt.thick(2));
            pt.text("c" + std::to_string(i + 1), px(corners[i]) + cv::Point(pt.thick(6), -pt.thick(6)),
                    cv::Scalar(255, 0, 255));
        }
        // Points along template lines: joined, each line named at its first point.
        for (const cv::sportpose::FloorLineFeature& l : scene.floor_keyframes[f].features.lines)
        {
            for (size_t i = 0; i < l.image.size(); ++i)
            {
                cv::drawMarker(pt.img, px(l.image[i]), cv::Scalar(0, 255, 255), cv::MARKER_TILTED_CROSS, pt.thick(10),
                               pt.thick(2));
                if (i > 0)
                    cv::line(pt.img, px(l.image[i - 1]), px(l.image[i]), cv::Scalar(0, 255, 255), pt.thick(1),
                             cv::LINE_AA);
            }
            if (!l.image.empty())
                pt.text(l.name, px(l.image[0]) + cv::Point(pt.thick(6), pt.thick(14)), cv::Scalar(0, 255, 255));
        }
    }
    for (size_t p = 0; p < scene.players.size(); ++p)
    {
        const int k = playerKeyframeIndex(scene, static_cast<int>(p), frame);
        if (k < 0)
            continue;
        const ScenePlayerKeyframe& kf = scene.players[p].keyframes[k];
        if (kf.proposed)
            continue;  // drawn as a proposal
        const cv::Scalar colour = trackColour(static_cast<int>(p));
        for (const auto& bone : skeletonBones())
            if (kf.marked[bone.first] && kf.marked[bone.second])
                cv::line(pt.img, px(kf.keypoints[bone.first]), px(kf.keypoints[bone.second]), colour * 0.5,
                         pt.thick(1), cv::LINE_AA);
        for (int j = 0; j < FEATURE_COUNT; ++j)
        {
            if (!kf.marked[j])
                continue;
            const cv::Point c = px(kf.keypoints[j]);
            if (kf.contacts[j])  // a floor contact: a square around the point
                cv::rectangle(pt.img, c - cv::Point(pt.thick(6), pt.thick(6)), c + cv::Point(pt.thick(6), pt.thick(6)),
                              cv::Scalar(255, 255, 255), pt.thick(1));
            cv::circle(pt.img, c, pt.thick(4), colour, cv::FILLED, cv::LINE_AA);
            if (kf.depth_hints[j] != 0 || kf.isSameDepth(j))
                pt.text(kf.depth_hints[j] > 0 ? "+" : kf.depth_hints[j] < 0 ? "-" : "=",
                        c + cv::Point(-pt.thick(14), -pt.thick(4)), cv::Scalar(255, 255, 255), 0.6);
        }
    }
    for (size_t b = 0; b < scene.balls.size(); ++b)
    {
        const int k = ballKeyframeIndex(scene, static_cast<int>(b), frame);
        if (k < 0)
            continue;
        const SceneBallKeyframe& kf = scene.balls[b].keyframes[k];
        if (kf.has_ground)
        {
            cv::line(pt.img, px(kf.image), px(kf.ground), cv::Scalar(200, 200, 200), pt.thick(1), cv::LINE_AA);
            cv::drawMarker(pt.img, px(kf.ground), cv::Scalar(200, 200, 200), cv::MARKER_TILTED_CROSS, pt.thick(10),
                           pt.thick(1));
        }
        cv::circle(pt.img, px(kf.image), pt.thick(5), cv::Scalar(0, 140, 255), cv::FILLED, cv::LINE_AA);
        pt.text(scene.balls[b].id, px(kf.image) + cv::Point(pt.thick(8), 0), cv::Scalar(0, 140, 255), 0.4);
    }
    cv::Point2d sel;
    if (pointPosition(scene, editor.selection(), sel))
        cv::circle(pt.img, px(sel), pt.thick(10), cv::Scalar(255, 255, 255), pt.thick(2), cv::LINE_AA);
}

// Proposals apart from marks: hollow rings on thin bones; a point placed by the fit a hollow square; a point the
// tracker lost a red "?" where it was lost. A proposed key-frame of the scene is drawn the same way.
void drawProposals(const Painter& pt, const Editor& editor)
{
    const Scene& scene = editor.document().scene();
    std::vector<Proposal> shown = editor.currentProposals();
    for (size_t p = 0; p < scene.players.size(); ++p)
    {
        const int k = playerKeyframeIndex(scene, static_cast<int>(p), editor.frame());
        if (k < 0 || !scene.players[p].keyframes[k].proposed)
            continue;
        const ScenePlayerKeyframe& kf = scene.players[p].keyframes[k];
        Proposal proposal;
        proposal.player = static_cast<int>(p);
        for (int f = 0; f < FEATURE_COUNT; ++f)
            if (kf.marked[f])
            {
                proposal.points[f] = kf.keypoints[f];
                proposal.state[f] = PROPOSAL_TRACKED;
            }
        shown.push_back(proposal);
    }
    for (const Proposal& proposal : shown)
    {
        const cv::Scalar colour = trackColour(proposal.player);
        auto placed = [&](int f) {
            return proposal.state[f] == PROPOSAL_TRACKED || proposal.state[f] == PROPOSAL_FITTED;
        };
        for (const auto& bone : skeletonBones())
            if (placed(bone.first) && placed(bone.second))
                cv::line(pt.img, px(proposal.points[bone.first]), px(proposal.points[bone.second]), colour * 0.7,
                         pt.thick(1), cv::LINE_AA);
        for (int f = 0; f < FEATURE_COUNT; ++f)
        {
            const cv::Point c = px(proposal.points[f]);
            if (proposal.state[f] == PROPOSAL_TRACKED)
                cv::circle(pt.img, c, pt.thick(5), colour, pt.thick(1), cv::LINE_AA);
            else if (proposal.state[f] == PROPOSAL_FITTED)
                cv::rectangle(pt.img, c - cv::Point(pt.thick(4), pt.thick(4)), c + cv::Point(pt.thick(4), pt.thick(4)),
                              colour, pt.thick(1), cv::LINE_AA);
            else if (proposal.state[f] == PROPOSAL_LOST)
                pt.text("?", c + cv::Point(-pt.thick(4), pt.thick(5)), cv::Scalar(60, 60, 255), 0.5);
        }
    }
}

// The floor proposal while the user is about to mark the floor: hollow rings at the carried corners on a thin
// outline, hollow rings along the carried lines.
void drawFloorProposal(const Painter& pt, const Editor& editor)
{
    const FloorProposal* proposal = editor.currentFloorProposal();
    if (!proposal)
        return;
    const cv::Scalar colour(255, 0, 255);
    const std::vector<cv::Point2d>& corners = proposal->marks.corners;
    for (size_t i = 0; i < corners.size(); ++i)
    {
        cv::line(pt.img, px(corners[i]), px(corners[(i + 1) % corners.size()]), colour * 0.7, pt.thick(1),
                 cv::LINE_AA);
        cv::circle(pt.img, px(corners[i]), pt.thick(6), colour, pt.thick(1), cv::LINE_AA);
        pt.text("c" + std::to_string(i + 1) + "?", px(corners[i]) + cv::Point(pt.thick(7), -pt.thick(7)), colour);
    }
    auto along = [&](const std::vector<cv::Point2d>& image) {
        for (size_t i = 0; i < image.size(); ++i)
        {
            cv::circle(pt.img, px(image[i]), pt.thick(4), cv::Scalar(0, 255, 255), pt.thick(1), cv::LINE_AA);
            if (i > 0)
                cv::line(pt.img, px(image[i - 1]), px(image[i]), cv::Scalar(0, 180, 180), pt.thick(1), cv::LINE_AA);
        }
    };
    for (const cv::sportpose::FloorLineFeature& l : proposal->marks.features.lines)
        along(l.image);
    for (const cv::sportpose::FloorCircleFeature& c : proposal->marks.features.circles)
        along(c.image);
    for (const cv::sportpose::FloorPointFeature& p : proposal->marks.features.points)
        cv::circle(pt.img, px(p.image), pt.thick(4), cv::Scalar(0, 255, 255), pt.thick(1), cv::LINE_AA);
}

// The 14 key-points in PosingFeature order, the next one to click highlighted.
void drawOrder(const Painter& pt, const Editor& editor)
{
    const Scene& scene = editor.document().scene();
    const int k = playerKeyframeIndex(scene, editor.currentPlayer(), editor.frame());
    const int line = pt.thick(18);
    const int x = pt.img.cols - pt.thick(130), y0 = pt.thick(50);
    cv::Mat roi = pt.img(cv::Rect(x - pt.thick(6), y0 - line, pt.img.cols - x + pt.thick(6), line * 15) &
                         cv::Rect(0, 0, pt.img.cols, pt.img.rows));
    roi *= 0.35;
    for (int j = 0; j < FEATURE_COUNT; ++j)
    {
        const bool marked = k >= 0 && scene.players[editor.currentPlayer()].keyframes[k].marked[j];
        const bool next = j == editor.cursor();
        const cv::Scalar colour = next ? cv::Scalar(0, 255, 255) : marked ? cv::Scalar(120, 255, 120)
                                                                          : cv::Scalar(180, 180, 180);
        pt.text(std::string(next ? "> " : "  ") + std::to_string(j + 1) + " " + posingFeatureName(j),
                cv::Point(x, y0 + j * line), colour, 0.42);
    }
}

const char* kHelp[] = {
    ". ,  (or Right/Left) next/previous frame    Up/Down  +-10 frames    ] [  next/previous key-frame",
    "f  mark the floor corners c1..c4, then type the rectangle size (r: type it again); on a frame with no floor",
    "   marks, Enter accepts the nearest floor key-frame's marks carried here by the floor's motion (hollow)",
    "g  click points along field template lines: j/k pick which line, Enter: next line, BackSpace: undo a point",
    "p  mark the current player at this frame (a or P: add a player), Tab: next player, t: stature",
    "   click the key-points in the order shown; s: occluded (skip), BackSpace: back one",
    "b  mark the current ball (l or B: add a ball, n: next ball): the ball, then the floor under it (s: none)",
    "h  depth hint of the selected point: none -> nearer -> farther -> same depth     c  floor contact",
    "drag a point to move it, x/Delete removes it     u/Ctrl+Z undo   y/Ctrl+Y redo",
    "Enter  accept the current player's proposal (hollow: its nearest marked key-frame carried here), then click",
    "       the points it lost (?); drag a proposed point to correct it first",
    "w/Ctrl+S  save scene and reconstruction     o  reset the 3D view     q/Esc  quit     ?  this help",
};

}  // namespace

cv::Mat drawFrameView(const cv::Mat& frame, const Editor& editor, const FitResult& fit, const std::string& message)
{
    cv::Mat img;
    if (frame.channels() == 1)
        cv::cvtColor(frame, img, cv::COLOR_GRAY2BGR);
    else
        img = frame.clone();
    const Painter pt{img, std::max(0.6, img.cols / 1280.0)};
    if (fit.ok)
        drawFit(pt, editor, fit);
    drawProposals(pt, editor);
    drawFloorProposal(pt, editor);
    drawMarks(pt, editor);
    if (editor.mode() == MODE_PLAYER)
        drawOrder(pt, editor);

    const int line = pt.thick(20);
    pt.band(0, line * 2 + pt.thick(6));
    const Scene& scene = editor.document().scene();
    const bool keyframe = keyframeFrames(scene).count(editor.frame()) > 0;
    pt.text(cv::format("frame %d / %d%s", editor.frame(), editor.frameCount() - 1, keyframe ? "  [key-frame]" : ""),
            cv::Point(pt.thick(8), line), cv::Scalar(255, 255, 255));
    std::string fit_text;
    if (fit.ok)
        fit_text = fit.complete ? cv::format("full fit %.0f ms", fit.milliseconds)
                                : cv::format("frame fit %.0f ms%s", fit.milliseconds, fit.pending ? ", full..." : "");
    pt.text(fit_text + (editor.document().dirty() ? "   unsaved" : ""),
            cv::Point(img.cols - pt.thick(260), line), cv::Scalar(200, 200, 200), 0.45);
    pt.text(editor.prompt(), cv::Point(pt.thick(8), line * 2), cv::Scalar(0, 255, 255), 0.45);

    std::vector<std::pair<std::string, cv::Scalar>> bottom;
    if (!message.empty())
        bottom.push_back({message, cv::Scalar(60, 60, 255)});
    if (!fit.ok && !fit.message.empty())
        bottom.push_back({fit.message, cv::Scalar(0, 170, 255)});
    for (size_t i = 0; i < fit.warnings.size() && i < 2; ++i)
        bottom.push_back({fit.warnings[i], cv::Scalar(0, 170, 255)});
    if (!editor.status().empty())
        bottom.push_back({editor.status(), cv::Scalar(255, 255, 255)});
    if (!bottom.empty())
    {
        pt.band(img.rows - line * static_cast<int>(bottom.size()) - pt.thick(8), img.rows);
        for (size_t i = 0; i < bottom.size(); ++i)
        {
            std::string s = bottom[i].first;
            const size_t max_chars = static_cast<size_t>(img.cols / (8 * pt.scale));
            if (s.size() > max_chars)
                s = s.substr(0, max_chars - 3) + "...";
            pt.text(s, cv::Point(pt.thick(8), img.rows - line * static_cast<int>(bottom.size() - 1 - i) - pt.thick(8)),
                    bottom[i].second, 0.42);
        }
    }
    if (editor.helpVisible())
    {
        const int n = static_cast<int>(sizeof(kHelp) / sizeof(kHelp[0]));
        const int y0 = line * 3;
        pt.band(y0, y0 + line * n + pt.thick(10));
        for (int i = 0; i < n; ++i)
            pt.text(kHelp[i], cv::Point(pt.thick(8), y0 + line * (i + 1)), cv::Scalar(255, 255, 255), 0.42);
    }
    return img;
}

}  // namespace sportpose_annotate
