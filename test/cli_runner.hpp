// This file is part of sportpose. Test helper: runs the `sportpose` tool (or any command) as a user would, with no
// standard input, and captures its exit code, stdout and stderr. The tool's path is cliPath() (test_paths.hpp).
#ifndef SPORTPOSE_TEST_CLI_RUNNER_HPP
#define SPORTPOSE_TEST_CLI_RUNNER_HPP

#include <sys/wait.h>

#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "test_files.hpp"
#include "test_paths.hpp"

namespace sportpose_test {

struct CliRun
{
    int exit_code = -1;
    std::string out, err;
};

inline std::string shellQuote(const std::string& word)
{
    std::string q = "'";
    for (char c : word)
        q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

//! Runs a shell command with no standard input; captures its exit code, stdout and stderr.
inline CliRun runCommand(const std::string& command)
{
    static int counter = 0;
    const std::string base = ::testing::TempDir() + "sportpose_cmd_" + std::to_string(::getpid()) + "_" +
                             std::to_string(counter++);
    const std::string out_path = base + ".out", err_path = base + ".err";
    const std::string redirected = command + " < /dev/null > " + shellQuote(out_path) + " 2> " + shellQuote(err_path);
    const int status = std::system(redirected.c_str());
    CliRun r;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = readFile(out_path);
    r.err = readFile(err_path);
    std::remove(out_path.c_str());
    std::remove(err_path.c_str());
    return r;
}

#ifdef SPORTPOSE_HAVE_CLI
//! Runs `sportpose <args>`.
inline CliRun runCli(const std::vector<std::string>& args)
{
    std::string command = shellQuote(cliPath());
    for (const std::string& a : args)
        command += " " + shellQuote(a);
    return runCommand(command);
}

//! A run that failed as a tool must on bad input: exit `code`, nothing on stdout, one `error: ...` line on stderr.
inline void expectOneErrorLine(const CliRun& r, int code, const std::string& context)
{
    EXPECT_EQ(r.exit_code, code) << context << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << context << ": stdout: " << r.out;
    std::istringstream in(r.err);
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line);)
        lines.push_back(line);
    ASSERT_EQ(lines.size(), 1u) << context << ": stderr: " << r.err;
    EXPECT_EQ(lines[0].rfind("error: ", 0), 0u) << context << ": " << lines[0];
}
#endif

}  // namespace sportpose_test

#endif
