// This file is part of sportpose. The annotator program (see app.hpp).
#include "app.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <numeric>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <memory>

#include <opencv2/highgui.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/sportpose/scene.hpp>
#include <nlohmann/json.hpp>

#include "click_count.hpp"
#include "frame_source.hpp"
#include "frame_view.hpp"
#include "live_fit.hpp"
#include "replay.hpp"
#include "scene_writer.hpp"
#include "session.hpp"
#include "synthetic_scene.hpp"

namespace sportpose_annotate {

using namespace cv::sportpose;

namespace {

const char* kUsage =
    "usage: sportpose_annotate VIDEO [-s SCENE] [-o OUT] [--recon RECON] [--autosave-seconds N]\n"
    "                          [--full-fit background|sync|save] [--replay EVENTS.json]\n"
    "                          [--screenshot FILE] [--screenshot-3d FILE] [--no-proposals]\n"
    "       sportpose_annotate --measure-fit SCENE|synthetic:N [--repeat R] [--no-full]\n"
    "       sportpose_annotate --synthetic-scene N FILE\n"
    "       sportpose_annotate VIDEO -s SCENE --measure-clicks [--tolerance PX] [--events-out EVENTS.json]\n\n"
    "Marks a clip for `sportpose fit` and shows the fit live: the floor rectangle, the players' 14 key-points\n"
    "(in a fixed order, occluded ones skipped), depth hints and floor contacts, balls. After every change the scene\n"
    "is solved again and drawn on the frame (skeleton, residual per point, 1.8 m height-check poles); a second\n"
    "window shows the 3D result from a viewpoint the mouse orbits. Press ? in the window for the keys.\n\n"
    "  VIDEO                 a video, an image sequence (img_%04d.png) or one image (cv::VideoCapture)\n"
    "  -s, --scene SCENE     continue a scene (JSON or YAML, doc/formats.md)\n"
    "  --template FIELD      a field template (samples/data/fields/*.json) for a new scene: key g then marks\n"
    "                        points along its lines, j/k picking which line each is (a scene that names its\n"
    "                        floor.template has it already)\n"
    "  -o, --output OUT      the scene file a save writes (default: SCENE, else VIDEO's name + .scene.json in\n"
    "                        the current folder); files are replaced atomically\n"
    "  --recon RECON         the reconstruction a save writes (default: OUT with .recon.json)\n"
    "  --autosave-seconds N  autosave the scene to OUT with .autosave.json N seconds after a change (default 60,\n"
    "                        0: never)\n"
    "  --full-fit MODE       when the full solve (all frames, body dimensions) runs after a change: background\n"
    "                        (default in the window), sync, or save (only when saving; default in a replay).\n"
    "                        The current frame is always solved at once.\n"
    "  --replay EVENTS.json  no window: feed the recorded mouse and key events to the editor (see\n"
    "                        doc/annotator.md for the format), then exit\n"
    "  --no-proposals        do not propose a player's points on frames it is not marked on (by default its\n"
    "                        nearest marked key-frame is carried there by optical flow: Enter accepts)\n"
    "  --screenshot FILE     after a replay: write the frame view as an image\n"
    "  --screenshot-3d FILE  after a replay: write the 3D view as an image\n"
    "  --measure-fit SCENE   no window: time the live fit of SCENE (or of a synthetic scene of N player\n"
    "                        key-frames) R times (default 10), each after moving one key-point, then the full\n"
    "                        solve once (not with --no-full), and print the figures\n"
    "  --measure-clicks      no window: mark SCENE's floor corners (every floor key-frame but the first) and\n"
    "                        players again as a user would, without and then with the proposals, and print\n"
    "                        the clicks per key-frame (a proposed point more than --tolerance PX, default 2,\n"
    "                        from its mark is dragged there); --events-out writes the events of the run with\n"
    "                        proposals (a --replay from SCENE without the marks it makes again)\n"
    "  --synthetic-scene N FILE  write the synthetic scene of --measure-fit synthetic:N (1280x720, frames\n"
    "                        0..5N-1, a 20 x 10 m floor, one walking player, a ball) to FILE\n\n"
    "Environment: SPORTPOSE_ANNOTATE_TRACE=1 prints every mouse and key event of the window on stderr.\n\n"
    "exit codes: 0 done, 2 bad arguments or unreadable input\n";

struct Options
{
    std::string video, scene, output, recon, replay, screenshot, screenshot_3d, measure, field_template;
    double autosave_seconds = 60;
    int repeat = 10;
    bool recon_given = false, measure_full = true, no_proposals = false;
    std::string synthetic_out;  // --synthetic-scene N FILE
    int synthetic_keyframes = 0;
    std::string full_fit;  // background, sync or save; empty: background in the window, save in a replay
    bool measure_clicks = false;
    double tolerance = 2;
    std::string events_out;
};

struct UsageError : std::runtime_error
{
    using std::runtime_error::runtime_error;
};

double parseNumber(const std::string& option, const std::string& value)
{
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    if (value.empty() || *end != '\0' || !std::isfinite(v))
        throw UsageError(option + " needs a number, got \"" + value + "\"");
    return v;
}

Options parseOptions(int argc, char** argv)
{
    Options o;
    std::vector<std::string> args(argv + 1, argv + argc);
    for (size_t i = 0; i < args.size(); ++i)
    {
        const std::string& a = args[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= args.size())
                throw UsageError(a + " needs a value");
            return args[++i];
        };
        if (a == "--help" || a == "-h")
        {
            std::cout << kUsage;
            std::exit(0);
        }
        else if (a == "-s" || a == "--scene")
            o.scene = value();
        else if (a == "-o" || a == "--output")
            o.output = value();
        else if (a == "--recon")
        {
            o.recon = value();
            o.recon_given = true;
        }
        else if (a == "--autosave-seconds")
        {
            o.autosave_seconds = parseNumber(a, value());
            if (o.autosave_seconds < 0)
                throw UsageError("--autosave-seconds must be >= 0");
        }
        else if (a == "--replay")
            o.replay = value();
        else if (a == "--template")
            o.field_template = value();
        else if (a == "--screenshot")
            o.screenshot = value();
        else if (a == "--screenshot-3d")
            o.screenshot_3d = value();
        else if (a == "--measure-fit")
            o.measure = value();
        else if (a == "--synthetic-scene")
        {
            const double n = parseNumber(a, value());
            if (n < 1 || n > 1000 || n != std::floor(n))
                throw UsageError("--synthetic-scene needs N from 1 to 1000");
            o.synthetic_keyframes = static_cast<int>(n);
            o.synthetic_out = value();
        }
        else if (a == "--no-full")
            o.measure_full = false;
        else if (a == "--no-proposals")
            o.no_proposals = true;
        else if (a == "--measure-clicks")
            o.measure_clicks = true;
        else if (a == "--tolerance")
        {
            o.tolerance = parseNumber(a, value());
            if (!(o.tolerance >= 0))
                throw UsageError("--tolerance must be >= 0 pixels");
        }
        else if (a == "--events-out")
            o.events_out = value();
        else if (a == "--full-fit")
        {
            o.full_fit = value();
            if (o.full_fit != "background" && o.full_fit != "sync" && o.full_fit != "save")
                throw UsageError("--full-fit must be background, sync or save, got \"" + o.full_fit + "\"");
        }
        else if (a == "--repeat")
        {
            const double r = parseNumber(a, value());
            if (r < 1 || r > 10000 || r != std::floor(r))
                throw UsageError("--repeat must be a whole number from 1 to 10000");
            o.repeat = static_cast<int>(r);
        }
        else if (!a.empty() && a[0] == '-')
            throw UsageError("unknown option " + a + " (see --help)");
        else if (o.video.empty())
            o.video = a;
        else
            throw UsageError("one VIDEO only, got \"" + o.video + "\" and \"" + a + "\"");
    }
    if (o.measure.empty() && o.video.empty() && o.synthetic_out.empty())
        throw UsageError("no VIDEO given (see --help)");
    if (o.replay.empty() && (!o.screenshot.empty() || !o.screenshot_3d.empty()))
        throw UsageError("--screenshot and --screenshot-3d need --replay");
    if (o.output.empty())
    {
        if (!o.scene.empty())
            o.output = o.scene;
        else
        {
            std::string base = o.video.substr(o.video.find_last_of('/') + 1);
            const size_t dot = base.find_last_of('.');
            if (dot != std::string::npos && dot > 0)
                base = base.substr(0, dot);
            o.output = base + ".scene.json";
        }
    }
    if (!o.recon_given)
        o.recon = reconstructionPathFor(o.output);
    return o;
}

double seconds()
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// --measure-fit: the live fit of a scene after each of R one-pixel moves of a key-point (a drag), then the full
// solve once.
int measureFit(const Options& o)
{
    Scene scene;
    if (o.measure.rfind("synthetic:", 0) == 0)
    {
        const double n = parseNumber("--measure-fit synthetic:N", o.measure.substr(10));
        if (n < 1 || n > 1000 || n != std::floor(n))
            throw UsageError("--measure-fit synthetic:N needs N from 1 to 1000");
        scene = syntheticScene(static_cast<int>(n));
    }
    else
    {
        try
        {
            scene = readScene(o.measure);
        }
        catch (const cv::Exception& e)
        {
            throw std::runtime_error(e.err);
        }
    }
    int player = -1;
    for (size_t p = 0; p < scene.players.size() && player < 0; ++p)
        if (!scene.players[p].keyframes.empty())
            player = static_cast<int>(p);
    const int frame = player >= 0 ? scene.players[player].keyframes[scene.players[player].keyframes.size() / 2].frame
                                  : scene.frame_range[0];
    LiveFit fit(LiveFit::FULL_ON_SAVE);
    std::vector<double> ms;
    double cold = 0;
    for (int r = 0; r <= o.repeat; ++r)
    {
        if (player >= 0 && r > 0)
        {
            // What a drag does: one marked key-point of that key-frame moves by a pixel.
            auto& kf = scene.players[player].keyframes[scene.players[player].keyframes.size() / 2];
            for (int f = 0; f < FEATURE_COUNT; ++f)
                if (kf.marked[f])
                {
                    kf.keypoints[f].x += (r % 2 ? 1.0 : -1.0);
                    break;
                }
        }
        else if (r > 0)
            scene.fps += 1e-3;  // no player: any change makes the fit solve again
        const FitResult& q = fit.update(scene, frame);
        if (r == 0 && !q.ok)
            std::cerr << "warning: the scene has no fit: " << q.message << std::endl;
        if (r == 0)
            cold = fit.lastQuickMilliseconds();  // a key-frame solved for the first time: no warm start
        else
            ms.push_back(fit.lastQuickMilliseconds());
    }
    std::vector<double> sorted = ms;
    std::sort(sorted.begin(), sorted.end());
    size_t keyframes = 0;
    for (const ScenePlayer& p : scene.players)
        keyframes += p.keyframes.size();
    std::cout << "live fit of " << o.measure << ": " << keyframes << " player key-frames, frame range ["
              << scene.frame_range[0] << ", " << scene.frame_range[1] << "]\n"
              << cv::format("quick, current key-frame %d solved the first time (cold): %.1f ms\n", frame, cold)
              << cv::format("quick, %d solves after a 1 px move (warm start): min %.1f ms, median %.1f ms, "
                            "max %.1f ms\n", o.repeat, sorted.front(), sorted[sorted.size() / 2], sorted.back());
    if (o.measure_full)
    {
        const FitResult& full = fit.full(scene);
        std::cout << cv::format("full (every frame, body dimensions fitted): %.1f ms%s\n", full.milliseconds,
                                full.ok ? "" : (" (" + full.message + ")").c_str());
    }
    return 0;
}

// --measure-clicks: the scene's player marks made again, without and with proposals.
int measureClicks(const Options& o, FrameSource& frames)
{
    if (o.scene.empty())
        throw UsageError("--measure-clicks needs the scene to mark again (-s SCENE)");
    Scene target;
    try
    {
        target = readScene(o.scene);
    }
    catch (const cv::Exception& e)
    {
        throw std::runtime_error(e.err);
    }
    const std::string video = o.video;
    auto source = std::make_shared<std::unique_ptr<FrameSource>>();
    Proposer::FrameSourceFn grey = [source, video](int frame) {
        if (!*source)
            *source = std::make_unique<FrameSource>(video);
        std::string error;
        const cv::Mat& image = (*source)->frame(frame, &error);
        cv::Mat g;
        if (error.empty() && image.channels() == 3)
            cv::cvtColor(image, g, cv::COLOR_BGR2GRAY);
        else if (error.empty())
            g = image.clone();
        return g;
    };
    nlohmann::json events = nlohmann::json::array();
    const double t0 = seconds();
    const ClickCount before = countClicks(target, frames.frameCount(), Proposer::FrameSourceFn(), o.tolerance);
    const double t1 = seconds();
    const ClickCount after = countClicks(target, frames.frameCount(), grey, o.tolerance, &events);
    const double t2 = seconds();
    auto line = [](const char* what, const ClickCount& c, double s) {
        std::cout << cv::format("%-16s %d player and %d floor key-frames: %d clicks + %d drags, %d keys; %d proposed "
                                "points kept; marks within %.2f px of the scene's, %d differences; %.1f s\n",
                                what, c.keyframes, c.floor_keyframes, c.clicks, c.drags, c.keys, c.accepted,
                                c.max_px, c.mismatches, s);
    };
    std::cout << "marking the floor and the players of " << o.scene << " again (tolerance " << o.tolerance << " px):\n";
    line("no proposals", before, t1 - t0);
    line("with proposals", after, t2 - t1);
    auto fewer = [](double a, double b) {
        return b > 0 ? cv::format("%.2fx fewer", a / b) : std::string(a > 0 ? "none left" : "none either way");
    };
    std::cout << cv::format("clicks per player key-frame: %.2f -> %.2f (%s)\n", before.perKeyframe(),
                            after.perKeyframe(), fewer(before.perKeyframe(), after.perKeyframe()).c_str());
    if (before.floor_keyframes > 0)
    {
        std::cout << cv::format("clicks per floor key-frame (%d after the first): %.2f -> %.2f (%s)\n",
                                before.floor_keyframes, before.perFloorKeyframe(), after.perFloorKeyframe(),
                                fewer(before.perFloorKeyframe(), after.perFloorKeyframe()).c_str());
        std::cout << cv::format("clicks per key-frame of either: %.2f -> %.2f (%s)\n", before.perAnyKeyframe(),
                                after.perAnyKeyframe(), fewer(before.perAnyKeyframe(), after.perAnyKeyframe()).c_str());
    }
    if (!o.events_out.empty())
        writeTextAtomically(o.events_out, nlohmann::json({{"events", events}}).dump(1) + "\n");
    return 0;
}

const char* kFrameWindow = "sportpose_annotate";
const char* kOrbitWindow = "sportpose_annotate 3D";

struct Gui
{
    Session* session;
    bool redraw = true;
};

void onFrameMouse(int event, int x, int y, int flags, void* user)
{
    Gui* gui = static_cast<Gui*>(user);
    if (std::getenv("SPORTPOSE_ANNOTATE_TRACE"))
        std::cerr << "mouse " << event << " " << x << " " << y << " " << flags << std::endl;
    gui->session->editor().handleMouse(event, x, y, flags);
    gui->redraw = true;
}

void onOrbitMouse(int event, int x, int y, int flags, void* user)
{
    Gui* gui = static_cast<Gui*>(user);
    gui->session->orbit().handleMouse(event, x, y, flags);
    if (event != cv::EVENT_MOUSEMOVE || (flags & (cv::EVENT_FLAG_LBUTTON | cv::EVENT_FLAG_RBUTTON | cv::EVENT_FLAG_MBUTTON)))
        gui->redraw = true;
}

void onTrackbar(int position, void* user)
{
    Gui* gui = static_cast<Gui*>(user);
    gui->session->editor().setFrame(position);
    gui->redraw = true;
}

int runWindow(Session& session, FrameSource& frames)
{
    Gui gui{&session};
    // A frame wider than a laptop screen is shown scaled; highgui maps the mouse back to image pixels.
    const bool scaled = frames.size().width > 1280 || frames.size().height > 800;
    // GUI_NORMAL: no Qt tool bar and status bar (Debian's highgui may be GTK or Qt; the flag is ignored by GTK).
    cv::namedWindow(kFrameWindow, (scaled ? cv::WINDOW_NORMAL | cv::WINDOW_KEEPRATIO : cv::WINDOW_AUTOSIZE) |
                                      cv::WINDOW_GUI_NORMAL);
    double display_scale = 1;
    if (scaled)
    {
        display_scale = std::min(1280.0 / frames.size().width, 800.0 / frames.size().height);
        cv::resizeWindow(kFrameWindow, cvRound(frames.size().width * display_scale),
                         cvRound(frames.size().height * display_scale));
    }
    session.editor().setPickRadius(10 / display_scale);
    cv::setMouseCallback(kFrameWindow, onFrameMouse, &gui);
    if (frames.frameCount() > 1)
        cv::createTrackbar("frame", kFrameWindow, nullptr, frames.frameCount() - 1, onTrackbar, &gui);
    cv::namedWindow(kOrbitWindow, cv::WINDOW_AUTOSIZE | cv::WINDOW_GUI_NORMAL);
    cv::setMouseCallback(kOrbitWindow, onOrbitMouse, &gui);
    // Side by side (without a window manager, as under Xvfb, both would open at 0,0, one over the other).
    cv::moveWindow(kFrameWindow, 0, 0);
    cv::moveWindow(kOrbitWindow, cvRound(frames.size().width * display_scale) + 8, 0);

    int shown_frame = -1;
    std::string frame_error;
    long shown_solves = -1;
    while (true)
    {
        const long revision = session.document().revision();
        session.update(seconds());
        if (session.document().revision() != revision || session.fit().solves != shown_solves)
            gui.redraw = true;
        const int frame = session.editor().frame();
        if (frame != shown_frame)
        {
            if (frames.frameCount() > 1)
                cv::setTrackbarPos("frame", kFrameWindow, frame);
            std::string error;
            frames.frame(frame, &error);
            if (!error.empty() && error != frame_error)
                std::cerr << "error: " << error << std::endl;
            frame_error = error;
            shown_frame = frame;
            gui.redraw = true;
        }
        if (gui.redraw)
        {
            const cv::Mat& image = frames.frame(frame);
            const std::string message = !session.error().empty() ? session.error() : frame_error;
            cv::imshow(kFrameWindow, drawFrameView(image, session.editor(), session.fit(), message));
            cv::imshow(kOrbitWindow, session.orbit().render(session.fit().reconstruction, session.fit().ok, frame));
            shown_solves = session.fit().solves;
            gui.redraw = false;
        }
        const int raw = cv::waitKeyEx(30);
        if (raw >= 0 && std::getenv("SPORTPOSE_ANNOTATE_TRACE"))
            std::cerr << "key " << raw << std::endl;
        if (raw >= 0)
        {
            const int key = normalizeKey(raw);
            if (key == 'o' && session.editor().mode() != MODE_TEXT)
                session.orbit().reset();
            else
                session.editor().handleKey(key);
            gui.redraw = true;
        }
        if (session.editor().quitRequested())
            break;
        // Closing the window with its title-bar button ends the session like q (the autosave file remains).
        if (cv::getWindowProperty(kFrameWindow, cv::WND_PROP_AUTOSIZE) < 0)
            break;
    }
    cv::destroyAllWindows();
    return 0;
}

}  // namespace

