// This file is part of sportpose. libFuzzer target of the scene reader: any bytes, as JSON and as YAML, must
// give a Scene or a cv::Exception — never a crash, a hang, a leak or another exception type.
//
// Built by scripts/fuzz with clang (-fsanitize=fuzzer,address,undefined); also built with the test suite as
// `sportpose_fuzz_scene_replay`, which feeds the seed corpus (test/fuzz_corpus/scene) through the same function
// so that every input the fuzzer once found stays a regression test.
#include <cstddef>
#include <cstdint>
#include <string>

#include <opencv2/core/utility.hpp>
#include <opencv2/sportpose/scene.hpp>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    static const bool quiet = [] {
        cv::redirectError([](int, const char*, const char*, const char*, int, void*) { return 0; });
        return true;
    }();
    (void)quiet;
    const std::string text(reinterpret_cast<const char*>(data), size);
    for (bool yaml : {false, true})
    {
        try
        {
            const cv::sportpose::Scene scene = cv::sportpose::parseScene(text, yaml, "fuzz");
            // A scene that was accepted must be usable as documented.
            if (scene.image_size.width <= 0 || scene.image_size.height <= 0 ||
                scene.frame_range[0] > scene.frame_range[1] || (scene.players.empty() && scene.balls.empty()))
                __builtin_trap();
            for (const auto& p : scene.players)
                for (const auto& k : p.keyframes)
                {
                    if (k.keypoints.size() != cv::sportpose::FEATURE_COUNT || k.markedCount() == 0)
                        __builtin_trap();
                    for (int f = 0; f < cv::sportpose::FEATURE_COUNT; ++f)
                        if (k.isSameDepth(f) && (k.depth_hints[f] != 0 || !k.marked[f]))
                            __builtin_trap();
                }
        }
        catch (const cv::Exception&)
        {
        }
    }
    return 0;
}
