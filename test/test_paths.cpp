// This file is part of sportpose. The clone-specific paths of test_paths.hpp (compile definitions of this file only).
#include "test_paths.hpp"

namespace sportpose_test {

std::string testDataDir() { return SPORTPOSE_TEST_DATA_DIR; }

std::string sharedDataDir() { return SPORTPOSE_SHARED_DATA_DIR; }

std::string cliPath()
{
#ifdef SPORTPOSE_CLI
    return SPORTPOSE_CLI;
#else
    return "";
#endif
}

}  // namespace sportpose_test
