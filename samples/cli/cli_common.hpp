// This file is part of sportpose. Shared pieces of the command-line tool: arguments, exit codes, output.
#ifndef SPORTPOSE_CLI_COMMON_HPP
#define SPORTPOSE_CLI_COMMON_HPP

#include <stdexcept>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <opencv2/sportpose/player_fitter.hpp>

namespace sportpose_cli {

//! Exit codes of the tool (README.md, "The command line").
enum ExitCode
{
    EXIT_OK = 0,
    EXIT_BAD_INPUT = 2,
    EXIT_UNSOLVABLE = 3
};

//! Thrown for bad usage or bad input; main() prints `error: <what>` and exits with `code`.
struct CliError : std::runtime_error
{
    CliError(const std::string& message, int exit_code = EXIT_BAD_INPUT)
        : std::runtime_error(message), code(exit_code) {}
    int code;
};

//! The words after the command name, consumed left to right.
class Args
{
public:
    explicit Args(std::vector<std::string> words) : words_(std::move(words)) {}
    bool empty() const { return pos_ >= words_.size(); }
    std::string next() { return words_.at(pos_++); }
    //! The next `count` words as finite numbers, for option `option`.
    std::vector<double> numbers(const std::string& option, int count);
    //! The next word, which must exist, for option `option`.
    std::string value(const std::string& option);

private:
    std::vector<std::string> words_;
    size_t pos_ = 0;
};

//! Parses a finite number or throws CliError naming `what`.
double parseNumber(const std::string& text, const std::string& what);

/** The solver's settings a command gathers: PlayerFitter's Params, settings beyond them (the names and values of the
fitter's `tuning` map, as `sportpose params` prints it) and a `--params` file. */
struct SolverSettings
{
    std::map<std::string, double> params;  //!< PlayerFitter::Params fields set by options (booleans as 0 or 1)
    std::map<std::string, double> tuning;  //!< fields of the fitter's `tuning` map set by options
    cv::Ptr<cv::sportpose::PosePrior> pose_prior;  //!< `--pose-prior` (empty: see shipped_prior)
    //! Whether the command weighs the shipped prior where no `--pose-prior` is given (`fit`: yes; `eval-mocap`: no,
    //! that prior has seen the evaluation's CMU clips); `--no-pose-prior` turns any prior off.
    bool shipped_prior = true;
    bool no_pose_prior = false;            //!< `--no-pose-prior`
    std::string params_file;               //!< `--params FILE.yml` (empty: none)

    /** The fitter: its defaults, then the file's settings (the form `sportpose params` prints), then the options
    given on the command line. Throws CliError for a file that cannot be read or a value out of its range. */
    cv::Ptr<cv::sportpose::PlayerFitter> fitter() const;
    //! Whether an option turned the guessed floor contacts off.
    bool noInferredContacts() const;
    //! Whether the fit weighs a pose prior (`--pose-prior`, or the shipped one where the command takes it).
    bool weighsPosePrior() const;
};

/** The solver's options that `fit` and `eval-mocap` share: if `option` is one of `--params FILE.yml`,
`--upright-prior DEG`, `--hip-rotation-prior DEG`, `--shoulder-rotation-prior DEG` (each in [0, 90)), `--trunk-spike
DEG` (in [0, 180)), `--motion-prior M/S2` or `--trunk-motion-prior M/S2` (>= 0), reads its value into `settings`
(`--no-inferred-contacts`, without a value, turns Params::infer_contacts off; `--guess-passes N` (an integer in [0,
10]) sets how often the guesses are made again; `--pose-prior FILE` reads Params::pose_prior, `--no-pose-prior` turns
Params::use_pose_prior off, `--pose-prior-weight W` (>= 0) sets its weight) and returns true (a bad value throws
CliError naming the option); otherwise returns false. */
bool parseSolverOption(Args& args, const std::string& option, SolverSettings& settings);

/** Throws CliError where the solver's options parsed from `given` (the command's words) do not go together: a pose
prior's weight (`--pose-prior-weight`, `--pose-prior-refinement-weight`) where no prior is weighed, `--pose-prior`
with `--no-pose-prior`, or `--guess-passes` with `--no-inferred-contacts` and no prior (nothing to guess), either of
which would otherwise be ignored without a word. */
void checkSolverOptions(const std::vector<std::string>& given, const SolverSettings& settings);

//! The value of setting `name` of `fitter`'s `tuning` map (what its Algorithm::write() writes), NaN without one.
double tuningValue(const cv::sportpose::PlayerFitter& fitter, const std::string& name);

//! Writes `text` to `path` through a temporary file beside it and a rename, so no half-written file remains.
void writeFileAtomically(const std::string& path, const std::string& text);

//! Prints a JSON object on stdout, with NaN written as null.
void printJson(const nlohmann::json& object);

//! A Vec/Matx-like sequence of doubles as a JSON array.
template <typename T>
nlohmann::json jsonArray(const T& values, int n)
{
    nlohmann::json a = nlohmann::json::array();
    for (int i = 0; i < n; ++i)
        a.push_back(values[i]);
    return a;
}

int runCalibrate(Args& args);
int runFit(Args& args);
int runEvalMocap(Args& args);
int runTrainPosePrior(Args& args);
int runParams(Args& args);
int runImportKeypoints(Args& args);
int runPropose(Args& args);

}  // namespace sportpose_cli

#endif
