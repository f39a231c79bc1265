// This file is part of sportpose. Atomic saving and the autosave clock of the annotator (see saving.hpp).
#include "saving.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include <opencv2/sportpose/reconstruction_io.hpp>

#include "scene_writer.hpp"

namespace sportpose_annotate {

void writeTextAtomically(const std::string& path, const std::string& text)
{
    // mkstemp in the target's folder: rename() is atomic only within one file system.
    std::string tmp = path + ".tmp.XXXXXX";
    std::vector<char> name(tmp.begin(), tmp.end());
    name.push_back('\0');
    const int fd = mkstemp(name.data());
    if (fd < 0)
        throw std::runtime_error(path + ": cannot create a temporary file beside it: " + std::strerror(errno));
    tmp = name.data();
    size_t written = 0;
    while (written < text.size())
    {
        const ssize_t n = ::write(fd, text.data() + written, text.size() - written);
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0)
        {
            const std::string why = std::strerror(errno);
            ::close(fd);
            std::remove(tmp.c_str());
            throw std::runtime_error(path + ": cannot write: " + why);
        }
        written += static_cast<size_t>(n);
    }
    fchmod(fd, 0644);  // mkstemp makes it 0600; a scene is an ordinary document
    if (::fsync(fd) != 0 || ::close(fd) != 0)
    {
        std::remove(tmp.c_str());
        throw std::runtime_error(path + ": cannot write: " + std::strerror(errno));
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0)
    {
        const std::string why = std::strerror(errno);
        std::remove(tmp.c_str());
        throw std::runtime_error(path + ": cannot rename the temporary file into place: " + why);
    }
}

namespace {
std::string withSuffix(const std::string& path, const std::string& suffix)
{
    const size_t slash = path.find_last_of('/');
    const size_t dot = path.find_last_of('.');
    const std::string stem = dot != std::string::npos && (slash == std::string::npos || dot > slash)
                                 ? path.substr(0, dot) : path;
    return stem + suffix;
}
}  // namespace

std::string reconstructionPathFor(const std::string& scene_path) { return withSuffix(scene_path, ".recon.json"); }
std::string autosavePathFor(const std::string& scene_path) { return withSuffix(scene_path, ".autosave.json"); }

std::string saveAnnotation(const cv::sportpose::Scene& scene, const FitResult& fit, const std::string& scene_path,
                           const std::string& recon_path)
{
    std::vector<std::string> omitted;
    writeTextAtomically(scene_path, formatScene(scene, &omitted));
    std::string message = "saved " + scene_path;
    if (!recon_path.empty())
    {
        if (fit.ok)
        {
            try
            {
                cv::sportpose::writeReconstruction(recon_path, fit.reconstruction);
            }
            catch (const cv::Exception& e)
            {
                throw std::runtime_error(recon_path + ": " + e.err);
            }
            message += " and " + recon_path;
        }
        else
            message += " (no reconstruction: " + fit.message + ")";
    }
    if (!omitted.empty())
        message += "; not saved: " + omitted.front() + (omitted.size() > 1 ? " (and more)" : "");
    return message;
}

bool Autosaver::due(double now_seconds, long revision)
{
    if (interval_ <= 0 || revision == saved_revision_)
    {
        since_ = -1;
        return false;
    }
    if (since_ < 0)
        since_ = now_seconds;
    if (now_seconds - since_ < interval_)
        return false;
    saved_revision_ = revision;
    since_ = -1;
    return true;
}

}  // namespace sportpose_annotate
