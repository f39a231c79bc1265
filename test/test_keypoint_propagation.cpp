// This file is part of sportpose. Tests of propagateKeypoints(): marks carried by optical flow through synthetic
// video whose truth is known (textured figures on a panning floor, test/synthetic_video.hpp), motions whose answer
// is known exactly, occlusion and leaving the image, and bad input.
#include <gtest/gtest.h>

#include <algorithm>

#include <opencv2/imgproc.hpp>
#include <opencv2/sportpose/keypoint_propagation.hpp>

#include "synthetic_video.hpp"

using namespace cv;
using namespace cv::sportpose;
using namespace sportpose_test;

namespace {

enum Method
{
    KEYPOINTS,  // propagateKeypoints(): each joint alone
    SKELETON    // propagateSkeleton(): each bone with its own texture
};

// The share of the figures' joints carried from the first frame of each clip to its last within `px` of the
// truth there, a dropped joint counted as missed (`carried_only`: of the joints carried); with `reverse`, from
// the last frame back to the first.
double shareWithin(const SyntheticVideoSpec& spec, uint64_t first_seed, int clips, Method method, double px,
                   bool reverse = false, bool carried_only = false)
{
    int within = 0, total = 0;
    for (uint64_t seed = first_seed; seed < first_seed + clips; ++seed)
    {
        const SyntheticVideo video = renderSyntheticVideo(spec, seed);
        std::vector<Mat> frames = video.frames;
        if (reverse)
            std::reverse(frames.begin(), frames.end());
        const auto& from = reverse ? video.truth.back() : video.truth.front();
        const auto& to = reverse ? video.truth.front() : video.truth.back();
        for (size_t f = 0; f < from.size(); ++f)
        {
            std::vector<Point2f> carried;
            std::vector<uchar> status;
            if (method == SKELETON)
                propagateSkeleton(frames, from[f], posingFeatureBones(), carried, status);
            else
                propagateKeypoints(frames, from[f], carried, status);
            for (size_t j = 0; j < carried.size(); ++j)
            {
                within += status[j] && norm(carried[j] - to[f][j]) <= px;
                total += carried_only ? status[j] : 1;
            }
        }
    }
    return (double)within / std::max(1, total);
}

SyntheticVideoSpec walk()
{
    SyntheticVideoSpec spec;  // 180 px figures at 6 px a frame, a panning camera, 25 fps
    spec.stride_hz = 0.9;
    spec.thigh_swing_deg = 22;
    return spec;
}

// Regression floors on clips never looked at while the defaults were chosen (seeds 1000 on; the parameters were
// compared on seeds 1-30). doc/annotator.md holds the carried joints against 90 % within 3 px; of all the joints a
// share is hidden on the far side of the body, which no tracker carries.
TEST(Sportpose_KeypointPropagation, carriesMostJointsOfWalkingAndJoggingFiguresWithinThreePixelsOverFiveFrames)
{
    EXPECT_GE(shareWithin(walk(), 1000, 12, SKELETON, 3.0), 0.75);
    EXPECT_GE(shareWithin(walk(), 1000, 12, SKELETON, 3.0, false, true), 0.86);
    EXPECT_GE(shareWithin(SyntheticVideoSpec(), 1000, 12, SKELETON, 3.0), 0.72);  // a jog
    EXPECT_GE(shareWithin(SyntheticVideoSpec(), 1000, 12, SKELETON, 3.0, false, true), 0.90);
    // Each joint alone carries fewer.
    EXPECT_GE(shareWithin(walk(), 1000, 12, KEYPOINTS, 3.0), 0.62);
    EXPECT_GE(shareWithin(walk(), 1000, 12, KEYPOINTS, 3.0, false, true), 0.84);
}

// A figure standing still while the camera pans: every limb moves with the trunk, and every joint is carried
// (the check that drops a limb moving with the trunk behind it needs another limb moving on its own).
TEST(Sportpose_KeypointPropagation, aFigureStandingStillKeepsEveryJoint)
{
    SyntheticVideoSpec spec = walk();
    spec.speed_px = 0;
    spec.stride_hz = 0;
    spec.figures = 1;
    for (uint64_t seed = 1000; seed < 1004; ++seed)
    {
        const SyntheticVideo video = renderSyntheticVideo(spec, seed);
        std::vector<Point2f> carried;
        std::vector<uchar> status;
        propagateSkeleton(video.frames, video.truth.front()[0], posingFeatureBones(), carried, status);
        for (int j = 0; j < FEATURE_COUNT; ++j)
        {
            EXPECT_EQ(status[j], 1) << "seed " << seed << " " << posingFeatureName(j);
            EXPECT_LT(norm(carried[j] - video.truth.back()[0][j]), 1.5)
                << "seed " << seed << " " << posingFeatureName(j);
        }
    }
}

TEST(Sportpose_KeypointPropagation, carriesBackwardWhenTheFramesAreGivenInReverse)
{
    EXPECT_GE(shareWithin(walk(), 2000, 6, SKELETON, 3.0, true), 0.60);
}

Mat texturedImage(Size size, uint64_t seed)
{
    RNG rng(seed);
    Mat noise(size, CV_32F);
    rng.fill(noise, RNG::NORMAL, 0, 1);
    GaussianBlur(noise, noise, Size(), 1.5);
    normalize(noise, noise, 30, 225, NORM_MINMAX);
    Mat out;
    noise.convertTo(out, CV_8U);
    return out;
}

Mat shifted(const Mat& image, Point2d by)
{
    Mat out;
    const Mat M = (Mat_<double>(2, 3) << 1, 0, by.x, 0, 1, by.y);
    warpAffine(image, out, M, image.size(), INTER_LINEAR, BORDER_REFLECT);
    return out;
}

// A joint in no bone is tracked alone, not moved with the trunk: one over a patch that turns plain is dropped while
// the trunk around it is carried.
TEST(Sportpose_KeypointPropagation, aJointInNoBoneIsTrackedAloneBesideATrunk)
{
    const Mat image = texturedImage(Size(320, 240), 12);
    std::vector<Mat> frames;
    for (int f = 0; f <= 3; ++f)
    {
        Mat out = shifted(image, Point2d(2.0 * f, 0));
        if (f >= 2)
            rectangle(out, Rect(135, 75, 30, 30), Scalar(128), FILLED);
        frames.push_back(out);
    }
    // A trunk of four joints in bones, and a fifth joint in none, inside the trunk's hull.
    const std::vector<Point2f> joints = {{120, 60}, {200, 60}, {200, 160}, {120, 160}, {150, 90}};
    const std::vector<Vec2i> bones = {{0, 1}, {1, 2}, {2, 3}, {3, 0}};
    std::vector<Point2f> carried;
    std::vector<uchar> status;
    propagateSkeleton(frames, joints, bones, carried, status);
    for (int i = 0; i < 4; ++i)
    {
        EXPECT_EQ(status[i], 1) << i;
        EXPECT_LT(norm(carried[i] - (joints[i] + Point2f(6, 0))), 0.3) << i;
    }
    EXPECT_EQ(status[4], 0) << "its own window went plain";
}

TEST(Sportpose_KeypointPropagation, aStillImageKeepsEveryPointAndATranslationMovesThemBy)
{
    const Mat image = texturedImage(Size(320, 240), 7);
    const std::vector<Point2f> points = {{60.5f, 50.25f}, {160, 120}, {250, 200}, {100, 180}};
    std::vector<Point2f> carried;
    std::vector<uchar> status;
    std::vector<float> errors;
    propagateKeypoints(std::vector<Mat>{image, image, image}, points, carried, status, errors);
    ASSERT_EQ(carried.size(), points.size());
    for (size_t i = 0; i < points.size(); ++i)
    {
        EXPECT_EQ(status[i], 1);
        EXPECT_LT(norm(carried[i] - points[i]), 0.01);
        EXPECT_GE(errors[i], 0.f);
        EXPECT_LT(errors[i], 0.01f);
    }
    // Five steps of (2.5, -1.75) px: the points end 12.5, -8.75 px on, to a tenth of a pixel (the shifted frames
    // are interpolated).
    std::vector<Mat> frames;
    for (int f = 0; f <= 5; ++f)
        frames.push_back(shifted(image, Point2d(2.5 * f, -1.75 * f)));
    propagateKeypoints(frames, points, carried, status);
    for (size_t i = 0; i < points.size(); ++i)
    {
        EXPECT_EQ(status[i], 1) << i;
        EXPECT_LT(norm(carried[i] - (points[i] + Point2f(12.5f, -8.75f))), 0.1) << i;
    }
}

TEST(Sportpose_KeypointPropagation, aSkeletonMovedRigidlyIsCarriedWithItsBones)
{
    // A textured image shifted and turned about a point: every bone moves rigidly, so every joint is carried.
    const Mat image = texturedImage(Size(320, 240), 11);
    std::vector<Mat> frames;
    std::vector<Mat> motions;
    for (int f = 0; f <= 5; ++f)
    {
        Mat M = getRotationMatrix2D(Point2f(160, 120), 1.5 * f, 1.0);
        M.at<double>(0, 2) += 2.0 * f;
        Mat out;
        warpAffine(image, out, M, image.size(), INTER_LINEAR, BORDER_REFLECT);
        frames.push_back(out);
        motions.push_back(M);
    }
    const std::vector<Point2f> joints = {{120, 80}, {150, 100}, {190, 110}, {210, 150}};
    const std::vector<Vec2i> bones = {{0, 1}, {1, 2}, {2, 3}};
    std::vector<Point2f> carried, expected;
    std::vector<uchar> status;
    std::vector<float> errors;
    propagateSkeleton(frames, joints, bones, carried, status, errors);
    transform(joints, expected, motions.back());
    for (size_t i = 0; i < joints.size(); ++i)
    {
        EXPECT_EQ(status[i], 1) << i;
        EXPECT_LT(norm(carried[i] - expected[i]), 0.5) << i;
        EXPECT_GE(errors[i], 0.f);
    }
    // Bones that do not join two of the points are refused.
    EXPECT_THROW(propagateSkeleton(frames, joints, std::vector<Vec2i>{{0, 4}}, carried, status), cv::Exception);
    EXPECT_THROW(propagateSkeleton(frames, joints, std::vector<Vec2i>{{2, 2}}, carried, status), cv::Exception);
    EXPECT_EQ(posingFeatureBones().size(), 13u);
}

TEST(Sportpose_KeypointPropagation, anOccludedPointOrOneLeavingTheImageIsDroppedAndTheRestCarried)
{
    const Mat image = texturedImage(Size(320, 240), 8);
    std::vector<Mat> frames = {image, shifted(image, Point2d(3, 0)), shifted(image, Point2d(6, 0))};
    // On the second frame a plain patch hides the first point: nothing to track there, nothing comes back.
    rectangle(frames[1], Rect(60, 60, 40, 40), Scalar(128), FILLED);
    const std::vector<Point2f> points = {{77, 80}, {200, 150}, {316, 100}, {-4, 10}};
    std::vector<Point2f> carried;
    std::vector<uchar> status;
    std::vector<float> errors;
    propagateKeypoints(frames, points, carried, status, errors);
    EXPECT_EQ(status[0], 0) << "hidden on frame 1";
    EXPECT_EQ(status[1], 1);
    EXPECT_LT(norm(carried[1] - Point2f(206, 150)), 0.1);
    EXPECT_EQ(status[2], 0) << "carried past the right border";
    EXPECT_EQ(status[3], 0) << "outside the first frame";
    EXPECT_EQ(errors[3], -1.f);
    EXPECT_EQ(carried[3], points[3]) << "a dropped point stays where it was last tracked";
    for (const Point2f& c : carried)
        EXPECT_TRUE(std::isfinite(c.x) && std::isfinite(c.y));
    // Colour frames are tracked as their grey version; no point at all is no work.
    std::vector<Mat> colour;
    for (const Mat& f : frames)
    {
        Mat c;
        cvtColor(f, c, COLOR_GRAY2BGR);
        colour.push_back(c);
    }
    std::vector<Point2f> carried_colour;
    propagateKeypoints(colour, points, carried_colour, status);
    EXPECT_LT(norm(carried_colour[1] - carried[1]), 1e-3);
    propagateKeypoints(colour, std::vector<Point2f>(), carried, status);
    EXPECT_TRUE(carried.empty() && status.empty());
}

TEST(Sportpose_KeypointPropagation, refusesBadFramesPointsAndParameters)
{
    const Mat image = texturedImage(Size(64, 48), 9);
    const std::vector<Point2f> points = {{10, 10}};
    std::vector<Point2f> carried;
    std::vector<uchar> status;
    auto throws = [&](const std::vector<Mat>& frames, InputArray p, const KeypointPropagationParams& params) {
        try
        {
            propagateKeypoints(frames, p, carried, status, noArray(), params);
        }
        catch (const cv::Exception&)
        {
            return true;
        }
        return false;
    };
    const KeypointPropagationParams defaults;
    EXPECT_TRUE(throws({image}, points, defaults)) << "one frame";
    EXPECT_TRUE(throws({image, Mat(Size(32, 48), CV_8U, Scalar(0))}, points, defaults)) << "two sizes";
    EXPECT_TRUE(throws({image, Mat(image.size(), CV_16U, Scalar(0))}, points, defaults)) << "16-bit";
    EXPECT_TRUE(throws({image, image}, std::vector<Point2d>{{1, 1}}, defaults)) << "double points";
    EXPECT_TRUE(throws({image, image}, std::vector<Point2f>{{NAN, 1}}, defaults)) << "NaN";
    KeypointPropagationParams even;
    even.window_size = 20;
    EXPECT_TRUE(throws({image, image}, points, even));
    KeypointPropagationParams negative;
    negative.max_forward_backward_px = 0;
    EXPECT_TRUE(throws({image, image}, points, negative));
    KeypointPropagationParams wide;
    wide.limb_strip_half_width = 0.3;
    EXPECT_TRUE(throws({image, image}, points, wide));
    KeypointPropagationParams ratio;
    ratio.max_limb_cost_ratio = std::nan("");
    EXPECT_TRUE(throws({image, image}, points, ratio));
    KeypointPropagationParams trunk;
    trunk.trunk_inlier_px = -1;
    EXPECT_TRUE(throws({image, image}, points, trunk));
    EXPECT_FALSE(throws({image, image}, points, defaults));
}

TEST(Sportpose_KeypointPropagation, paramsWriteAndReadBack)
{
    KeypointPropagationParams p;
    p.window_size = 31;
    p.max_level = 2;
    p.max_forward_backward_px = 0.5;
    p.trunk_inlier_px = 0.8;
    p.limb_strip_half_width = 0.05;
    p.max_limb_cost_ratio = 0.5;
    FileStorage out("params.yml", FileStorage::WRITE | FileStorage::MEMORY);
    out << "propagation" << "{";
    p.write(out);
    out << "}";
    const std::string text = out.releaseAndGetString();
    FileStorage in(text, FileStorage::READ | FileStorage::MEMORY);
    KeypointPropagationParams back;
    back.read(in["propagation"]);
    EXPECT_EQ(back.window_size, 31);
    EXPECT_EQ(back.max_level, 2);
    EXPECT_EQ(back.max_forward_backward_px, 0.5);
    EXPECT_EQ(back.max_iterations, p.max_iterations);
    EXPECT_EQ(back.trunk_inlier_px, 0.8);
    EXPECT_EQ(back.limb_strip_half_width, 0.05);
    EXPECT_EQ(back.max_limb_cost_ratio, 0.5);
    FileStorage bad("%YAML:1.0\npropagation: {window_size: 4}\n", FileStorage::READ | FileStorage::MEMORY);
    KeypointPropagationParams kept;
    EXPECT_THROW(kept.read(bad["propagation"]), cv::Exception);
    EXPECT_EQ(kept.window_size, KeypointPropagationParams().window_size) << "a refused read changes nothing";
}

}  // namespace
