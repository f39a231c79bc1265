// This file is part of sportpose. `sportpose_eval_propagation`: how well marks are carried by optical flow.
//   sportpose_eval_propagation --synthetic [--seeds FIRST COUNT] [--frames N] [--jog] [--height PX] [--per-joint]
//     textured figures PX tall (default 180) walking (or jogging) on a panning floor (test/synthetic_video.hpp):
//     every joint carried N frames (default 5) from the first frame of each clip, against the truth there
//     (--per-joint: also each of the 14 joints apart);
//   sportpose_eval_propagation --write-clip DIR [--seed S]
//     a walking clip of 26 frames as DIR/frame_%04d.png and DIR/scene.json marking both figures' true joints and
//     the floor rectangle (moving with the pan) on every fifth frame (for `sportpose_annotate --measure-clicks`);
//   sportpose_eval_propagation --scene SCENE --video V
//     each player's marks carried from each of its key-frames to the next, against the marks there.
// Both with propagateSkeleton() and propagateKeypoints(); `--params FILE` reads their KeypointPropagationParams
// (YAML, JSON or XML, as KeypointPropagationParams::write writes them). The figures of doc/annotator.md come from
// here.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include <fstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/sportpose/keypoint_propagation.hpp>
#include <opencv2/sportpose/scene.hpp>
#include <opencv2/videoio.hpp>

#include "synthetic_video.hpp"

using namespace cv;
using namespace cv::sportpose;

