// This file is part of sportpose. Tests of the annotator: every interaction through the same handlers the
// window uses, fed by the replay (no window), plus the document, the scene writer, saving and the live fit.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include <opencv2/highgui.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/sportpose/body_model.hpp>
#include <opencv2/sportpose/reconstruction_io.hpp>

#include "click_count.hpp"
#include "document.hpp"
#include "editor.hpp"
#include "frame_view.hpp"
#include "live_fit.hpp"
#include "orbit_view.hpp"
#include "replay.hpp"
#include "saving.hpp"
#include "scene_writer.hpp"
#include "session.hpp"
#include "synthetic_scene.hpp"

namespace {

using namespace sportpose_annotate;
using namespace cv::sportpose;

// A fresh folder under the build's temp, removed at the end of the test.
struct TempDir
{
    std::string path;
    TempDir()
    {
        char name[] = "/tmp/sportpose_annotate_test_XXXXXX";
        path = mkdtemp(name);
    }
    ~TempDir() { std::system(("rm -rf '" + path + "'").c_str()); }
    std::string file(const std::string& name) const { return path + "/" + name; }
};

bool exists(const std::string& path) { return std::ifstream(path).good(); }

std::string readText(const std::string& path)
{
    std::ifstream in(path);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

std::vector<std::string> filesIn(const std::string& dir)
{
    std::vector<std::string> names;
    cv::glob(dir + "/*", names, false);
    return names;
}

Scene emptyScene(cv::Size size = cv::Size(640, 480), int frames = 50)
{
    Scene s;
    s.image_size = size;
    s.frame_range = cv::Vec2i(0, frames - 1);
    return s;
}

// A session on an empty 640x480 clip of 50 frames that never saves unless a test says where.
struct Fixture
{
    explicit Fixture(const Scene& scene = emptyScene(), const SessionPaths& paths = SessionPaths(), double autosave = 0)
        : session(scene, scene.frame_range[1] + 1, paths, autosave)
    {
    }
    void replay(const std::string& events) { replayEvents(session, events, "test events"); }
    const Scene& scene() { return session.document().scene(); }
    Session session;
};

const char* kFloorEvents = R"([
  {"key": "f"},
  {"mouse": "click", "x": 100, "y": 400}, {"mouse": "click", "x": 540, "y": 400},
  {"mouse": "click", "x": 450, "y": 250}, {"mouse": "click", "x": 190, "y": 250},
  {"text": "20 10\n"}])";

TEST(Sportpose_Annotate, floor_corners_are_clicked_in_order_then_the_rectangle_is_typed)
{
    Fixture t;
    t.replay(kFloorEvents);
    ASSERT_EQ(t.scene().floor_keyframes.size(), 1u);
    const auto& corners = t.scene().floor_keyframes[0].corners;
    ASSERT_EQ(corners.size(), 4u);
    EXPECT_EQ(corners[0], cv::Point2d(100, 400));
    EXPECT_EQ(corners[2], cv::Point2d(450, 250));
    EXPECT_EQ(corners[3], cv::Point2d(190, 250));
    EXPECT_EQ(t.scene().rectangle, cv::Size2d(20, 10));
    EXPECT_EQ(t.session.editor().mode(), MODE_NAVIGATE);
}

TEST(Sportpose_Annotate, points_along_template_lines_are_clicked_and_the_line_picked_with_j_and_k)
{
    Scene s = emptyScene();
    s.floor_template = std::string(SPORTPOSE_FIELDS_DIR) + "/soccer.json";
    s.field = readFieldTemplate(s.floor_template);
    s.camera_model = CAMERA_MODEL_PTZ;
    s.balls.push_back({"ball", {{0, cv::Point2d(320, 300), false, cv::Point2d()}}});
    Fixture t(s);
    // Without a template, g says what is missing.
    Fixture bare;
    bare.replay(R"([{"key": "g"}])");
    EXPECT_EQ(bare.session.editor().mode(), MODE_NAVIGATE);
    EXPECT_NE(bare.session.editor().status().find("--template"), std::string::npos);

    // Line 1: two clicks, then k twice picks the third template line for it; line 2: j back to the second.
    t.replay(R"([{"key": "g"}, {"mouse": "click", "x": 100, "y": 300}, {"mouse": "click", "x": 300, "y": 310},
                 {"key": "k"}, {"key": "k"}, {"key": "Return"},
                 {"mouse": "click", "x": 400, "y": 200}, {"mouse": "click", "x": 420, "y": 260},
                 {"mouse": "click", "x": 440, "y": 330}, {"key": "j"}, {"key": "BackSpace"}, {"key": "Escape"}])");
    EXPECT_EQ(t.session.editor().mode(), MODE_NAVIGATE);
    ASSERT_EQ(t.scene().floor_keyframes.size(), 1u);
    const FloorFeatures f = t.scene().floor_keyframes[0].features;
    ASSERT_EQ(f.lines.size(), 2u);
    EXPECT_EQ(f.lines[0].name, s.field.lines[2].name);
    EXPECT_EQ(f.lines[0].floor_a, s.field.lines[2].a);
    EXPECT_EQ(f.lines[0].image, (std::vector<cv::Point2d>{{100, 300}, {300, 310}}));
    EXPECT_EQ(f.lines[1].name, s.field.lines[1].name);
    EXPECT_EQ(f.lines[1].image, (std::vector<cv::Point2d>{{400, 200}, {420, 260}}));  // the last dropped
    // Two lines do not fix the floor yet: the writer leaves the key-frame out and says why.
    std::vector<std::string> omitted;
    formatScene(t.scene(), &omitted);
    ASSERT_EQ(omitted.size(), 1u);
    EXPECT_NE(omitted[0].find("too few features"), std::string::npos) << omitted[0];
    t.replay(R"([{"key": "g"}, {"key": "k"}, {"key": "k"}, {"mouse": "click", "x": 50, "y": 100},
                 {"mouse": "click", "x": 60, "y": 150}, {"key": "Return"}, {"key": "k"},
                 {"mouse": "click", "x": 500, "y": 100}, {"mouse": "click", "x": 520, "y": 150}, {"key": "Escape"}])");
    ASSERT_EQ(t.scene().floor_keyframes[0].features.lines.size(), 4u);
    EXPECT_EQ(t.scene().floor_keyframes[0].features.lines[3].name, s.field.lines[4].name);

    // Written by template name, read back by the library as the same lines; the model kept.
    const Scene back = parseScene(formatScene(t.scene()), false, t.scene().floor_template);
    ASSERT_EQ(back.floor_keyframes.size(), 1u);
    ASSERT_EQ(back.floor_keyframes[0].features.lines.size(), 4u);
    EXPECT_EQ(back.floor_keyframes[0].features.lines[0].name, s.field.lines[2].name);
    EXPECT_EQ(back.floor_keyframes[0].features.lines[1].image, t.scene().floor_keyframes[0].features.lines[1].image);
    EXPECT_EQ(back.camera_model, CAMERA_MODEL_PTZ);
    EXPECT_EQ(back.floor_template, s.floor_template);

    // Each click is one undo step.
    t.replay(R"([{"key": "u"}])");
    EXPECT_EQ(t.scene().floor_keyframes[0].features.lines[3].image.size(), 1u);
}

