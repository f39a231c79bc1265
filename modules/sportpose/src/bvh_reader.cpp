// This file is part of sportpose, a module in the style of OpenCV contrib.
// BVH reader: a tokenizer that keeps line numbers, so that every error names the file, the line and the problem.
#include "precomp.hpp"

#include "opencv2/sportpose/bvh.hpp"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

namespace cv {
namespace sportpose {

namespace {

struct Token
{
    std::string text;
    int line;
};

class BvhParser
{
public:
    BvhParser(const String& text, const String& name) : name_(name)
    {
        // Split into whitespace-separated tokens, remembering the line of each (CR, LF and CRLF all end a line).
        int line = 1;
        size_t i = 0, n = text.size();
        while (i < n)
        {
            const char c = text[i];
            if (c == '\n') { ++line; ++i; continue; }
            if (c == '\r') { ++line; ++i; if (i < n && text[i] == '\n') ++i; continue; }
            if (c == ' ' || c == '\t' || c == '\f' || c == '\v') { ++i; continue; }
            size_t j = i;
            while (j < n && !std::strchr(" \t\r\n\f\v", text[j]) && text[j] != '\0') ++j;
            if (j == i) { ++i; continue; }  // a NUL byte: skip it rather than loop
            tokens_.push_back(Token{text.substr(i, j - i), line});
            i = j;
        }
        last_line_ = line;
    }

    BvhClip parse()
    {
        BvhClip clip;
        clip.name = name_;
        expect("HIERARCHY");
        if (!atEnd() && peek().text != "ROOT")
            fail(peek().line, "expected ROOT, found '" + peek().text + "'");
        int channels = 0;
        // Iterative descent with an explicit stack: a deeply nested malformed file cannot overflow the C++ stack.
        while (!atEnd() && peek().text == "ROOT")
            parseJointTree(clip, channels);
        if (clip.joints.empty())
            fail(lineHere(), "no ROOT joint");
        expect("MOTION");
        expect("Frames:");
        const Token& frames_tok = next("the frame count");
        const double frames_d = number(frames_tok);
        if (frames_d < 0 || frames_d != std::floor(frames_d) || frames_d > 1e8)
            fail(frames_tok.line, "bad frame count '" + frames_tok.text + "'");
        const int frames = (int)frames_d;
        // "Frame Time:" is two tokens; some writers glue them ("Frame Time:" only).
        expect("Frame");
        expect("Time:");
        const Token& time_tok = next("the frame time");
        clip.frame_time = number(time_tok);
        if (!(clip.frame_time > 0))
            fail(time_tok.line, "frame time must be > 0, found '" + time_tok.text + "'");
        const int time_line = time_tok.line;

        // Motion lines: one frame per line, exactly `channels` values each. The values are collected before the
        // matrix is allocated, so that a huge announced frame count in a short file costs nothing.
        std::vector<double> values;
        int prev_line = time_line;
        for (int f = 0; f < frames && channels > 0; ++f)
        {
            if (atEnd())
                fail(last_line_, format("the file ends after %d of the %d frames announced", f, frames));
            const int line = tokens_[pos_].line;
            if (line == prev_line)
                fail(line, "frame data on the same line as the previous frame or header");
            for (int c = 0; c < channels; ++c)
            {
                if (atEnd() || tokens_[pos_].line != line)
                    fail(line, format("frame %d has %d values, expected %d", f + 1, c, channels));
                values.push_back(number(tokens_[pos_]));
                ++pos_;
            }
            if (!atEnd() && tokens_[pos_].line == line)
                fail(line, format("frame %d has more than %d values", f + 1, channels));
            prev_line = line;
        }
        if (channels > 0)
            Mat(frames, channels, CV_64F, values.data()).copyTo(clip.motion);
        else
            clip.motion = Mat(frames, 0, CV_64F);
        if (!atEnd())
            fail(tokens_[pos_].line, format("unexpected data after the %d frames announced", frames));
        return clip;
    }

private:
    void parseJointTree(BvhClip& clip, int& channels)
    {
        std::vector<int> stack;  // open joints; -1 marks an End Site
        // The ROOT keyword.
        next("ROOT");
        beginJoint(clip, -1, channels, stack);
        while (!stack.empty())
        {
            const Token& t = next("'}' or JOINT");
            if (t.text == "}")
            {
                stack.pop_back();
            }
            else if (t.text == "JOINT")
            {
                if (stack.back() < 0)
                    fail(t.line, "JOINT inside an End Site");
                beginJoint(clip, stack.back(), channels, stack);
            }
            else if (t.text == "End")
            {
                const Token& s = next("Site");
                if (s.text != "Site")
                    fail(s.line, "expected 'Site' after 'End', found '" + s.text + "'");
                const int owner = stack.back();
                if (owner < 0)
                    fail(t.line, "End Site inside an End Site");
                if (clip.joints[owner].has_end_site)
                    fail(t.line, "joint '" + clip.joints[owner].name + "' has two End Sites");
                expect("{");
                expect("OFFSET");
                clip.joints[owner].has_end_site = true;
                clip.joints[owner].end_site = vec3();
                stack.push_back(-1);
            }
            else
            {
                fail(t.line, "expected JOINT, End Site or '}', found '" + t.text + "'");
            }
        }
    }

