// This file is part of sportpose. `sportpose <command> ...`: the command-line tool (README.md, "The command line").
#include <iostream>
#include <map>

#include <opencv2/core/utility.hpp>
#include <opencv2/sportpose.hpp>

#include "cli_common.hpp"

using namespace sportpose_cli;

namespace {

struct Command
{
    int (*run)(Args&);
    const char* summary;
};

const std::map<std::string, Command>& commands()
{
    static const std::map<std::string, Command> table = {
        {"calibrate", {runCalibrate, "camera from one image of a floor rectangle"}},
        {"fit", {runFit, "scene in, reconstruction of cameras, players and balls out"}},
        {"eval-mocap", {runEvalMocap, "motion capture filmed by a synthetic camera, solved, scored"}},
        {"train-pose-prior", {runTrainPosePrior, "the limbs' pose prior learned from motion capture"}},
        {"params", {runParams, "the solver's settings, as fit --params reads them"}},
        {"propose", {runPropose, "marks carried by optical flow to other frames, as proposed key-frames"}},
        {"import-keypoints", {runImportKeypoints, "a 2D detector's key-points into a scene, as proposed marks"}},
    };
    return table;
}

// CV_Check* messages span several lines; an error is one line (README.md, "The command line").
std::string oneLine(std::string message)
{
    for (char& c : message)
        if (c == '\n' || c == '\r')
            c = ' ';
    while (!message.empty() && message.back() == ' ')
        message.pop_back();
    return message;
}

void printUsage(std::ostream& out)
{
    out << "usage: sportpose <command> [options]\n\n"
           "3D motion of sports players from uncalibrated single-camera footage.\n\ncommands:\n";
    for (const auto& c : commands())
        out << "  " << c.first << std::string(18 - c.first.size(), ' ') << c.second.summary << "\n";
    out << "\n'sportpose <command> --help' describes a command.\n"
           "exit codes: 0 success, 2 bad usage or input, 3 unsolvable geometry\n";
}

}  // namespace

int main(int argc, char** argv)
{
    // Errors are ours to print, once, as `error: ...`.
    cv::redirectError([](int, const char*, const char*, const char*, int, void*) { return 0; });
    if (argc < 2)
    {
        std::cerr << "error: no command given (see sportpose --help)\n";
        return EXIT_BAD_INPUT;
    }
    const std::string name = argv[1];
    if (name == "--help" || name == "-h" || name == "help")
    {
        printUsage(std::cout);
        return EXIT_OK;
    }
    const auto it = commands().find(name);
    if (it == commands().end())
    {
        std::cerr << "error: unknown command '" << name << "' (see sportpose --help)\n";
        return EXIT_BAD_INPUT;
    }
    Args args(std::vector<std::string>(argv + 2, argv + argc));
    try
    {
        return it->second.run(args);
    }
    catch (const CliError& e)
    {
        std::cerr << "error: " << oneLine(e.what()) << "\n";  // it may quote a cv::Exception
        return e.code;
    }
    catch (const cv::Exception& e)
    {
        std::cerr << "error: " << oneLine(e.err) << "\n";
        return cv::sportpose::isUnsolvableGeometry(e) ? EXIT_UNSOLVABLE : EXIT_BAD_INPUT;
    }
    catch (const std::exception& e)
    {
        std::cerr << "error: " << e.what() << "\n";
        return EXIT_BAD_INPUT;
    }
}