TEST(Sportpose_Annotate, the_scene_writer_keeps_the_pixel_aspect_and_marks_that_are_not_corners)
{
    Scene s = emptyScene();
    s.pixel_aspect = 16.0 / 15.0;
    s.camera_model = CAMERA_MODEL_FREE;
    cv::sportpose::SceneFloorKeyframe k;
    k.frame = 3;
    k.features.points.push_back({cv::Point2d(0, 0), cv::Point2d(10, 400)});
    k.features.points.push_back({cv::Point2d(20, 0), cv::Point2d(600, 410)});
    k.features.points.push_back({cv::Point2d(20, 10), cv::Point2d(450, 250)});
    k.features.points.push_back({cv::Point2d(0, 10), cv::Point2d(190, 250)});
    k.features.lines.push_back({cv::Point2d(0, 10), cv::Point2d(20, 10), {{50, 200}, {300, 205}}, ""});
    s.floor_keyframes.push_back(k);
    s.balls.push_back({"ball", {{3, cv::Point2d(320, 300), false, cv::Point2d()}}});
    std::vector<std::string> omitted;
    const Scene back = parseScene(formatScene(s, &omitted), false, "s.json");
    EXPECT_TRUE(omitted.empty());
    EXPECT_DOUBLE_EQ(back.pixel_aspect, 16.0 / 15.0);
    EXPECT_EQ(back.camera_model, CAMERA_MODEL_FREE);
    // A model chosen is written; none chosen is left for the reader's default.
    s.camera_model = Scene::CAMERA_MODEL_INDEPENDENT;
    EXPECT_EQ(parseScene(formatScene(s), false, "s.json").camera_model, Scene::CAMERA_MODEL_INDEPENDENT);
    s.camera_model = Scene::CAMERA_MODEL_DEFAULT;
    EXPECT_EQ(parseScene(formatScene(s), false, "s.json").camera_model, Scene::CAMERA_MODEL_DEFAULT);
    s.camera_model = CAMERA_MODEL_FREE;
    ASSERT_EQ(back.floor_keyframes.size(), 1u);
    EXPECT_EQ(back.floor_keyframes[0].features.points.size(), 4u);
    ASSERT_EQ(back.floor_keyframes[0].features.lines.size(), 1u);
    EXPECT_EQ(back.floor_keyframes[0].features.lines[0].floor_b, cv::Point2d(20, 10));
}

TEST(Sportpose_Annotate, rectangle_entry_refuses_what_is_not_two_positive_numbers)
{
    Fixture t;
    t.replay(R"([{"key": "r"}, {"text": "20\n"}])");
    EXPECT_EQ(t.session.editor().mode(), MODE_TEXT);  // still asking
    EXPECT_NE(t.session.editor().status().find("two positive numbers"), std::string::npos);
    EXPECT_EQ(t.scene().rectangle, cv::Size2d());
    t.replay(R"([{"key": "BackSpace"}, {"key": "BackSpace"}, {"text": "40x20\n"}])");
    EXPECT_EQ(t.scene().rectangle, cv::Size2d(40, 20));
    t.replay(R"([{"key": "r"}, {"text": "1 2"}, {"key": "Escape"}])");
    EXPECT_EQ(t.scene().rectangle, cv::Size2d(40, 20));  // cancelled
}

TEST(Sportpose_Annotate, player_keypoints_follow_the_contract_order_and_s_skips_an_occluded_one)
{
    Fixture t;
    t.replay(R"([{"key": "p"}, {"mouse": "click", "x": 300, "y": 200}, {"mouse": "click", "x": 300, "y": 120},
                 {"key": "s"}, {"mouse": "click", "x": 290, "y": 205}])");
    ASSERT_EQ(t.scene().players.size(), 1u);
    EXPECT_EQ(t.scene().players[0].id, "p1");
    const ScenePlayerKeyframe& kf = t.scene().players[0].keyframes.at(0);
    EXPECT_EQ(kf.keypoints[FEATURE_PELVIS], cv::Point2d(300, 200));
    EXPECT_EQ(kf.keypoints[FEATURE_HEAD], cv::Point2d(300, 120));
    EXPECT_FALSE(kf.marked[FEATURE_L_HIP]);  // skipped
    EXPECT_TRUE(kf.marked[FEATURE_R_HIP]);
    EXPECT_EQ(kf.keypoints[FEATURE_R_HIP], cv::Point2d(290, 205));
    EXPECT_EQ(t.session.editor().cursor(), FEATURE_L_KNEE);
    EXPECT_NE(t.session.editor().prompt().find("l_knee"), std::string::npos);
    // BackSpace goes back one; a click there marks it.
    t.replay(R"([{"key": "BackSpace"}, {"key": "BackSpace"}, {"mouse": "click", "x": 310, "y": 205}])");
    EXPECT_TRUE(t.scene().players[0].keyframes[0].marked[FEATURE_L_HIP]);
    // Marking the 14th point ends the marking.
    std::string clicks = "[";
    for (int i = 0; i < 11; ++i)
        clicks += std::string(i ? "," : "") + "{\"mouse\": \"click\", \"x\": " + std::to_string(250 + 5 * i) + ", \"y\": 300}";
    t.replay(clicks + "]");
    EXPECT_EQ(t.session.editor().mode(), MODE_NAVIGATE);
    EXPECT_EQ(t.scene().players[0].keyframes[0].markedCount(), 14);
}

TEST(Sportpose_Annotate, depth_hint_cycles_on_the_selected_point_and_contact_toggles)
{
    Fixture t;
    // pelvis .. r_knee marked; then select l_knee (index 4) by clicking it in navigation mode.
    t.replay(R"([{"key": "p"}, {"mouse": "click", "x": 300, "y": 200}, {"mouse": "click", "x": 300, "y": 120},
                 {"mouse": "click", "x": 310, "y": 205}, {"mouse": "click", "x": 290, "y": 205},
                 {"mouse": "click", "x": 312, "y": 260}, {"key": "Escape"},
                 {"mouse": "click", "x": 313, "y": 261}, {"key": "h"}])");
    const PointRef sel = t.session.editor().selection();
    ASSERT_EQ(sel.kind, POINT_PLAYER);
    EXPECT_EQ(sel.index, FEATURE_L_KNEE);
    auto kf = [&] { return t.scene().players[0].keyframes[0]; };
    EXPECT_EQ(kf().depth_hints[FEATURE_L_KNEE], 1);
    t.replay(R"([{"key": "h"}])");
    EXPECT_EQ(kf().depth_hints[FEATURE_L_KNEE], -1);
    t.replay(R"([{"key": "h"}])");  // at the same depth as the hip: no hint, a same-depth mark
    EXPECT_EQ(kf().depth_hints[FEATURE_L_KNEE], 0);
    EXPECT_TRUE(kf().isSameDepth(FEATURE_L_KNEE));
    EXPECT_NE(t.session.editor().status().find("same depth"), std::string::npos);
    t.replay(R"([{"key": "h"}])");
    EXPECT_EQ(kf().depth_hints[FEATURE_L_KNEE], 0);
    EXPECT_FALSE(kf().isSameDepth(FEATURE_L_KNEE));
    t.replay(R"([{"key": "c"}])");
    EXPECT_EQ(kf().contacts[FEATURE_L_KNEE], 1);
    t.replay(R"([{"key": "c"}])");
    EXPECT_EQ(kf().contacts[FEATURE_L_KNEE], 0);
    // The pelvis has no parent for a hint: refused with a reason, nothing changes.
    const long revision = t.session.document().revision();
    t.replay(R"([{"mouse": "click", "x": 300, "y": 200}, {"key": "h"}])");
    EXPECT_EQ(t.session.document().revision(), revision);
    EXPECT_NE(t.session.editor().status().find("no parent"), std::string::npos);
    // And what the writer saves is what the reader accepts.
    t.replay(R"([{"mouse": "click", "x": 313, "y": 261}, {"key": "h"}, {"key": "c"}])");
    t.replay(kFloorEvents);  // a camera source, which the reader requires
    const Scene back = parseScene(formatScene(t.scene()), false, "written");
    EXPECT_EQ(back.players[0].keyframes[0].depth_hints[FEATURE_L_KNEE], 1);
    EXPECT_EQ(back.players[0].keyframes[0].contacts[FEATURE_L_KNEE], 1);
    // A same-depth mark (farther, then same depth) round-trips too, without a hint beside it.
    t.replay(R"([{"mouse": "click", "x": 313, "y": 261}, {"key": "h"}, {"key": "h"}])");
    const Scene again = parseScene(formatScene(t.scene()), false, "written");
    EXPECT_EQ(again.players[0].keyframes[0].depth_hints[FEATURE_L_KNEE], 0);
    EXPECT_TRUE(again.players[0].keyframes[0].isSameDepth(FEATURE_L_KNEE));
}

