// This file is part of sportpose. Test helper: how much of a statistical test a run affords.
#ifndef SPORTPOSE_TEST_BUDGET_HPP
#define SPORTPOSE_TEST_BUDGET_HPP

#include <cstdlib>

namespace sportpose_test {

//! scripts/test sets SPORTPOSE_LONG_TESTS for the Release suite, which runs every trial and every accuracy
//! comparison. The sanitizer suite runs without it: there the fits are 10-15 times slower, and what it looks for
//! (memory and undefined-behaviour errors) the first trials exercise as well as all of them.
inline bool longTests()
{
    return std::getenv("SPORTPOSE_LONG_TESTS") != nullptr;
}

//! The number of trials of a statistical test: `all` in the long run, else the first `short_run`. Trials draw from
//! one generator in turn, so the short run's trials are the long run's first ones and pass the same thresholds.
inline int trials(int all, int short_run = 1)
{
    return longTests() ? all : short_run;
}

}  // namespace sportpose_test

#endif
