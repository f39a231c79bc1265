// This file is part of sportpose. The overlay sample's error text.
#include "overlay_error.hpp"

extern "C" {
#include <libavutil/error.h>
}

namespace sportpose_overlay {

std::string avErrorText(int errnum)
{
    char text[AV_ERROR_MAX_STRING_SIZE] = {0};
    if (av_strerror(errnum, text, sizeof(text)) < 0)
        return "libav error " + std::to_string(errnum);
    return text;
}

}  // namespace sportpose_overlay