    void beginJoint(BvhClip& clip, int parent, int& channels, std::vector<int>& stack)
    {
        const Token& name = next("a joint name");
        if (name.text == "{")
            fail(name.line, "joint without a name");
        if (clip.joints.size() >= 10000)
            fail(name.line, "too many joints");
        BvhJoint j;
        j.name = name.text;
        j.parent = parent;
        for (const BvhJoint& other : clip.joints)
            if (other.name == j.name)
                fail(name.line, "joint name '" + j.name + "' used twice");
        expect("{");
        expect("OFFSET");
        j.offset = vec3();
        expect("CHANNELS");
        const Token& count_tok = next("the channel count");
        const double count = number(count_tok);
        if (count < 0 || count > 6 || count != std::floor(count))
            fail(count_tok.line, "bad channel count '" + count_tok.text + "' (0 to 6)");
        int seen = 0;
        for (int c = 0; c < (int)count; ++c)
        {
            const Token& ct = next("a channel name");
            static const char* names[] = {"Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation",
                                          "Zrotation"};
            int kind = -1;
            for (int k = 0; k < 6; ++k)
                if (ct.text == names[k]) kind = k;
            if (kind < 0)
                fail(ct.line, "unknown channel '" + ct.text + "' of joint '" + j.name + "'");
            if (seen & (1 << kind))
                fail(ct.line, "channel '" + ct.text + "' repeated in joint '" + j.name + "'");
            seen |= 1 << kind;
            j.channels.push_back(kind);
        }
        j.first_channel = channels;
        channels += (int)count;
        clip.joints.push_back(j);
        stack.push_back((int)clip.joints.size() - 1);
    }

    Vec3d vec3()
    {
        Vec3d v;
        for (int k = 0; k < 3; ++k)
            v[k] = number(next("an OFFSET value"));
        return v;
    }

    double number(const Token& t) const
    {
        const char* s = t.text.c_str();
        char* end = nullptr;
        errno = 0;
        const double v = std::strtod(s, &end);
        if (end == s || *end != '\0' || !std::isfinite(v))
            fail(t.line, "expected a finite number, found '" + t.text + "'");
        return v;
    }

    bool atEnd() const { return pos_ >= tokens_.size(); }
    const Token& peek() const { return tokens_[pos_]; }
    int lineHere() const { return atEnd() ? last_line_ : tokens_[pos_].line; }

    const Token& next(const std::string& what)
    {
        if (atEnd())
            fail(last_line_, "the file ends where " + what + " was expected");
        return tokens_[pos_++];
    }

    void expect(const std::string& word)
    {
        const Token& t = next("'" + word + "'");
        if (t.text != word)
            fail(t.line, "expected '" + word + "', found '" + t.text + "'");
    }

    [[noreturn]] void fail(int line, const std::string& what) const
    {
        CV_Error(cv::Error::StsParseError, format("BVH %s, line %d: %s", name_.c_str(), line, what.c_str()));
    }

    String name_;
    std::vector<Token> tokens_;
    size_t pos_ = 0;
    int last_line_ = 1;
};

}  // namespace

int BvhClip::channelCount() const
{
    int n = 0;
    for (const BvhJoint& j : joints)
        n += (int)j.channels.size();
    return n;
}

int BvhClip::findJoint(const String& joint_name) const
{
    for (size_t i = 0; i < joints.size(); ++i)
        if (joints[i].name == joint_name)
            return (int)i;
    return -1;
}

BvhClip parseBvh(const String& text, const String& name)
{
    return BvhParser(text, name).parse();
}

BvhClip readBvh(const String& path)
{
    std::ifstream in(path.c_str(), std::ios::binary);
    if (!in)
        CV_Error(cv::Error::StsError, format("BVH %s: cannot open the file", path.c_str()));
    std::ostringstream ss;
    ss << in.rdbuf();
    if (in.bad())
        CV_Error(cv::Error::StsError, format("BVH %s: read error", path.c_str()));
    return parseBvh(ss.str(), path);
}

}  // namespace sportpose
}  // namespace cv