TEST(Sportpose_Annotate, dragging_a_point_moves_it_and_one_undo_puts_it_back)
{
    Fixture t;
    t.replay(kFloorEvents);
    t.replay(R"([{"mouse": "drag", "x": 451, "y": 251, "to": [470, 240], "steps": 6}])");
    EXPECT_EQ(t.scene().floor_keyframes[0].corners[2], cv::Point2d(470, 240));
    t.replay(R"([{"key": "u"}])");
    EXPECT_EQ(t.scene().floor_keyframes[0].corners[2], cv::Point2d(450, 250));
    t.replay(R"([{"key": "y"}])");
    EXPECT_EQ(t.scene().floor_keyframes[0].corners[2], cv::Point2d(470, 240));
    // A drag past the border stops at it (the scene reader refuses marks far outside the image).
    t.replay(R"([{"mouse": "drag", "x": 470, "y": 240, "to": [900, -50]}])");
    EXPECT_EQ(t.scene().floor_keyframes[0].corners[2], cv::Point2d(639, 0));
    // A press away from every point drags nothing.
    const long revision = t.session.document().revision();
    t.replay(R"([{"mouse": "drag", "x": 20, "y": 20, "to": [60, 60]}])");
    EXPECT_EQ(t.session.document().revision(), revision);
    EXPECT_FALSE(t.session.editor().selection().valid());
}

TEST(Sportpose_Annotate, undo_and_redo_walk_back_and_forth_through_every_edit)
{
    Fixture t;
    t.replay(kFloorEvents);
    const Scene marked = t.scene();
    // 4 corners + the rectangle: five undo steps back to nothing, then five redo steps.
    for (int i = 0; i < 5; ++i)
        t.replay(i % 2 ? R"([{"key": "u"}])" : R"([{"key": "ctrl+z"}])");
    EXPECT_TRUE(t.scene().floor_keyframes.empty() || t.scene().floor_keyframes[0].corners.empty());
    EXPECT_EQ(t.scene().rectangle, cv::Size2d());
    t.replay(R"([{"key": "u"}])");
    EXPECT_EQ(t.session.editor().status(), "nothing to undo");
    for (int i = 0; i < 5; ++i)
        t.replay(R"([{"key": "ctrl+y"}])");
    EXPECT_EQ(formatScene(t.scene()), formatScene(marked));
    // A new edit after an undo drops the redo branch.
    t.replay(R"([{"key": "u"}, {"key": "r"}, {"text": "30 15\n"}, {"key": "y"}])");
    EXPECT_EQ(t.session.editor().status(), "nothing to redo");
    EXPECT_EQ(t.scene().rectangle, cv::Size2d(30, 15));
}

TEST(Sportpose_Annotate, document_snapshots_restore_exactly_and_count_as_unsaved)
{
    Document doc(emptyScene());
    EXPECT_FALSE(doc.dirty());
    doc.beginEdit().rectangle = cv::Size2d(4, 2);
    doc.beginEdit().fps = 50;
    EXPECT_TRUE(doc.dirty());
    doc.markSaved();
    EXPECT_FALSE(doc.dirty());
    ASSERT_TRUE(doc.undo());
    EXPECT_EQ(doc.scene().fps, 25);
    EXPECT_EQ(doc.scene().rectangle, cv::Size2d(4, 2));
    EXPECT_TRUE(doc.dirty());
    ASSERT_TRUE(doc.redo());
    EXPECT_EQ(doc.scene().fps, 50);
    EXPECT_FALSE(doc.redo());
}

TEST(Sportpose_Annotate, balls_are_marked_with_or_without_the_floor_point_under_them)
{
    Fixture t;
    t.replay(R"([{"key": "b"}, {"mouse": "click", "x": 200, "y": 100}, {"mouse": "click", "x": 205, "y": 300},
                 {"frame": 10}, {"key": "b"}, {"mouse": "click", "x": 220, "y": 310}, {"key": "s"},
                 {"key": "B"}, {"mouse": "click", "x": 50, "y": 60}, {"key": "s"},
                 {"key": "l"}, {"key": "Escape"}])");
    ASSERT_EQ(t.scene().balls.size(), 3u);
    const SceneBall& ball = t.scene().balls[0];
    EXPECT_EQ(ball.id, "ball1");
    ASSERT_EQ(ball.keyframes.size(), 2u);
    EXPECT_EQ(ball.keyframes[0].image, cv::Point2d(200, 100));
    EXPECT_TRUE(ball.keyframes[0].has_ground);
    EXPECT_EQ(ball.keyframes[0].ground, cv::Point2d(205, 300));
    EXPECT_EQ(ball.keyframes[1].frame, 10);
    EXPECT_FALSE(ball.keyframes[1].has_ground);
    EXPECT_EQ(t.scene().balls[1].id, "ball2");
    EXPECT_EQ(t.scene().balls[1].keyframes.at(0).image, cv::Point2d(50, 60));
}

TEST(Sportpose_Annotate, a_new_player_gets_a_new_id_and_tab_switches_the_current_one)
{
    Fixture t;
    t.replay(R"([{"key": "p"}, {"mouse": "click", "x": 100, "y": 100}, {"key": "Escape"},
                 {"key": "a"}, {"mouse": "click", "x": 400, "y": 100}, {"key": "Escape"}])");
    ASSERT_EQ(t.scene().players.size(), 2u);
    EXPECT_EQ(t.scene().players[1].id, "p2");
    EXPECT_EQ(t.session.editor().currentPlayer(), 1);
    t.replay(R"([{"key": "Tab"}, {"key": "p"}])");
    EXPECT_EQ(t.session.editor().currentPlayer(), 0);
    EXPECT_EQ(t.session.editor().cursor(), FEATURE_HEAD);  // goes on where p1 stopped
    t.replay(R"([{"key": "Escape"}, {"key": "t"}, {"text": "1.92\n"}])");
    EXPECT_DOUBLE_EQ(t.scene().players[0].stature, 1.92);
    t.replay(R"([{"key": "t"}, {"text": "7\n"}])");  // not a stature: refused, still asking
    EXPECT_EQ(t.session.editor().mode(), MODE_TEXT);
    t.replay(R"([{"key": "Escape"}])");
    EXPECT_DOUBLE_EQ(t.scene().players[0].stature, 1.92);
}