namespace {

struct Tally
{
    std::vector<double> errors;  // of the carried points, pixels
    int lost = 0;
    void print(const char* what) const
    {
        std::vector<double> e = errors;
        std::sort(e.begin(), e.end());
        const int total = (int)e.size() + lost;
        auto within = [&](double px) {
            return (double)(std::upper_bound(e.begin(), e.end(), px) - e.begin());
        };
        std::printf("%-22s %4d points: carried %5.1f %%; within 3 px %5.1f %% of all, %5.1f %% of carried; "
                    "within 5 px %5.1f %% of all; median error of carried %.2f px\n",
                    what, total, 100.0 * e.size() / std::max(1, total), 100.0 * within(3) / std::max(1, total),
                    100.0 * within(3) / std::max<size_t>(1, e.size()), 100.0 * within(5) / std::max(1, total),
                    e.empty() ? 0.0 : e[e.size() / 2]);
    }
};

void carry(const std::vector<Mat>& frames, const std::vector<Point2f>& from, const std::vector<Vec2i>& bones,
           bool skeleton, const KeypointPropagationParams& params, std::vector<Point2f>& carried,
           std::vector<uchar>& status)
{
    if (skeleton)
        propagateSkeleton(frames, from, bones, carried, status, noArray(), params);
    else
        propagateKeypoints(frames, from, carried, status, noArray(), params);
}

int synthetic(uint64_t first, int count, int frames, bool jog, double height_px, bool per_joint,
              const KeypointPropagationParams& params)
{
    sportpose_test::SyntheticVideoSpec spec;
    spec.frames = frames + 1;
    spec.height_px = height_px;
    if (!jog)
        spec.stride_hz = 0.9, spec.thigh_swing_deg = 22;
    for (bool skeleton : {true, false})
    {
        Tally all, seen;
        std::vector<Tally> joint(FEATURE_COUNT);
        for (uint64_t seed = first; seed < first + count; ++seed)
        {
            const sportpose_test::SyntheticVideo v = sportpose_test::renderSyntheticVideo(spec, seed);
            for (size_t k = 0; k < v.truth[0].size(); ++k)
            {
                std::vector<Point2f> carried;
                std::vector<uchar> status;
                carry(v.frames, v.truth[0][k], posingFeatureBones(), skeleton, params, carried, status);
                for (int j = 0; j < FEATURE_COUNT; ++j)
                {
                    const bool visible = v.visible.front()[k][j] && v.visible.back()[k][j];
                    for (Tally* t : {&all, visible ? &seen : nullptr, &joint[j]})
                        if (t)
                        {
                            if (status[j])
                                t->errors.push_back(norm(carried[j] - v.truth.back()[k][j]));
                            else
                                ++t->lost;
                        }
                }
            }
        }
        std::printf("%s, %s, %d frames, seeds %llu..%llu:\n", jog ? "jog" : "walk",
                    skeleton ? "propagateSkeleton" : "propagateKeypoints", frames, (unsigned long long)first,
                    (unsigned long long)(first + count - 1));
        all.print("  every joint");
        seen.print("  seen at both ends");
        for (int j = 0; per_joint && j < FEATURE_COUNT; ++j)
            joint[j].print(("    " + posingFeatureName(j)).c_str());
    }
    return 0;
}

int sceneMarks(const std::string& scene_path, const std::string& video, const KeypointPropagationParams& params)
{
    const Scene scene = readScene(scene_path);
    VideoCapture capture(video);
    std::vector<Mat> grey;
    for (Mat f; capture.read(f) && !f.empty();)
    {
        Mat g;
        cvtColor(f, g, COLOR_BGR2GRAY);
        grey.push_back(g);
    }
    if (grey.empty())
    {
        std::cerr << "error: " << video << ": no frame read\n";
        return 2;
    }
    for (bool skeleton : {true, false})
    {
        Tally tally;
        std::printf("%s, each key-frame's marks carried to the next key-frame:\n",
                    skeleton ? "propagateSkeleton" : "propagateKeypoints");
        for (const ScenePlayer& p : scene.players)
            for (size_t k = 0; k + 1 < p.keyframes.size(); ++k)
            {
                const ScenePlayerKeyframe &a = p.keyframes[k], &b = p.keyframes[k + 1];
                std::vector<int> features, index_of(FEATURE_COUNT, -1);
                std::vector<Point2f> from;
                for (int f = 0; f < FEATURE_COUNT; ++f)
                    if (a.marked[f] && b.marked[f])
                    {
                        index_of[f] = (int)from.size();
                        features.push_back(f);
                        from.emplace_back((float)a.keypoints[f].x, (float)a.keypoints[f].y);
                    }
                std::vector<Vec2i> bones;
                for (const Vec2i& bone : posingFeatureBones())
                    if (index_of[bone[0]] >= 0 && index_of[bone[1]] >= 0)
                        bones.emplace_back(index_of[bone[0]], index_of[bone[1]]);
                std::vector<Mat> run(grey.begin() + a.frame, grey.begin() + b.frame + 1);
                std::vector<Point2f> carried;
                std::vector<uchar> status;
                carry(run, from, bones, skeleton, params, carried, status);
                Tally one;
                for (size_t i = 0; i < features.size(); ++i)
                {
                    const Point2d mark = b.keypoints[features[i]];
                    for (Tally* t : {&tally, &one})
                    {
                        if (status[i])
                            t->errors.push_back(norm(Point2d(carried[i].x, carried[i].y) - mark));
                        else
                            ++t->lost;
                    }
                }
                one.print(format("  %s %d -> %d", p.id.c_str(), a.frame, b.frame).c_str());
            }
        tally.print("  all");
    }
    return 0;
}

int writeClip(const std::string& dir, uint64_t seed)
{
    sportpose_test::SyntheticVideoSpec spec;
    spec.frames = 26;
    spec.stride_hz = 0.9, spec.thigh_swing_deg = 22;
    const sportpose_test::SyntheticVideo v = sportpose_test::renderSyntheticVideo(spec, seed);
    for (size_t f = 0; f < v.frames.size(); ++f)
        if (!imwrite(dir + format("/frame_%04d.png", (int)f), v.frames[f]))
            throw std::runtime_error(dir + ": cannot write the frames there");
    std::ofstream scene(dir + "/scene.json");
    scene << "{\"format\": \"sportpose-scene\", \"version\": 1, \"image_size\": [640, 480], \"fps\": 25,\n"
             " \"video\": \"frame_%04d.png\", \"frame_range\": [0, 25],\n"
             " \"floor\": {\"rectangle\": [20, 10], \"keyframes\": [";
    // The panning camera: the floor moves left by pan_px a frame, its corners with it.
    for (int f = 0; f < spec.frames; f += 5)
    {
        const double x = -spec.pan_px * f;
        scene << (f ? ",\n   " : "\n   ") << "{\"frame\": " << f << ", \"corners\": [["
              << format("%.2f, 400], [%.2f, 400], [%.2f, 250], [%.2f, 250]]}", 100 + x, 540 + x, 450 + x, 190 + x);
    }
    scene << "]},\n \"players\": [";
    for (size_t k = 0; k < v.truth[0].size(); ++k)
    {
        scene << (k ? ",\n  " : "\n  ") << "{\"id\": \"p" << k + 1 << "\", \"keyframes\": [";
        for (int f = 0; f < spec.frames; f += 5)
        {
            scene << (f ? ",\n    " : "\n    ") << "{\"frame\": " << f << ", \"keypoints\": {";
            for (int j = 0; j < FEATURE_COUNT; ++j)
                scene << (j ? ", " : "") << "\"" << posingFeatureName(j) << "\": [" << std::lround(v.truth[f][k][j].x)
                      << ", " << std::lround(v.truth[f][k][j].y) << "]";
            scene << "}}";
        }
        scene << "]}";
    }
    scene << "\n ]\n}\n";
    return scene ? 0 : 2;
}

}  // namespace

