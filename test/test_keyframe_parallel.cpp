// This file is part of sportpose. forEachKeyframe: every key-frame once, errors as a loop in order would give them.
#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <vector>

#include <opencv2/core.hpp>

#include "fit/keyframe_parallel.hpp"

using cv::sportpose::detail::forEachKeyframe;

TEST(Sportpose_KeyframeParallel, everyKeyframeIsVisitedOnce)
{
    for (size_t n : {0, 1, 2, 7, 100})
    {
        std::vector<int> visits(n, 0);
        forEachKeyframe(n, [&](size_t k) { ++visits[k]; });
        for (size_t k = 0; k < n; ++k)
            EXPECT_EQ(visits[k], 1) << "key-frame " << k << " of " << n;
    }
}

TEST(Sportpose_KeyframeParallel, theLowestKeyframesErrorIsRethrownAfterEveryOtherRan)
{
    std::atomic<int> ran(0);
    try
    {
        forEachKeyframe(40, [&](size_t k) {
            ++ran;
            if (k == 5 || k == 17 || k == 33)
                CV_Error_(cv::Error::StsBadArg, ("key-frame %d", (int)k));
        });
        FAIL() << "no exception";
    }
    catch (const cv::Exception& e)
    {
        EXPECT_EQ(e.err, "key-frame 5");
    }
    EXPECT_EQ(ran.load(), 40);
    // One key-frame alone runs on the calling thread, its exception as it is.
    EXPECT_THROW(forEachKeyframe(1, [](size_t) { throw std::runtime_error("alone"); }), std::runtime_error);
}