TEST(Sportpose_Annotate, frames_step_jump_between_keyframes_and_stay_in_the_clip)
{
    Fixture t;
    t.replay(R"([{"frame": 5}, {"key": "b"}, {"mouse": "click", "x": 10, "y": 10}, {"key": "s"},
                 {"frame": 30}, {"key": "b"}, {"mouse": "click", "x": 10, "y": 10}, {"key": "s"},
                 {"frame": 12}])");
    Editor& e = t.session.editor();
    t.replay(R"([{"key": "Right"}, {"key": "."}])");
    EXPECT_EQ(e.frame(), 14);
    t.replay(R"([{"key": "Left"}, {"key": "Up"}])");
    EXPECT_EQ(e.frame(), 23);
    t.replay(R"([{"key": "]"}])");
    EXPECT_EQ(e.frame(), 30);
    t.replay(R"([{"key": "]"}])");
    EXPECT_EQ(e.frame(), 30);
    EXPECT_EQ(e.status(), "no key-frame after this one");
    t.replay(R"([{"key": "["}])");
    EXPECT_EQ(e.frame(), 5);
    t.replay(R"([{"key": "Down"}, {"key": "Left"}])");
    EXPECT_EQ(e.frame(), 0);
    t.replay(R"([{"key": "End"}, {"key": "Right"}])");
    EXPECT_EQ(e.frame(), 49);
    t.replay(R"([{"frame": 1000}])");
    EXPECT_EQ(e.frame(), 49);
}

TEST(Sportpose_Annotate, removing_points_unmarks_them_and_drops_empty_keyframes)
{
    Fixture t;
    t.replay(R"([{"key": "p"}, {"mouse": "click", "x": 300, "y": 200}, {"mouse": "click", "x": 300, "y": 120},
                 {"key": "Escape"}, {"mouse": "click", "x": 300, "y": 121}, {"key": "x"}])");
    ASSERT_EQ(t.scene().players[0].keyframes.size(), 1u);
    EXPECT_FALSE(t.scene().players[0].keyframes[0].marked[FEATURE_HEAD]);
    t.replay(R"([{"mouse": "click", "x": 300, "y": 200}, {"key": "Delete"}])");
    EXPECT_TRUE(t.scene().players[0].keyframes.empty());
    t.replay(R"([{"key": "x"}])");
    EXPECT_NE(t.session.editor().status().find("nothing selected"), std::string::npos);
}

TEST(Sportpose_Annotate, quitting_with_unsaved_changes_asks_once_more)
{
    Fixture t;
    t.replay(R"([{"key": "r"}, {"text": "20 10\n"}, {"key": "q"}])");
    EXPECT_FALSE(t.session.editor().quitRequested());
    EXPECT_NE(t.session.editor().status().find("unsaved"), std::string::npos);
    t.replay(R"([{"key": "q"}])");
    EXPECT_TRUE(t.session.editor().quitRequested());
    Fixture clean;
    clean.replay(R"([{"key": "Escape"}])");
    EXPECT_TRUE(clean.session.editor().quitRequested());
}

