// This file is part of sportpose, a module in the style of OpenCV contrib.
// BVH text from a BvhClip: the inverse of the reader, for any clip the reader returns.
#include "precomp.hpp"
#include "atomic_file.hpp"

#include <sstream>

#include "opencv2/sportpose/bvh.hpp"

namespace cv {
namespace sportpose {

namespace {

const char* const kChannelNames[] = {"Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation"};

// Fixed 6 decimals: 1e-6 cm and 1e-6 degree are far below anything a BVH user sees, and "-0.000000" is avoided
// so that files compare equal across platforms.
void number(std::ostringstream& out, double v)
{
    char text[64];
    std::snprintf(text, sizeof(text), "%.6f", v);
    out << (std::string(text) == "-0.000000" ? "0.000000" : text);
}

void vec3(std::ostringstream& out, const Vec3d& v)
{
    number(out, v[0]);
    out << ' ';
    number(out, v[1]);
    out << ' ';
    number(out, v[2]);
}

[[noreturn]] void bad(const BvhClip& clip, const std::string& problem)
{
    CV_Error(Error::StsBadArg, "formatBvh: clip '" + clip.name + "': " + problem);
}

bool finiteVec(const Vec3d& v)
{
    return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

// The reader's layout, checked before a byte is written: depth-first order, a parent before its children,
// channels numbered consecutively in joint order.
void checkLayout(const BvhClip& clip)
{
    if (clip.joints.empty())
        bad(clip, "no joints");
    if (clip.joints[0].parent != -1)
        bad(clip, "the first joint must be a root");
    std::vector<int> open;  // the chain from the current root to the last joint
    int channel = 0;
    for (size_t i = 0; i < clip.joints.size(); ++i)
    {
        const BvhJoint& j = clip.joints[i];
        if (j.name.empty() || j.name.find_first_of(" \t\r\n{}") != String::npos)
            bad(clip, format("joint %d has an empty name or one with blanks or braces", (int)i));
        while (!open.empty() && open.back() != j.parent)
            open.pop_back();
        if (j.parent >= 0 && open.empty())
            bad(clip, "joint '" + j.name + "' does not follow its parent depth-first");
        open.push_back((int)i);
        if (j.first_channel != channel)
            bad(clip, "joint '" + j.name + "': its channels are not numbered after the previous joint's");
        for (int c : j.channels)
            if (c < BVH_X_POSITION || c > BVH_Z_ROTATION)
                bad(clip, "joint '" + j.name + "' has an unknown channel kind");
        channel += (int)j.channels.size();
        if (!finiteVec(j.offset) || (j.has_end_site && !finiteVec(j.end_site)))
            bad(clip, "joint '" + j.name + "' has a non-finite OFFSET");
    }
    if (clip.motion.empty() && channel > 0)
        bad(clip, "no motion");
    if (!clip.motion.empty())
    {
        if (clip.motion.type() != CV_64FC1)
            bad(clip, "motion must be CV_64F");
        if (clip.motion.cols != channel)
            bad(clip, format("motion has %d columns for %d channels", clip.motion.cols, channel));
        if (!checkRange(clip.motion))
            bad(clip, "motion holds a NaN or an infinity");
    }
    if (!(clip.frame_time > 0) || !std::isfinite(clip.frame_time))
        bad(clip, format("Frame Time must be finite and > 0, got %g", clip.frame_time));
}

void indent(std::ostringstream& out, int depth)
{
    out << std::string(2 * depth, ' ');
}

// "NAME\n{\n  OFFSET x y z\n", the opening of a joint or an End Site at nesting depth `depth`.
void openBlock(std::ostringstream& out, int depth, const std::string& name, const Vec3d& offset)
{
    indent(out, depth);
    out << name << "\n";
    indent(out, depth);
    out << "{\n";
    indent(out, depth + 1);
    out << "OFFSET ";
    vec3(out, offset);
    out << "\n";
}

// Closes the joints of the open chain down to (not including) depth `keep`, End Sites included.
void close(std::ostringstream& out, const BvhClip& clip, std::vector<int>& open, size_t keep)
{
    while (open.size() > keep)
    {
        const BvhJoint& j = clip.joints[open.back()];
        const int depth = (int)open.size();
        if (j.has_end_site)
        {
            openBlock(out, depth, "End Site", j.end_site);
            indent(out, depth);
            out << "}\n";
        }
        open.pop_back();
        indent(out, (int)open.size());
        out << "}\n";
    }
}

}  // namespace

String formatBvh(const BvhClip& clip)
{
    checkLayout(clip);
    std::ostringstream out;
    out << "HIERARCHY\n";
    std::vector<int> open;
    for (size_t i = 0; i < clip.joints.size(); ++i)
    {
        const BvhJoint& j = clip.joints[i];
        size_t keep = open.size();
        while (keep > 0 && open[keep - 1] != j.parent)
            --keep;
        close(out, clip, open, keep);
        const int depth = (int)open.size();
        openBlock(out, depth, (j.parent < 0 ? "ROOT " : "JOINT ") + j.name, j.offset);
        indent(out, depth + 1);
        out << "CHANNELS " << j.channels.size();
        for (int c : j.channels)
            out << ' ' << kChannelNames[c];
        out << "\n";
        open.push_back((int)i);
    }
    close(out, clip, open, 0);
    // More digits for the frame time: 1/30 s must not come back as 29.9997 fps.
    char frame_time[64];
    std::snprintf(frame_time, sizeof(frame_time), "%.15g", clip.frame_time);
    out << "MOTION\nFrames: " << clip.frameCount() << "\nFrame Time: " << frame_time << "\n";
    for (int f = 0; f < clip.frameCount(); ++f)
    {
        const double* row = clip.motion.ptr<double>(f);
        for (int c = 0; c < clip.motion.cols; ++c)
        {
            if (c)
                out << ' ';
            number(out, row[c]);
        }
        out << "\n";
    }
    return out.str();
}

void writeBvh(const String& path, const BvhClip& clip)
{
    detail::writeFileAtomically(path, formatBvh(clip));
}

}  // namespace sportpose
}  // namespace cv
