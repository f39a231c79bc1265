// This file is part of sportpose. `sportpose train-pose-prior`: a PosePrior learned from motion-capture clips.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>

#include <opencv2/sportpose/bvh.hpp>
#include <opencv2/sportpose/pose_prior.hpp>

#include "cli_common.hpp"

namespace sportpose_cli {

namespace {

const char* kUsage =
    "usage: sportpose train-pose-prior -o PRIOR.yml [--components K] [--every S] CLIP.bvh...\n\n"
    "Learns the pose prior (cv::sportpose::PosePrior) of `fit --pose-prior` and `eval-mocap --pose-prior` from\n"
    "motion-capture clips (the skeletons bvhFeatureMap() recognises): a Gaussian mixture over the directions of\n"
    "each limb's two segments in the trunk's frame, one for the arms and one for the legs. Written beside PRIOR\n"
    "and renamed into place (OpenCV FileStorage; .yml, .yml.gz, .json or .xml).\n\n"
    "options:\n"
    "  -o PRIOR          the prior to write\n"
    "  --components K    Gaussians per mixture, 1 to 64 (default 12)\n"
    "  --every S         seconds between the frames taken from each clip (default 0.1)\n"
    "  --help            this text\n\n"
    "Evaluate a prior on clips it was not trained on: `eval-mocap` of a subject whose motion the prior has seen\n"
    "measures the memory, not the prior.\n";

}  // namespace

int runTrainPosePrior(Args& args)
{
    std::string out;
    int components = 12;
    double every = 0.1;
    std::vector<std::string> clips;
    while (!args.empty())
    {
        const std::string a = args.next();
        if (a == "--help" || a == "-h")
        {
            std::cout << kUsage;
            return EXIT_OK;
        }
        if (a == "-o")
            out = args.value(a);
        else if (a == "--components")
        {
            const double k = args.numbers(a, 1)[0];
            if (!(k >= 1 && k <= 64 && k == std::floor(k)))
                throw CliError("--components: must be a whole number in [1, 64]");
            components = static_cast<int>(k);
        }
        else if (a == "--every")
        {
            every = args.numbers(a, 1)[0];
            if (!(every > 0))
                throw CliError("--every: must be > 0 seconds");
        }
        else if (!a.empty() && a[0] == '-')
            throw CliError("unknown option '" + a + "' (see sportpose train-pose-prior --help)");
        else
            clips.push_back(a);
    }
    if (out.empty())
        throw CliError("-o PRIOR is required (see sportpose train-pose-prior --help)");
    if (clips.empty())
        throw CliError("no motion-capture clip given (see sportpose train-pose-prior --help)");

    std::vector<std::vector<cv::Vec3d> > poses;
    for (const std::string& path : clips)
    {
        cv::sportpose::BvhClip clip;
        std::vector<std::vector<cv::Vec3d> > features;
        try
        {
            clip = cv::sportpose::readBvh(path);
            features = cv::sportpose::bvhClipFeatures(clip);
        }
        catch (const cv::Exception& e)
        {
            throw CliError(path + ": " + e.err);
        }
        // In double: a huge --every is one frame per clip, not an overflow.
        const double frames = std::max(1.0, std::min(std::round(every / clip.frame_time), 1e9));
        const size_t stride = static_cast<size_t>(frames);
        for (size_t f = 0; f < features.size(); f += stride)
            poses.push_back(features[f]);
    }
    if (poses.size() < 20 * static_cast<size_t>(components))
        throw CliError("the clips give " + std::to_string(poses.size()) + " poses at --every " +
                       cv::format("%g", every) + " s; " + std::to_string(components) + " components need at least " +
                       std::to_string(20 * components) + " (more clips, a shorter --every or fewer --components)");
    const cv::Ptr<cv::sportpose::PosePrior> prior = cv::sportpose::PosePrior::create(components);
    try
    {
        prior->train(poses);
    }
    catch (const cv::Exception& e)
    {
        throw CliError("cannot train the prior on " + std::to_string(poses.size()) + " poses: " + e.err);
    }
    // FileStorage picks the format from the name, so the temporary keeps the target's ending.
    const std::string::size_type slash = out.find_last_of('/');
    const std::string dir = slash == std::string::npos ? "" : out.substr(0, slash + 1);
    const std::string tmp = dir + ".tmp." + std::to_string(::getpid()) + "." + out.substr(dir.size());
    // Algorithm::save() neither checks that the file opened nor that it was written: written here, then read
    // back, so that a full disk or an unwritable folder never leaves a bad prior in place.
    bool written = false;
    try
    {
        cv::FileStorage fs(tmp, cv::FileStorage::WRITE);
        if (fs.isOpened())
        {
            fs << prior->getDefaultName() << "{";
            prior->write(fs);
            fs << "}";
            fs.release();
            const cv::Ptr<cv::sportpose::PosePrior> back = cv::Algorithm::load<cv::sportpose::PosePrior>(tmp);
            written = !back.empty() && back->getComponents() == components;
        }
    }
    catch (const cv::Exception&)
    {
        written = false;
    }
    if (!written)
    {
        std::remove(tmp.c_str());
        throw CliError(out + ": cannot write the prior there");
    }
    if (std::rename(tmp.c_str(), out.c_str()) != 0)
    {
        std::remove(tmp.c_str());
        throw CliError(out + ": cannot rename the temporary file into place");
    }
    std::cout << out << ": pose prior of " << components << " components per mixture, trained on " << poses.size()
              << " poses from " << clips.size() << " clip(s)\n";
    return EXIT_OK;
}

}  // namespace sportpose_cli