// A textured clip moving 2 px right per frame, with a plain patch over (100, 100) from frame 2 on; a session on it
// whose p1 is marked on frame 0 with four points, l_wrist (no bone: its elbow is not marked) under the patch.
struct ProposalFixture
{
    static cv::Mat frame(int i)
    {
        cv::RNG rng(5);
        cv::Mat noise(480, 640, CV_32F);
        rng.fill(noise, cv::RNG::NORMAL, 0, 1);
        cv::GaussianBlur(noise, noise, cv::Size(), 1.5);
        cv::normalize(noise, noise, 30, 225, cv::NORM_MINMAX);
        cv::Mat grey, shifted;
        noise.convertTo(grey, CV_8U);
        const cv::Mat M = (cv::Mat_<double>(2, 3) << 1, 0, 2.0 * i, 0, 1, 0);
        cv::warpAffine(grey, shifted, M, grey.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
        if (i >= 2)
            cv::rectangle(shifted, cv::Rect(85, 85, 30, 30), cv::Scalar(128), cv::FILLED);
        return shifted;
    }
    static Scene scene()
    {
        Scene s = emptyScene();
        ScenePlayer p;
        p.id = "p1";
        ScenePlayerKeyframe k;
        k.frame = 0;
        const int features[] = {FEATURE_PELVIS, FEATURE_HEAD, FEATURE_L_WRIST, FEATURE_R_HIP};
        const cv::Point2d at[] = {{300, 250}, {300, 180}, {100, 100}, {320, 250}};
        for (int i = 0; i < 4; ++i)
        {
            k.keypoints[features[i]] = at[i];
            k.marked[features[i]] = 1;
        }
        p.keyframes.push_back(k);
        s.players.push_back(p);
        return s;
    }
    ProposalFixture() : session(scene(), 50, SessionPaths(), 0, LiveFit::FULL_ON_SAVE, &ProposalFixture::frame) {}
    void replay(const std::string& events) { replayEvents(session, events, "test events"); }
    const ScenePlayerKeyframe* at(int frame)
    {
        const int k = playerKeyframeIndex(session.document().scene(), 0, frame);
        return k < 0 ? nullptr : &session.document().scene().players[0].keyframes[k];
    }
    Session session;
};

TEST(Sportpose_Annotate, proposals_carry_the_marks_and_enter_accepts_them_then_asks_for_the_lost_ones)
{
    ProposalFixture t;
    t.replay(R"([{"frame": 3}])");
    ASSERT_EQ(t.session.proposals().size(), 1u);
    const Proposal& p = t.session.proposals()[0];
    EXPECT_EQ(p.from, 0);
    EXPECT_EQ(p.state[FEATURE_PELVIS], PROPOSAL_TRACKED);
    EXPECT_LT(cv::norm(p.points[FEATURE_PELVIS] - cv::Point2d(306, 250)), 0.2);
    EXPECT_EQ(p.state[FEATURE_L_WRIST], PROPOSAL_LOST) << "under the plain patch from frame 2";
    EXPECT_EQ(p.state[FEATURE_L_KNEE], PROPOSAL_NONE) << "not marked at frame 0";
    EXPECT_EQ(t.at(3), nullptr) << "a proposal is not a mark until accepted";
    EXPECT_NE(t.session.editor().prompt().find("Enter accepts"), std::string::npos);
    const cv::Mat view = drawFrameView(cv::Mat(480, 640, CV_8UC3, cv::Scalar(0, 0, 0)), t.session.editor(),
                                       t.session.fit());
    EXPECT_GT(cv::countNonZero(view.reshape(1)), 0);
    // One key accepts it; the point the tracker lost is asked for at once.
    t.replay(R"([{"key": "Return"}])");
    ASSERT_TRUE(t.at(3));
    EXPECT_FALSE(t.at(3)->proposed);
    EXPECT_EQ(t.at(3)->markedCount(), 3);
    EXPECT_LT(cv::norm(t.at(3)->keypoints[FEATURE_HEAD] - cv::Point2d(306, 180)), 0.2);
    EXPECT_EQ(t.session.editor().mode(), MODE_PLAYER);
    EXPECT_TRUE(t.session.editor().fillingLostPoints());
    EXPECT_EQ(t.session.editor().cursor(), FEATURE_L_WRIST);
    t.replay(R"([{"mouse": "click", "x": 106, "y": 100}])");
    EXPECT_EQ(t.at(3)->keypoints[FEATURE_L_WRIST], cv::Point2d(106, 100));
    EXPECT_EQ(t.session.editor().mode(), MODE_NAVIGATE) << "no other point was lost";
    EXPECT_EQ(t.at(3)->markedCount(), 4);
    // The accept and the click are two undo steps.
    t.replay(R"([{"key": "u"}, {"key": "u"}])");
    EXPECT_EQ(t.at(3), nullptr);
}

// Near its key-frame a proposal is carried in one run from the key-frame: stepping there frame by frame proposes what
// jumping there does.
TEST(Sportpose_Annotate, stepping_frame_by_frame_proposes_what_jumping_there_does)
{
    ProposalFixture stepped, jumped;
    stepped.replay(R"([{"frame": 1}, {"frame": 2}, {"frame": 3}])");
    jumped.replay(R"([{"frame": 3}])");
    ASSERT_EQ(stepped.session.proposals().size(), 1u);
    ASSERT_EQ(jumped.session.proposals().size(), 1u);
    const Proposal &a = stepped.session.proposals()[0], &b = jumped.session.proposals()[0];
    for (int f = 0; f < FEATURE_COUNT; ++f)
    {
        EXPECT_EQ(a.state[f], b.state[f]) << posingFeatureName(f);
        EXPECT_EQ(a.points[f], b.points[f]) << posingFeatureName(f);
    }
}

TEST(Sportpose_Annotate, a_drag_corrects_one_proposed_point_and_the_proposal_waits_for_enter)
{
    ProposalFixture t;
    t.replay(R"([{"frame": 4}, {"mouse": "drag", "x": 308, "y": 180, "to": [311, 175]}])");
    ASSERT_TRUE(t.at(4));
    EXPECT_TRUE(t.at(4)->proposed) << "corrected, not yet accepted";
    EXPECT_EQ(t.at(4)->keypoints[FEATURE_HEAD], cv::Point2d(311, 175));
    EXPECT_LT(cv::norm(t.at(4)->keypoints[FEATURE_PELVIS] - cv::Point2d(308, 250)), 0.2);
    EXPECT_FALSE(t.at(4)->marked[FEATURE_L_WRIST]) << "lost: unmarked";
    EXPECT_NE(formatScene(t.session.document().scene()).find("\"proposed\": true"), std::string::npos);
    t.replay(R"([{"key": "Return"}, {"key": "s"}])");  // accept; the lost l_wrist is hidden: skip it
    EXPECT_FALSE(t.at(4)->proposed);
    EXPECT_EQ(t.session.editor().mode(), MODE_NAVIGATE);
    EXPECT_EQ(t.at(4)->markedCount(), 3);
    // A proposed key-frame is never the source of a proposal; nothing to accept where nothing is proposed.
    t.replay(R"([{"frame": 0}, {"key": "Return"}])");
    EXPECT_NE(t.session.editor().status().find("nothing proposed"), std::string::npos);
    // Without the clip's frames (or with --no-proposals) nothing is proposed.
    Fixture plain(ProposalFixture::scene());
    plain.replay(R"([{"frame": 3}])");
    EXPECT_TRUE(plain.session.proposals().empty());
}

// The proposal fixture's clip with the floor rectangle marked at frame @p floor_frame.
Scene floorMarkedAt(int floor_frame)
{
    Scene s = ProposalFixture::scene();
    s.rectangle = cv::Size2d(20, 10);
    SceneFloorKeyframe floor;
    floor.frame = floor_frame;
    const double shift = 2.0 * floor_frame;
    floor.corners = {{100 + shift, 400}, {540 + shift, 400}, {450 + shift, 250}, {190 + shift, 250}};
    FloorLineFeature line;
    line.floor_a = cv::Point2d(0, 5);
    line.floor_b = cv::Point2d(20, 5);
    line.image = {{200 + shift, 330}, {420 + shift, 330}};
    floor.features.lines.push_back(line);
    s.floor_keyframes.push_back(floor);
    return s;
}

TEST(Sportpose_Annotate, the_floor_is_carried_to_a_frame_without_floor_marks_and_enter_accepts_it)
{
    Session session(floorMarkedAt(0), 50, SessionPaths(), 0, LiveFit::FULL_ON_SAVE, &ProposalFixture::frame);
    auto replay = [&](const std::string& events) { replayEvents(session, events, "test events"); };
    replay(R"([{"frame": 3}])");
    EXPECT_FALSE(session.floorProposal().valid()) << "proposed only when the floor is about to be marked";
    replay(R"([{"key": "f"}])");
    const FloorProposal& proposal = session.floorProposal();
    ASSERT_TRUE(proposal.valid()) << proposal.why_not;
    EXPECT_EQ(proposal.from, 0);
    ASSERT_EQ(proposal.marks.corners.size(), 4u);
    const cv::Point2d expected[] = {{106, 400}, {546, 400}, {456, 250}, {196, 250}};
    for (int i = 0; i < 4; ++i)
        EXPECT_LT(cv::norm(proposal.marks.corners[i] - expected[i]), 0.3) << "c" << i + 1;
    ASSERT_EQ(proposal.marks.features.lines.size(), 1u);
    EXPECT_LT(cv::norm(proposal.marks.features.lines[0].image[1] - cv::Point2d(426, 330)), 0.3);
    EXPECT_NE(session.editor().prompt().find("Enter: accept the floor carried from frame 0"), std::string::npos);
    const cv::Mat view = drawFrameView(cv::Mat(480, 640, CV_8UC3, cv::Scalar(0, 0, 0)), session.editor(),
                                       session.fit());
    EXPECT_GT(cv::countNonZero(view.reshape(1)), 0);
    // Enter makes the frame a floor key-frame with the carried marks, one undo step.
    replay(R"([{"key": "Return"}])");
    const Scene& scene = session.document().scene();
    const int k = floorKeyframeIndex(scene, 3);
    ASSERT_GE(k, 0);
    EXPECT_EQ(session.editor().mode(), MODE_NAVIGATE);
    EXPECT_LT(cv::norm(scene.floor_keyframes[k].corners[2] - expected[2]), 0.3);
    EXPECT_EQ(scene.floor_keyframes[k].features.lines.size(), 1u);
    EXPECT_FALSE(session.editor().currentFloorProposal()) << "a floor key-frame now: nothing to propose";
    replay(R"([{"key": "u"}])");
    EXPECT_LT(floorKeyframeIndex(session.document().scene(), 3), 0);
}

TEST(Sportpose_Annotate, the_floor_is_carried_backwards_and_not_where_it_cannot_be_tracked)
{
    Session session(floorMarkedAt(6), 50, SessionPaths(), 0, LiveFit::FULL_ON_SAVE, &ProposalFixture::frame);
    replayEvents(session, R"([{"frame": 2}, {"key": "f"}])", "test events");
    ASSERT_TRUE(session.floorProposal().valid()) << session.floorProposal().why_not;
    EXPECT_EQ(session.floorProposal().from, 6);
    EXPECT_LT(cv::norm(session.floorProposal().marks.corners[0] - cv::Point2d(104, 400)), 0.3);
    // A clip with nothing on the floor to follow: no proposal, and the prompt says why.
    Session flat(floorMarkedAt(0), 50, SessionPaths(), 0, LiveFit::FULL_ON_SAVE,
                 [](int) { return cv::Mat(480, 640, CV_8U, cv::Scalar(90)); });
    replayEvents(flat, R"([{"frame": 2}, {"key": "f"}])", "test events");
    EXPECT_FALSE(flat.floorProposal().valid());
    EXPECT_NE(flat.editor().prompt().find("the floor was lost between frames 0 and 1"), std::string::npos)
        << flat.editor().prompt();
    replayEvents(flat, R"([{"key": "Return"}])", "test events");
    EXPECT_LT(floorKeyframeIndex(flat.document().scene(), 2), 0);
    EXPECT_EQ(flat.editor().mode(), MODE_FLOOR) << "the corners are still to be clicked";
}

TEST(Sportpose_Annotate, click_counting_marks_later_floor_corners_again_and_accepts_them_where_proposed)
{
    Scene target = floorMarkedAt(0);
    const Scene with_line = target;
    target.floor_keyframes[0].features = FloorFeatures();
    SceneFloorKeyframe later;
    later.frame = 3;
    later.corners = {{106, 400}, {546, 400}, {456, 250}, {197, 250}};  // c4 a pixel off the floor's motion
    target.floor_keyframes.push_back(later);
    const Scene start = startingScene(target);
    ASSERT_EQ(start.floor_keyframes.size(), 1u) << "the first floor key-frame is kept, the later one marked again";
    EXPECT_TRUE(start.players[0].keyframes.empty());
    const ClickCount plain = countClicks(target, 50, Proposer::FrameSourceFn(), 0.5);
    EXPECT_EQ(plain.floor_keyframes, 1);
    EXPECT_EQ(plain.floor_clicks, 4);
    EXPECT_EQ(plain.keyframes, 1);
    EXPECT_EQ(plain.mismatches, 0);
    const ClickCount proposed = countClicks(target, 50, &ProposalFixture::frame, 0.5);
    EXPECT_EQ(proposed.floor_clicks, 0);
    EXPECT_EQ(proposed.floor_drags, 1) << "c4, a pixel from where the floor carried it";
    EXPECT_EQ(proposed.mismatches, 0);
    EXPECT_LE(proposed.max_px, 0.5 + 1e-9);
    EXPECT_DOUBLE_EQ(proposed.perFloorKeyframe(), 1.0);
    EXPECT_DOUBLE_EQ(proposed.perKeyframe(), plain.perKeyframe()) << "the first key-frame of a player has no proposal";
    // Where the proposal would bring a line the scene does not have there, the corners are clicked.
    Scene lined = with_line;
    lined.floor_keyframes.push_back(later);
    const ClickCount clicked = countClicks(lined, 50, &ProposalFixture::frame, 0.5);
    EXPECT_EQ(clicked.floor_clicks, 4);
    EXPECT_EQ(clicked.mismatches, 0);
}

TEST(Sportpose_Annotate, the_scene_writer_round_trips_through_the_library_reader)
{
    Scene s = syntheticScene(3);
    s.players[0].keyframes[1].marked[FEATURE_L_WRIST] = 0;
    s.players[0].keyframes[1].depth_hints[FEATURE_R_ELBOW] = -1;
    s.players[0].keyframes[2].proposed = true;
    s.balls[0].keyframes[0].has_ground = false;
    s.video = "clip.mp4";
    s.fps = 30;
    const Scene back = parseScene(formatScene(s), false, "written");
    EXPECT_EQ(back.image_size, s.image_size);
    EXPECT_EQ(back.fps, 30);
    EXPECT_EQ(back.video, "clip.mp4");
    EXPECT_EQ(back.frame_range, s.frame_range);
    EXPECT_EQ(back.rectangle, s.rectangle);
    ASSERT_EQ(back.floor_keyframes.size(), 1u);
    EXPECT_EQ(back.floor_keyframes[0].corners, s.floor_keyframes[0].corners);
    ASSERT_EQ(back.players.size(), 1u);
    ASSERT_EQ(back.players[0].keyframes.size(), 3u);
    for (size_t k = 0; k < 3; ++k)
    {
        const ScenePlayerKeyframe &a = s.players[0].keyframes[k], &b = back.players[0].keyframes[k];
        EXPECT_EQ(a.frame, b.frame);
        EXPECT_EQ(a.marked, b.marked);
        EXPECT_EQ(a.depth_hints, b.depth_hints);
        EXPECT_EQ(a.contacts, b.contacts);
        EXPECT_EQ(a.proposed, b.proposed);
        for (int f = 0; f < FEATURE_COUNT; ++f)
            if (a.marked[f]) {
                EXPECT_EQ(a.keypoints[f], b.keypoints[f]); }
    }
    EXPECT_FALSE(back.balls[0].keyframes[0].has_ground);
    EXPECT_DOUBLE_EQ(back.players[0].stature, 1.80);
    // Incomplete marks are left out and said, so that the file is always readable.
    Scene partial = emptyScene();
    partial.floor_keyframes.resize(1);
    partial.floor_keyframes[0].corners = {{1, 1}, {2, 2}};
    partial.players.resize(1);
    partial.players[0].id = "p1";
    std::vector<std::string> omitted;
    const std::string text = formatScene(partial, &omitted);
    EXPECT_EQ(omitted.size(), 2u);
    EXPECT_NE(text.find("\"players\": []"), std::string::npos);
}

TEST(Sportpose_Annotate, save_writes_the_scene_and_its_reconstruction_atomically)
{
    TempDir dir;
    const SessionPaths paths{dir.file("scene.json"), dir.file("scene.recon.json"), ""};
    Fixture t(syntheticScene(1), paths);
    t.replay(R"([{"key": "w"}])");  // the full solve of one key-frame, body dimensions fitted
    ASSERT_TRUE(exists(paths.scene)) << t.session.error();
    ASSERT_TRUE(exists(paths.recon)) << t.session.editor().status();
    EXPECT_EQ(filesIn(dir.path).size(), 2u);  // no temporary left behind
    EXPECT_FALSE(t.session.document().dirty());
    const Scene back = readScene(paths.scene);
    EXPECT_EQ(back.players.at(0).keyframes.size(), 1u);
    const Reconstruction r = readReconstruction(paths.recon);
    ASSERT_EQ(r.players.size(), 1u);
    ASSERT_FALSE(r.players[0].frames.empty());
    EXPECT_LT(r.players[0].frames[0].reprojection_px, 3.0);
    EXPECT_EQ(r.frame_range, back.frame_range);
    // A folder that does not exist: the save fails with a message naming the file, and stays unsaved.
    Scene ball_only = syntheticScene(1);
    ball_only.players.clear();
    Fixture bad(ball_only, SessionPaths{dir.file("missing/scene.json"), "", ""});
    bad.replay(R"([{"key": "r"}, {"text": "20 11\n"}, {"key": "ctrl+s"}])");
    EXPECT_NE(bad.session.error().find("missing/scene.json"), std::string::npos);
    EXPECT_TRUE(bad.session.document().dirty());
}

TEST(Sportpose_Annotate, atomic_write_replaces_the_whole_file)
{
    TempDir dir;
    const std::string path = dir.file("a.json");
    writeTextAtomically(path, std::string(10000, 'x'));
    writeTextAtomically(path, "short\n");
    EXPECT_EQ(readText(path), "short\n");
    EXPECT_EQ(filesIn(dir.path).size(), 1u);
    EXPECT_THROW(writeTextAtomically(dir.file("no/such/dir.json"), "x"), std::runtime_error);
    EXPECT_EQ(reconstructionPathFor("/x/clip.scene.json"), "/x/clip.scene.recon.json");
    EXPECT_EQ(autosavePathFor("scene"), "scene.autosave.json");
}

TEST(Sportpose_Annotate, autosave_writes_a_minute_after_a_change_and_not_without_one)
{
    TempDir dir;
    const SessionPaths paths{dir.file("s.json"), "", dir.file("s.autosave.json")};
    Fixture t(emptyScene(), paths, 60);
    t.replay(R"([{"advance_seconds": 120}])");
    EXPECT_FALSE(exists(paths.autosave));  // nothing changed
    t.replay(R"([{"key": "r"}, {"text": "20 10\n"}, {"advance_seconds": 59}, {"key": "Right"}])");
    EXPECT_FALSE(exists(paths.autosave));
    t.replay(R"([{"advance_seconds": 2}, {"key": "Right"}])");
    ASSERT_TRUE(exists(paths.autosave));
    EXPECT_EQ(t.session.autosaves(), 1);
    // (Not readScene: a rectangle alone is not a solvable scene yet, but it is what was marked.)
    EXPECT_NE(readText(paths.autosave).find("\"rectangle\": [\n      20.0,\n      10.0\n    ]"), std::string::npos)
        << readText(paths.autosave);
    EXPECT_FALSE(exists(paths.scene));  // the autosave is a file of its own
    EXPECT_TRUE(t.session.document().dirty());
    Autosaver a(60);
    EXPECT_FALSE(a.due(0, 1));
    EXPECT_TRUE(a.due(60, 1));
    EXPECT_FALSE(a.due(500, 1));  // already autosaved at that revision
    EXPECT_FALSE(Autosaver(0).due(1e9, 5));
}

TEST(Sportpose_Annotate, live_fit_solves_the_current_keyframe_and_warm_starts_the_next_solve)
{
    const Scene s = syntheticScene(2);
    const int frame = s.players[0].keyframes[1].frame;
    LiveFit fit(LiveFit::FULL_ON_SAVE);
    const FitResult cold = fit.update(s, frame);
    ASSERT_TRUE(cold.ok) << cold.message;
    EXPECT_FALSE(cold.complete);
    ASSERT_EQ(cold.reconstruction.players.size(), 1u);
    ASSERT_EQ(cold.reconstruction.players[0].frames.size(), 1u);
    EXPECT_LT(cold.reconstruction.players[0].frames[0].reprojection_px, 2.0);
    ASSERT_EQ(cold.reconstruction.world_corners.size(), 4u);
    // Nothing changed: the cache answers.
    EXPECT_EQ(fit.update(s, frame).solves, cold.solves);
    // A 1 px move: solved again with the warm start, and the same pose within a few millimetres.
    Scene moved = s;
    moved.players[0].keyframes[1].keypoints[FEATURE_L_WRIST].x += 1;
    const FitResult warm = fit.update(moved, frame);
    ASSERT_TRUE(warm.ok);
    EXPECT_GT(warm.solves, cold.solves);
    const auto& a = cold.reconstruction.players[0].frames[0].joints;
    const auto& b = warm.reconstruction.players[0].frames[0].joints;
    for (int f = 0; f < FEATURE_COUNT; ++f)
        EXPECT_LT(cv::norm(a[f] - b[f]), 0.05) << posingFeatureName(f);
    // The full solve is every frame of the range; once done for this scene it is what result() gives.
    const FitResult& full = fit.full(moved);
    ASSERT_TRUE(full.ok) << full.message;
    EXPECT_TRUE(full.complete);
    EXPECT_EQ(full.reconstruction.cameras.size(), static_cast<size_t>(s.frame_range[1] - s.frame_range[0] + 1));
    EXPECT_TRUE(fit.update(moved, frame).complete);
}

TEST(Sportpose_Annotate, live_fit_says_why_there_is_no_fit_yet)
{
    LiveFit fit(LiveFit::FULL_ON_SAVE);
    Scene s = emptyScene();
    const FitResult r = fit.update(s, 0);
    EXPECT_FALSE(r.ok);
    EXPECT_FALSE(r.message.empty());
    Fixture t;
    t.replay(kFloorEvents);
    t.replay(R"([{"key": "p"}, {"mouse": "click", "x": 300, "y": 300}])");
    EXPECT_FALSE(t.session.fit().message.empty() && t.session.fit().warnings.empty());
}

TEST(Sportpose_Annotate, the_background_full_solve_comes_back_for_the_current_scene)
{
    Scene s = syntheticScene(2);
    s.players.clear();  // a floor and a ball: a quick full solve, this is about the thread
    LiveFit fit(LiveFit::FULL_BACKGROUND);
    ASSERT_TRUE(fit.update(s, 0).ok);
    for (int i = 0; i < 6000 && !fit.result().complete; ++i)  // at most 10 minutes (sanitizers)
    {
        usleep(100000);
        fit.update(s, 0);
    }
    EXPECT_TRUE(fit.result().complete);
    EXPECT_TRUE(fit.result().ok) << fit.result().message;
    EXPECT_FALSE(fit.busy());
}

TEST(Sportpose_Annotate, the_frame_view_draws_the_marks_the_fit_and_the_prompt)
{
    Fixture t(syntheticScene(1));
    t.session.update(0);
    const cv::Mat blank(720, 1280, CV_8UC3, cv::Scalar(0, 0, 0));
    const cv::Mat drawn = drawFrameView(blank, t.session.editor(), t.session.fit());
    ASSERT_EQ(drawn.size(), blank.size());
    EXPECT_GT(cv::countNonZero(drawn.reshape(1)), 1000);
    // The pixel of a marked key-point is painted (a filled dot in the player's colour).
    const cv::Point2d head = t.scene().players[0].keyframes[0].keypoints[FEATURE_HEAD];
    const cv::Vec3b c = drawn.at<cv::Vec3b>(cvRound(head.y), cvRound(head.x));
    EXPECT_GT(c[0] + c[1] + c[2], 100);
    // The order list is shown while marking a player.
    t.replay(R"([{"key": "P"}])");
    const cv::Mat marking = drawFrameView(blank, t.session.editor(), t.session.fit());
    EXPECT_GT(cv::countNonZero(marking(cv::Rect(1280 - 170, 20, 170, 300)).reshape(1)), 200);
}

TEST(Sportpose_Annotate, the_orbit_view_turns_and_zooms_with_the_mouse)
{
    OrbitView view(cv::Size(320, 240));
    const double azimuth = view.azimuth(), elevation = view.elevation(), distance = view.distance();
    Fixture t;
    replayEvents(t.session, R"([{"window": "3d", "mouse": "drag", "x": 100, "y": 100, "to": [150, 80]},
                                {"window": "3d", "mouse": "wheel", "x": 0, "y": 0, "delta": 120}])", "orbit");
    OrbitView& v = t.session.orbit();
    EXPECT_NE(v.azimuth(), azimuth);
    EXPECT_LT(v.elevation(), elevation);
    EXPECT_LT(v.distance(), distance);
    // Elevation stays above the floor however far it is dragged.
    replayEvents(t.session, R"([{"window": "3d", "mouse": "drag", "x": 0, "y": 0, "to": [0, -5000]}])", "orbit");
    EXPECT_GT(v.elevation(), 0.0);
    const Scene s = syntheticScene(1);
    LiveFit fit(LiveFit::FULL_ON_SAVE);
    const FitResult& r = fit.update(s, 0);
    ASSERT_TRUE(r.ok);
    const cv::Mat img = view.render(r.reconstruction, true, 0);
    EXPECT_EQ(img.size(), cv::Size(320, 240));
    // The player's pelvis, seen from the view's camera, is inside the image and painted.
    const cv::Point2d pelvis = view.camera().project(r.reconstruction.players[0].frames[0].joints[FEATURE_PELVIS]);
    ASSERT_TRUE(cv::Rect(0, 0, 320, 240).contains(cv::Point(cvRound(pelvis.x), cvRound(pelvis.y))));
}

