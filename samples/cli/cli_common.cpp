// This file is part of sportpose. Shared pieces of the command-line tool.
#include "cli_common.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>

#include <unistd.h>

namespace sportpose_cli {

double parseNumber(const std::string& text, const std::string& what)
{
    const char* begin = text.c_str();
    char* end = nullptr;
    const double value = std::strtod(begin, &end);
    if (text.empty() || end != begin + text.size())
        throw CliError(what + ": '" + text + "' is not a number");
    if (!std::isfinite(value))
        throw CliError(what + ": '" + text + "' is not a finite number");
    return value;
}

std::vector<double> Args::numbers(const std::string& option, int count)
{
    std::vector<double> out;
    for (int i = 0; i < count; ++i)
    {
        if (empty() || (words_[pos_].rfind("--", 0) == 0 && words_[pos_].size() > 2 &&
                        !std::isdigit((unsigned char)words_[pos_][2])))
            throw CliError(option + ": expects " + std::to_string(count) + " numbers, got " + std::to_string(i));
        out.push_back(parseNumber(next(), option));
    }
    return out;
}

std::string Args::value(const std::string& option)
{
    if (empty())
        throw CliError(option + ": expects a value");
    return next();
}

namespace {

// An angle option in [0, upper) degrees, 0 turning off what it sets; `what` names it in the error.
double degreesBelow(Args& args, const std::string& option, int upper, const std::string& what)
{
    const double deg = args.numbers(option, 1)[0];
    if (!(deg >= 0 && deg < upper))
        throw CliError(option + ": " + what + " must be in [0, " + std::to_string(upper) +
                       ") degrees (0 turns it off)");
    return deg;
}

// A spread in m/s^2, >= 0, 0 turning its prior off.
double motionPriorSigma(Args& args, const std::string& option)
{
    const double sigma = args.numbers(option, 1)[0];
    if (!(sigma >= 0))  // numbers() has refused what is not finite
        throw CliError(option + ": the prior's spread must be >= 0 m/s^2 (0 turns it off)");
    return sigma;
}

// A PosePrior file (sportpose train-pose-prior), or a CliError naming it.
cv::Ptr<cv::sportpose::PosePrior> readPosePrior(const std::string& path)
{
    if (!std::ifstream(path))
        throw CliError("--pose-prior: " + path + ": cannot open");
    cv::Ptr<cv::sportpose::PosePrior> prior;
    try
    {
        prior = cv::Algorithm::load<cv::sportpose::PosePrior>(path);
    }
    catch (const cv::Exception& e)
    {
        throw CliError("--pose-prior: " + path + ": not a pose prior: " + e.err);
    }
    if (prior.empty())
        throw CliError("--pose-prior: " + path + ": not a pose prior (sportpose train-pose-prior writes one)");
    return prior;
}

}  // namespace

bool parseSolverOption(Args& args, const std::string& option, SolverSettings& settings)
{
    std::map<std::string, double>& params = settings.params;
    if (option == "--params")
        settings.params_file = args.value(option);
    else if (option == "--upright-prior")
        params["upright_sigma_deg"] = degreesBelow(args, option, 90, "the upright prior's scale");
    else if (option == "--hip-rotation-prior")
        settings.tuning["hip_rotation_sigma_deg"] = degreesBelow(args, option, 90, "the rotation prior's spread");
    else if (option == "--shoulder-rotation-prior")
        settings.tuning["shoulder_rotation_sigma_deg"] = degreesBelow(args, option, 90, "the rotation prior's spread");
    else if (option == "--trunk-spike")
        settings.tuning["trunk_spike_deg"] = degreesBelow(args, option, 180, "the trunk spike's angle");
    else if (option == "--motion-prior")
        params["root_acceleration_sigma"] = motionPriorSigma(args, option);
    else if (option == "--trunk-motion-prior")
        settings.tuning["trunk_acceleration_sigma"] = motionPriorSigma(args, option);
    else if (option == "--no-inferred-contacts")
        params["infer_contacts"] = 0;
    else if (option == "--guess-passes")
    {
        const double n = args.numbers(option, 1)[0];
        // Bounded so that a slip of the keyboard cannot ask for hours: each pass is a whole fit of the player.
        if (!(n == std::floor(n) && n >= 0 && n <= 10))
            throw CliError(option + ": expects an integer in [0, 10]");
        settings.tuning["guess_passes"] = n;
    }
    else if (option == "--pose-prior")
        settings.pose_prior = readPosePrior(args.value(option));
    else if (option == "--no-pose-prior")
        settings.no_pose_prior = true;
    else if (option == "--pose-prior-weight" || option == "--pose-prior-refinement-weight")
    {
        const double w = args.numbers(option, 1)[0];
        if (!(w >= 0 && w <= 1e6))
            throw CliError(option + ": the weight must be in [0, 1e6]" +
                           (option == "--pose-prior-weight" ? " metres per nat" : ""));
        settings.tuning[option == "--pose-prior-weight" ? "pose_prior_weight" : "pose_prior_refinement_weight"] = w;
    }
    else
        return false;
    return true;
}

void checkSolverOptions(const std::vector<std::string>& given, const SolverSettings& settings)
{
    if (settings.no_pose_prior && !settings.pose_prior.empty())
        throw CliError("--no-pose-prior: given with --pose-prior; one of the two");
    const std::string none = settings.no_pose_prior ? "with --no-pose-prior" : "without --pose-prior";
    for (const std::string& word : given)
    {
        if (!settings.weighsPosePrior() && (word == "--pose-prior-weight" || word == "--pose-prior-refinement-weight"))
            throw CliError(word + ": needs a pose prior (" + none + " the weight has nothing to weigh)");
        if (settings.noInferredContacts() && !settings.weighsPosePrior() && word == "--guess-passes")
            throw CliError(word + ": with --no-inferred-contacts and no pose prior nothing is guessed");
    }
}

namespace {

// `fitter`'s settings under map `name` set from `values`, through the fitter's own reader (its checks apply).
void readInto(cv::sportpose::PlayerFitter& fitter, const char* name, const std::map<std::string, double>& values)
{
    if (values.empty())
        return;
    cv::FileStorage out(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
    out << name << "{";
    for (const auto& kv : values)
        out << kv.first << kv.second;
    out << "}";
    cv::FileStorage in(out.releaseAndGetString(), cv::FileStorage::READ | cv::FileStorage::MEMORY);
    fitter.read(in.root());
}

}  // namespace

bool SolverSettings::weighsPosePrior() const
{
    return !no_pose_prior && (!pose_prior.empty() || shipped_prior);
}

bool SolverSettings::noInferredContacts() const
{
    const auto it = params.find("infer_contacts");
    return it != params.end() && it->second == 0;
}

cv::Ptr<cv::sportpose::PlayerFitter> SolverSettings::fitter() const
{
    using cv::FileStorage;
    cv::Ptr<cv::sportpose::PlayerFitter> f = cv::sportpose::PlayerFitter::create();
    const std::string what = params_file.empty() ? std::string("the solver's settings") : "--params: " + params_file;
    try
    {
        if (!params_file.empty())
        {
            FileStorage fs;
            try
            {
                fs.open(params_file, FileStorage::READ);
            }
            catch (const cv::Exception&)
            {
            }
            if (!fs.isOpened())
                throw CliError(what + ": cannot be read as OpenCV FileStorage (YAML, JSON or XML)");
            if (!fs["player"].isMap())
                throw CliError(what + ": no \"player\" map (sportpose params prints one)");
            f->read(fs["player"]);
        }
        readInto(*f, "params", params);
        readInto(*f, "tuning", tuning);
        if (!pose_prior.empty() || !weighsPosePrior())
        {
            cv::sportpose::PlayerFitter::Params p = f->getParams();
            p.pose_prior = pose_prior;
            p.use_pose_prior = weighsPosePrior();
            f->setParams(p);
        }
    }
    catch (const cv::Exception& e)
    {
        throw CliError(what + ": " + e.err);
    }
    return f;
}

double tuningValue(const cv::sportpose::PlayerFitter& fitter, const std::string& name)
{
    cv::FileStorage out(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
    out << "player" << "{";
    fitter.write(out);
    out << "}";
    cv::FileStorage in(out.releaseAndGetString(), cv::FileStorage::READ | cv::FileStorage::MEMORY);
    const cv::FileNode n = in["player"]["tuning"][name];
    return n.empty() ? std::numeric_limits<double>::quiet_NaN() : (double)n;
}

void writeFileAtomically(const std::string& path, const std::string& text)
{
    const std::string tmp = path + ".tmp." + std::to_string(::getpid());
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out)
            throw CliError(path + ": cannot open for writing");
        out << text;
        out.flush();
        if (!out)
        {
            std::remove(tmp.c_str());
            throw CliError(path + ": write failed");
        }
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0)
    {
        std::remove(tmp.c_str());
        throw CliError(path + ": cannot rename the temporary file into place");
    }
}

// nlohmann::json writes NaN as null already; infinities too. Keep the output compact and one object.
void printJson(const nlohmann::json& object)
{
    std::cout << object.dump() << std::endl;
}

}  // namespace sportpose_cli
