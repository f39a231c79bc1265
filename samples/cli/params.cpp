// This file is part of sportpose. `sportpose params`: the solver's settings as OpenCV FileStorage YAML, the form
// `sportpose fit --params FILE` reads.
#include <iostream>

#include <opencv2/sportpose/player_fitter.hpp>

#include "cli_common.hpp"

namespace sportpose_cli {

namespace {

const char* const kUsage =
    "usage: sportpose params [--params FILE.yml]\n"
    "\n"
    "Prints the solver's settings as OpenCV FileStorage YAML: the defaults, or those of FILE with its missing\n"
    "settings at their defaults. `sportpose fit SCENE -o RECON --params FILE` and `eval-mocap --params FILE`\n"
    "read the same form; the output of this command, given back, solves exactly as the defaults do.\n"
    "\n"
    "  player.params   the options a user may want to turn (PlayerFitter::Params)\n"
    "  player.tuning   the fit's other settings (doc/multibody_fit.md)\n"
    "\n"
    "exit codes: 0 success, 2 bad usage or an unreadable FILE\n";

}  // namespace

int runParams(Args& args)
{
    SolverSettings settings;
    while (!args.empty())
    {
        const std::string a = args.next();
        if (a == "--help" || a == "-h")
        {
            std::cout << kUsage;
            return EXIT_OK;
        }
        if (a == "--params")
            settings.params_file = args.value(a);
        else
            throw CliError("params: unknown option '" + a + "' (see sportpose params --help)");
    }
    const cv::Ptr<cv::sportpose::PlayerFitter> fitter = settings.fitter();
    cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
    fs << "player" << "{";
    fitter->write(fs);
    fs << "}";
    std::cout << fs.releaseAndGetString();
    return EXIT_OK;
}

}  // namespace sportpose_cli