int main(int argc, char** argv)
{
    std::vector<std::string> a(argv + 1, argv + argc);
    try
    {
        KeypointPropagationParams params;
        for (size_t i = 0; i + 1 < a.size(); ++i)
            if (a[i] == "--params")
            {
                FileStorage fs(a[i + 1], FileStorage::READ);
                if (!fs.isOpened())
                    throw std::runtime_error(a[i + 1] + ": cannot be read as parameters");
                params.read(fs.root());
                a.erase(a.begin() + i, a.begin() + i + 2);
                break;
            }
        if (!a.empty() && a[0] == "--synthetic")
        {
            uint64_t first = 1000;
            int count = 12, frames = 5;
            bool jog = false, per_joint = false;
            double height_px = sportpose_test::SyntheticVideoSpec().height_px;
            for (size_t i = 1; i < a.size(); ++i)
            {
                if (a[i] == "--seeds" && i + 2 < a.size())
                    first = std::stoull(a[i + 1]), count = std::stoi(a[i + 2]), i += 2;
                else if (a[i] == "--frames" && i + 1 < a.size())
                    frames = std::stoi(a[++i]);
                else if (a[i] == "--jog")
                    jog = true;
                else if (a[i] == "--per-joint")
                    per_joint = true;
                else if (a[i] == "--height" && i + 1 < a.size())
                    height_px = std::stod(a[++i]);
                else
                    throw std::runtime_error("unknown option " + a[i]);
            }
            return synthetic(first, count, frames, jog, height_px, per_joint, params);
        }
        if (!a.empty() && a[0] == "--write-clip" && a.size() >= 2)
            return writeClip(a[1], a.size() == 4 && a[2] == "--seed" ? std::stoull(a[3]) : 4000);
        if (a.size() == 4 && a[0] == "--scene" && a[2] == "--video")
            return sceneMarks(a[1], a[3], params);
    }
    catch (const std::exception& e)
    {
        std::cerr << "error: " << e.what() << "\n";
        return 2;
    }
    std::cerr << "usage: sportpose_eval_propagation [--params FILE] --synthetic [--seeds FIRST COUNT] [--frames N]\n"
                 "                                  [--jog] [--height PX] [--per-joint]\n"
                 "       sportpose_eval_propagation --write-clip DIR [--seed S]\n"
                 "       sportpose_eval_propagation [--params FILE] --scene SCENE --video V\n";
    return 2;
}