int runAnnotator(int argc, char** argv)
{
    try
    {
        const Options o = parseOptions(argc, argv);
        if (!o.measure.empty())
            return measureFit(o);
        if (!o.synthetic_out.empty())
        {
            writeTextAtomically(o.synthetic_out, formatScene(syntheticScene(o.synthetic_keyframes)));
            return 0;
        }

        FrameSource frames(o.video);
        if (o.measure_clicks)
            return measureClicks(o, frames);
        Scene scene;
        if (!o.scene.empty())
        {
            try
            {
                scene = readScene(o.scene);
            }
            catch (const cv::Exception& e)
            {
                throw std::runtime_error(e.err);
            }
            if (scene.image_size != frames.size())
                throw std::runtime_error(cv::format("%s: image_size %dx%d is not the size of %s (%dx%d)",
                                                    o.scene.c_str(), scene.image_size.width, scene.image_size.height,
                                                    o.video.c_str(), frames.size().width, frames.size().height));
        }
        else
        {
            scene.image_size = frames.size();
            scene.fps = frames.fps();
            scene.video = o.video;
            scene.frame_range = cv::Vec2i(0, frames.frameCount() - 1);
            // Non-square pixels (PAL 720 x 576 at 4:3 has 16:15) go into the cameras: fy = pixel_aspect * fx.
            scene.pixel_aspect = frames.pixelAspect();
        }
        if (!o.field_template.empty())
        {
            // Written into the scene as a path the scene's reader finds from any folder.
            std::string path = o.field_template;
            if (path[0] != '/')
            {
                char cwd[4096];
                if (::getcwd(cwd, sizeof cwd))
                    path = std::string(cwd) + "/" + path;
            }
            try
            {
                scene.field = readFieldTemplate(path);
            }
            catch (const cv::Exception& e)
            {
                throw std::runtime_error(e.err);
            }
            scene.floor_template = path;
        }
        SessionPaths paths{o.output, o.recon, o.autosave_seconds > 0 ? autosavePathFor(o.output) : std::string()};
        LiveFit::FullFit full_fit = o.replay.empty() ? LiveFit::FULL_BACKGROUND : LiveFit::FULL_ON_SAVE;
        if (o.full_fit == "background")
            full_fit = LiveFit::FULL_BACKGROUND;
        else if (o.full_fit == "sync")
            full_fit = LiveFit::FULL_SYNC;
        else if (o.full_fit == "save")
            full_fit = LiveFit::FULL_ON_SAVE;
        // The proposals read the clip through a second reader, so that the frame shown is not decoded again.
        Proposer::FrameSourceFn proposal_frames;
        if (!o.no_proposals)
        {
            auto source = std::make_shared<std::unique_ptr<FrameSource>>();
            const std::string video = o.video;
            proposal_frames = [source, video](int frame) {
                if (!*source)
                    *source = std::make_unique<FrameSource>(video);
                std::string error;
                const cv::Mat& image = (*source)->frame(frame, &error);
                cv::Mat grey;
                if (error.empty() && image.channels() == 3)
                    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
                else if (error.empty())
                    grey = image.clone();
                return grey;
            };
        }
        Session session(scene, frames.frameCount(), paths, o.autosave_seconds, full_fit, proposal_frames);
        if (!o.scene.empty())
        {
            // Continue where the marks are: the first key-frame.
            const std::set<int> keyframes = keyframeFrames(scene);
            if (!keyframes.empty())
                session.editor().setFrame(*keyframes.begin());
        }
        if (o.replay.empty())
        {
            const int code = runWindow(session, frames);
            if (session.liveFit().busy())
            {
                // A full solve of a large scene can take seconds and cannot be interrupted; everything the user
                // asked for is saved (atomically), so leave without waiting for it.
                std::cerr << "leaving while a full solve still runs (nothing is lost: saves are complete files)"
                          << std::endl;
                std::_Exit(code);
            }
            return code;
        }

        replayFile(session, o.replay);
        const FitResult& fit = session.fit();
        std::cerr << "replay " << o.replay << ": " << (fit.ok ? "fit ok" : fit.message)
                  << cv::format(", last solve %.1f ms, %d solves", fit.milliseconds, fit.solves) << std::endl;
        auto write = [](const std::string& path, const cv::Mat& image) {
            if (!cv::imwrite(path, image))
                throw std::runtime_error(path + ": cannot write the screenshot");
        };
        if (!o.screenshot.empty())
            write(o.screenshot, drawFrameView(frames.frame(session.editor().frame()), session.editor(), fit,
                                              session.error()));
        if (!o.screenshot_3d.empty())
            write(o.screenshot_3d, session.orbit().render(fit.reconstruction, fit.ok, session.editor().frame()));
        return 0;
    }
    catch (const std::exception& e)
    {
        std::cerr << "error: " << e.what() << std::endl;
        return 2;
    }
}

}  // namespace sportpose_annotate
