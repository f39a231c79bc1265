// This file is part of sportpose. Test helper: where this clone's test data, the shared data and the `sportpose`
// tool are. The paths are compile definitions of test/test_paths.cpp alone: they differ from clone to clone, and
// as definitions of every test file they would make each of them miss the compiler cache (scripts/deps.sh).
#ifndef SPORTPOSE_TEST_PATHS_HPP
#define SPORTPOSE_TEST_PATHS_HPP

#include <string>

namespace sportpose_test {

std::string testDataDir();    //!< this clone's test/data
std::string sharedDataDir();  //!< ../shared/data beside the clone (research data, read in place)
std::string cliPath();        //!< the `sportpose` tool; "" when the build has none (SPORTPOSE_HAVE_CLI unset)

}  // namespace sportpose_test

#endif
