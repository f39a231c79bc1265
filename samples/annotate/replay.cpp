// This file is part of sportpose. Replay of recorded events (see replay.hpp).
#include "replay.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>
#include <opencv2/highgui.hpp>

namespace sportpose_annotate {

using Json = nlohmann::json;

namespace {

struct Fail
{
    const std::string& name;
    size_t index;
    [[noreturn]] void operator()(const std::string& what) const
    {
        throw std::runtime_error(name + ": event " + std::to_string(index) + ": " + what);
    }
};

double number(const Json& e, const char* field, const Fail& fail)
{
    if (!e.contains(field) || !e[field].is_number())
        fail(std::string("\"") + field + "\" must be a number");
    return e[field].get<double>();
}

struct Button
{
    int down, up, flag;
};

Button button(const Json& e, const Fail& fail)
{
    const std::string b = e.value("button", std::string("left"));
    if (b == "left")
        return {cv::EVENT_LBUTTONDOWN, cv::EVENT_LBUTTONUP, cv::EVENT_FLAG_LBUTTON};
    if (b == "right")
        return {cv::EVENT_RBUTTONDOWN, cv::EVENT_RBUTTONUP, cv::EVENT_FLAG_RBUTTON};
    if (b == "middle")
        return {cv::EVENT_MBUTTONDOWN, cv::EVENT_MBUTTONUP, cv::EVENT_FLAG_MBUTTON};
    fail("\"button\" must be left, right or middle, got \"" + b + "\"");
}

}  // namespace

double replayEvents(Session& session, const std::string& text, const std::string& name)
{
    Json root;
    try
    {
        root = Json::parse(text);
    }
    catch (const Json::exception& e)
    {
        throw std::runtime_error(name + ": not JSON: " + e.what());
    }
    const Json& events = root.is_object() && root.contains("events") ? root["events"] : root;
    if (!events.is_array())
        throw std::runtime_error(name + ": expected {\"events\": [...]} or a list of events");
    double& clock = session.replayClock();  // goes on from one replay to the next of the same session
    session.update(clock);
    for (size_t i = 0; i < events.size(); ++i)
    {
        const Json& e = events[i];
        const Fail fail{name, i};
        if (!e.is_object())
            fail("must be an object");
        const bool orbit = e.value("window", std::string("frame")) == "3d";
        auto mouse = [&](int event, int x, int y, int flags) {
            if (orbit)
                session.orbit().handleMouse(event, x, y, flags);
            else
                session.editor().handleMouse(event, x, y, flags);
        };
        if (e.contains("key"))
        {
            const Json& k = e["key"];
            int code = KEY_NONE;
            if (k.is_string())
                code = keyFromName(k.get<std::string>());
            else if (k.is_number_integer())
                code = normalizeKey(k.get<int>());
            if (code == KEY_NONE)
                fail("unknown key " + k.dump());
            session.editor().handleKey(code);
        }
        else if (e.contains("text"))
        {
            if (!e["text"].is_string())
                fail("\"text\" must be a string");
            for (char c : e["text"].get<std::string>())
            {
                session.editor().handleKey(c == '\n' ? static_cast<int>(KEY_ENTER) : static_cast<int>(static_cast<unsigned char>(c)));
                session.update(clock);
            }
        }
        else if (e.contains("mouse"))
        {
            const std::string what = e["mouse"].is_string() ? e["mouse"].get<std::string>() : "";
            const int x = static_cast<int>(number(e, "x", fail)), y = static_cast<int>(number(e, "y", fail));
            const Button b = button(e, fail);
            if (what == "down")
                mouse(b.down, x, y, b.flag);
            else if (what == "up")
                mouse(b.up, x, y, 0);
            else if (what == "move")
                mouse(cv::EVENT_MOUSEMOVE, x, y, e.value("buttons", std::string()) == "left" ? cv::EVENT_FLAG_LBUTTON : 0);
            else if (what == "click")
            {
                mouse(b.down, x, y, b.flag);
                mouse(b.up, x, y, 0);
            }
            else if (what == "drag")
            {
                if (!e.contains("to") || !e["to"].is_array() || e["to"].size() != 2 || !e["to"][0].is_number() ||
                    !e["to"][1].is_number())
                    fail("a drag needs \"to\": [x, y]");
                const int tx = e["to"][0].get<int>(), ty = e["to"][1].get<int>();
                const int steps = std::max(1, e.value("steps", 5));
                mouse(b.down, x, y, b.flag);
                for (int s = 1; s <= steps; ++s)
                {
                    mouse(cv::EVENT_MOUSEMOVE, x + (tx - x) * s / steps, y + (ty - y) * s / steps, b.flag);
                    session.update(clock);  // a window redraws (and solves) while dragging, so does the replay
                }
                mouse(b.up, tx, ty, 0);
            }
            else if (what == "wheel")
            {
                // highgui packs the wheel delta in the high 16 bits of the flags
                const int delta = e.value("delta", 120);
                mouse(cv::EVENT_MOUSEWHEEL, x, y, delta << 16);
            }
            else
                fail("\"mouse\" must be down, up, move, click, drag or wheel");
        }
        else if (e.contains("frame"))
            session.editor().setFrame(static_cast<int>(number(e, "frame", fail)));
        else if (e.contains("advance_seconds"))
            clock += number(e, "advance_seconds", fail);
        else
            fail("expected one of key, text, mouse, frame, advance_seconds");
        session.update(clock);
        if (session.editor().quitRequested())
            break;
    }
    return clock;
}

double replayFile(Session& session, const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw std::runtime_error(path + ": cannot read the events file");
    std::ostringstream text;
    text << in.rdbuf();
    return replayEvents(session, text.str(), path);
}

}  // namespace sportpose_annotate