TEST(Sportpose_Annotate, keys_from_the_window_and_from_names_are_the_same)
{
    EXPECT_EQ(normalizeKey(0xff53), KEY_RIGHT);
    EXPECT_EQ(normalizeKey(0xff51), KEY_LEFT);
    EXPECT_EQ(normalizeKey(0x4007a), KEY_UNDO);   // Ctrl+Z (GTK: modifier state from bit 16)
    EXPECT_EQ(normalizeKey(0x5005a), KEY_REDO);   // Ctrl+Shift+Z
    EXPECT_EQ(normalizeKey(0x40073), KEY_SAVE);   // Ctrl+S
    EXPECT_EQ(normalizeKey(0x10050), 'P');        // Shift+p arrives as P
    EXPECT_EQ(normalizeKey(0xffe1), KEY_NONE);    // Shift alone
    EXPECT_EQ(normalizeKey(27), KEY_ESCAPE);
    EXPECT_EQ(normalizeKey(13), KEY_ENTER);
    EXPECT_EQ(normalizeKey(-1), KEY_NONE);
    EXPECT_EQ(keyFromName("Right"), KEY_RIGHT);
    EXPECT_EQ(keyFromName("f"), 'f');
    EXPECT_EQ(keyFromName("nonsense"), KEY_NONE);
}

