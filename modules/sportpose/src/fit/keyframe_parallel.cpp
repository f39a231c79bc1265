// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "precomp.hpp"
#include "fit/keyframe_parallel.hpp"

#include <exception>

namespace cv {
namespace sportpose {
namespace detail {

void forEachKeyframe(size_t n, const std::function<void(size_t)>& body)
{
    if (n <= 1)
    {
        for (size_t k = 0; k < n; ++k)
            body(k);  // a key-frame alone: no thread to start
        return;
    }
    std::vector<std::exception_ptr> errors(n);
    parallel_for_(Range(0, (int)n), [&](const Range& range) {
        for (int k = range.start; k < range.end; ++k)
        {
            try
            {
                body((size_t)k);
            }
            catch (...)
            {
                errors[k] = std::current_exception();
            }
        }
    });
    for (const std::exception_ptr& e : errors)
        if (e)
            std::rethrow_exception(e);
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
