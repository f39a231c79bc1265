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

bool parseSolverOption(Args& args, const std::string& option, cv::sportpose::PlayerFitter::Params& params)
{
    if (option == "--upright-prior")
        params.upright_sigma_deg = degreesBelow(args, option, 90, "the upright prior's scale");
    else if (option == "--hip-rotation-prior")
        params.hip_rotation_sigma_deg = degreesBelow(args, option, 90, "the rotation prior's spread");
    else if (option == "--shoulder-rotation-prior")
        params.shoulder_rotation_sigma_deg = degreesBelow(args, option, 90, "the rotation prior's spread");
    else if (option == "--trunk-spike")
        params.trunk_spike_deg = degreesBelow(args, option, 180, "the trunk spike's angle");
    else if (option == "--motion-prior")
        params.root_acceleration_sigma = motionPriorSigma(args, option);
    else if (option == "--trunk-motion-prior")
        params.trunk_acceleration_sigma = motionPriorSigma(args, option);
    else if (option == "--no-inferred-contacts")
        params.infer_contacts = false;
    else if (option == "--guess-passes")
    {
        const double n = args.numbers(option, 1)[0];
        // Bounded so that a slip of the keyboard cannot ask for hours: each pass is a whole fit of the player.
        if (!(n == std::floor(n) && n >= 0 && n <= 10))
            throw CliError(option + ": expects an integer in [0, 10]");
        params.guess_passes = (int)n;
    }
    else if (option == "--pose-prior")
        params.pose_prior = readPosePrior(args.value(option));
    else if (option == "--pose-prior-weight")
    {
        params.pose_prior_weight = args.numbers(option, 1)[0];
        if (!(params.pose_prior_weight >= 0 && params.pose_prior_weight <= 1e6))
            throw CliError(option + ": the weight must be in [0, 1e6] metres per nat");
    }
    else if (option == "--pose-prior-refinement-weight")
    {
        params.pose_prior_refinement_weight = args.numbers(option, 1)[0];
        if (!(params.pose_prior_refinement_weight >= 0 && params.pose_prior_refinement_weight <= 1e6))
            throw CliError(option + ": the weight must be in [0, 1e6]");
    }
    else
        return false;
    return true;
}

void checkSolverOptions(const std::vector<std::string>& given, const cv::sportpose::PlayerFitter::Params& params)
{
    for (const std::string& word : given)
    {
        if (params.pose_prior.empty() && (word == "--pose-prior-weight" || word == "--pose-prior-refinement-weight"))
            throw CliError(word + ": needs --pose-prior (without a prior the weight has nothing to weigh)");
        if (!params.infer_contacts && params.pose_prior.empty() && word == "--guess-passes")
            throw CliError(word + ": with --no-inferred-contacts and no --pose-prior nothing is guessed");
    }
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