TEST(Sportpose_Annotate, replay_names_the_event_that_is_malformed)
{
    Fixture t;
    auto message = [&](const std::string& events) {
        try
        {
            t.replay(events);
        }
        catch (const std::runtime_error& e)
        {
            return std::string(e.what());
        }
        return std::string();
    };
    EXPECT_NE(message(R"([{"key": "f"}, {"mouse": "click", "x": "a", "y": 1}])").find("event 1"), std::string::npos);
    EXPECT_NE(message(R"([{"key": "NoSuchKey"}])").find("unknown key"), std::string::npos);
    EXPECT_NE(message(R"([{"jump": 1}])").find("expected one of"), std::string::npos);
    EXPECT_NE(message("{not json").find("not JSON"), std::string::npos);
    EXPECT_NE(message(R"({"events": 3})").find("expected"), std::string::npos);
}

// The program itself: bad arguments, and a replay that marks, saves and writes screenshots.
// `system_leaks`: the run probes cv::VideoCapture's back-ends with a file that does not exist, and the system's
// libusb and GStreamer leak there (LeakSanitizer in the sanitizer build): leak checking is off for that run only.
int run(const std::string& args, std::string* err = nullptr, bool system_leaks = false)
{
    const std::string log = "/tmp/sportpose_annotate_test_" + std::to_string(getpid()) + ".log";
    const std::string env = system_leaks ? "ASAN_OPTIONS=detect_leaks=0 " : "";
    const int status = std::system((env + SPORTPOSE_ANNOTATE_EXE + " " + args + " 2>" + log).c_str());
    if (err)
        *err = readText(log);
    std::remove(log.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(Sportpose_Annotate, the_program_refuses_bad_arguments_and_unreadable_input_with_exit_2)
{
    TempDir dir;
    std::string err;
    EXPECT_EQ(run("", &err), 2);
    EXPECT_EQ(err.rfind("error:", 0), 0u) << err;
    EXPECT_EQ(run("--no-such-option x", &err), 2);
    EXPECT_NE(err.find("error: unknown option"), std::string::npos);
    EXPECT_EQ(run(dir.file("missing.mp4"), &err, true), 2);
    EXPECT_NE(err.find("error: " + dir.file("missing.mp4")), std::string::npos) << err;
    EXPECT_EQ(run(std::string(SPORTPOSE_SAMPLE_IMAGE) + " -s " + dir.file("missing.json"), &err), 2);
    EXPECT_NE(err.find("error:"), std::string::npos);
    std::ofstream(dir.file("events.json")) << "[{\"key\": 3.5}]";
    EXPECT_EQ(run(std::string(SPORTPOSE_SAMPLE_IMAGE) + " --replay " + dir.file("events.json"), &err), 2);
    EXPECT_NE(err.find("event 0"), std::string::npos) << err;
    EXPECT_EQ(run("--help"), 0);
}

TEST(Sportpose_Annotate, the_program_replays_saves_and_writes_screenshots)
{
    TempDir dir;
    std::ofstream(dir.file("events.json")) << R"({"events": [
      {"key": "f"},
      {"mouse": "click", "x": 100, "y": 400}, {"mouse": "click", "x": 540, "y": 400},
      {"mouse": "click", "x": 450, "y": 250}, {"mouse": "click", "x": 190, "y": 250},
      {"text": "20 10\n"},
      {"key": "b"}, {"mouse": "click", "x": 320, "y": 300}, {"key": "s"},
      {"key": "w"}]})";
    const std::string out = dir.file("out.json");
    std::string err;
    ASSERT_EQ(run(std::string(SPORTPOSE_SAMPLE_IMAGE) + " -o " + out + " --replay " + dir.file("events.json") +
                  " --screenshot " + dir.file("frame.png") + " --screenshot-3d " + dir.file("3d.png"), &err), 0)
        << err;
    const Scene s = readScene(out);
    EXPECT_EQ(s.image_size, cv::Size(640, 480));
    EXPECT_EQ(s.rectangle, cv::Size2d(20, 10));
    ASSERT_EQ(s.balls.size(), 1u);
    EXPECT_EQ(s.balls[0].keyframes[0].image, cv::Point2d(320, 300));
    EXPECT_TRUE(exists(dir.file("out.recon.json"))) << err;
    EXPECT_EQ(cv::imread(dir.file("frame.png")).size(), cv::Size(640, 480));
    EXPECT_FALSE(cv::imread(dir.file("3d.png")).empty());
    // Continuing the saved scene: the marks are there again.
    std::ofstream(dir.file("more.json")) << R"([{"mouse": "drag", "x": 320, "y": 300, "to": [330, 310]}, {"key": "w"}])";
    ASSERT_EQ(run(std::string(SPORTPOSE_SAMPLE_IMAGE) + " -s " + out + " --replay " + dir.file("more.json"), &err), 0)
        << err;
    EXPECT_EQ(readScene(out).balls[0].keyframes[0].image, cv::Point2d(330, 310));
}

}  // namespace
