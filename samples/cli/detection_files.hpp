// This file is part of sportpose. What the readers of detector files share (detections_*.cpp).
#ifndef SPORTPOSE_CLI_DETECTION_FILES_HPP
#define SPORTPOSE_CLI_DETECTION_FILES_HPP

#include <string>

#include "detections.hpp"
#include "json_field.hpp"

namespace sportpose_cli {

//! A frame number read from a file plus --frame-offset; a frame before 0 means the offset is wrong.
inline long long offsetFrame(const JsonField& where, long long frame, const FrameNumbering& numbering)
{
    const long long f = frame + numbering.offset;
    if (f < 0)
        where.fail("frame " + std::to_string(frame) + " with --frame-offset " + std::to_string(numbering.offset) +
                   " is before frame 0");
    return f;
}

//! An id written as a string or as a whole number, as text.
inline std::string idText(const JsonField& id)
{
    if (id.exists() && id.value().is_string())
        return id.string();
    return std::to_string(id.integer(-1e15, 1e15));
}

}  // namespace sportpose_cli

#endif
