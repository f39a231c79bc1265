// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "precomp.hpp"
#include "atomic_file.hpp"

#include <atomic>
#include <cstdio>
#include <fstream>

#include <unistd.h>

namespace cv {
namespace sportpose {
namespace detail {

void writeFileAtomically(const String& path, const String& text)
{
    // The process id and a counter keep two writers (two threads, two processes) off each other's temporary.
    static std::atomic<int> counter(0);
    const std::string tmp = path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out)
            CV_Error(Error::StsError, path + ": cannot open a temporary file beside it for writing");
        out << text;
        out.flush();
        if (!out)
        {
            out.close();
            std::remove(tmp.c_str());
            CV_Error(Error::StsError, path + ": write failed");
        }
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0)
    {
        std::remove(tmp.c_str());
        CV_Error(Error::StsError, path + ": cannot rename the temporary file into place");
    }
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
