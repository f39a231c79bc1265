// This file is part of sportpose. Tests of the limb search of propagateSkeleton(): a textured bar turned about its
// near end is found at its turn, a bar replaced by other texture matches no turn clearly, and the strip stays on
// the bar.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "limb_turn_search.hpp"

using namespace cv;
using namespace cv::sportpose;
using namespace cv::sportpose::detail;

namespace {

Mat noiseTexture(Size size, uint64_t seed, double mean)
{
    RNG rng(seed);
    Mat noise(size, CV_32F);
    rng.fill(noise, RNG::NORMAL, 0, 1);
    GaussianBlur(noise, noise, Size(), 1.5);
    normalize(noise, noise, mean - 50, mean + 50, NORM_MINMAX);
    Mat out;
    noise.convertTo(out, CV_8U);
    return out;
}

// A frame of background texture with a bar 10 px wide, 44 px long from `pivot` in `direction` (radians), its own
// texture moving rigidly with it.
Mat barFrame(const Mat& background, const Mat& bar, Point2f pivot, double direction)
{
    Mat frame = background.clone();
    const Point2f u((float)std::cos(direction), (float)std::sin(direction)), v(-u.y, u.x);
    const Point2f origin = pivot - v * 5.f;
    const Mat M = (Mat_<double>(2, 3) << u.x, v.x, origin.x, u.y, v.y, origin.y);
    warpAffine(bar, frame, M, frame.size(), INTER_LINEAR, BORDER_TRANSPARENT);
    return frame;
}

}  // namespace

TEST(Sportpose_LimbTurnSearch, findsTheTurnOfATexturedBarAboutItsNearEnd)
{
    const Mat background = noiseTexture(Size(200, 160), 1, 90);
    const Mat bar = noiseTexture(Size(44, 10), 2, 160);
    const Point2f pivot(80, 40);
    const double before = 1.2;
    const Rect whole(0, 0, 200, 160);
    const LimbSearchFrame first = limbSearchFrame(barFrame(background, bar, pivot, before), whole);
    const Point2f end = pivot + Point2f((float)std::cos(before), (float)std::sin(before)) * 44.f;
    const LimbStrip strip = limbStrip(first, pivot, end, 0.035);
    ASSERT_TRUE(strip.valid());
    EXPECT_NEAR(strip.direction, before, 1e-6);
    EXPECT_NEAR(strip.length, 44, 1e-4);
    for (double turn : {-0.25, -0.08, 0.0, 0.11, 0.3})
    {
        // The bar turns and its pivot moves: the search is told where the pivot is now.
        const Point2f moved_pivot = pivot + Point2f(3, -2);
        const LimbSearchFrame next = limbSearchFrame(barFrame(background, bar, moved_pivot, before + turn), whole);
        const LimbTurn found = searchLimbTurn({&strip}, next, moved_pivot, before, strip.length);
        const double after = before + turn;
        const Point2f truth = moved_pivot + Point2f((float)std::cos(after), (float)std::sin(after)) * 44.f;
        EXPECT_LT(norm(found.child - truth), 0.75) << "turn " << turn;
        EXPECT_LT(found.cost, 0.1 * found.typical) << "turn " << turn;
    }
}

TEST(Sportpose_LimbTurnSearch, aBarHiddenByOtherTextureMatchesNoTurnClearly)
{
    const Mat background = noiseTexture(Size(200, 160), 3, 90);
    const Mat bar = noiseTexture(Size(44, 10), 4, 160), other = noiseTexture(Size(44, 10), 5, 160);
    const Point2f pivot(80, 40);
    const double direction = 0.9;
    const LimbSearchFrame first = limbSearchFrame(barFrame(background, bar, pivot, direction), Rect(20, 0, 180, 160));
    const Point2f end = pivot + Point2f((float)std::cos(direction), (float)std::sin(direction)) * 44.f;
    const LimbStrip strip = limbStrip(first, pivot, end, 0.035);
    // Another limb of the same colour in front of it: no turn matches much better than the rest.
    const LimbSearchFrame next = limbSearchFrame(barFrame(background, other, pivot, direction), Rect(0, 0, 400, 400));
    const LimbTurn found = searchLimbTurn({&strip}, next, pivot, direction, strip.length);
    EXPECT_GT(found.cost, 0.35 * found.typical);
}

TEST(Sportpose_LimbTurnSearch, aStripStaysOnTheBarAndNeedsASegmentLongEnough)
{
    const LimbSearchFrame frame = limbSearchFrame(Mat(100, 100, CV_8U, Scalar(128)), Rect(0, 0, 100, 100));
    const LimbStrip strip = limbStrip(frame, Point2f(20, 20), Point2f(20, 64), 0.035);
    ASSERT_TRUE(strip.valid());
    for (const Point2f& at : strip.at)
    {
        EXPECT_GE(at.x, 0.15f - 1e-6f);
        EXPECT_LE(at.x, 0.85f + 1e-6f);
        EXPECT_LE(std::abs(at.y), 2.f);  // 3.5 % of 44 px either side, rounded
    }
    EXPECT_FALSE(limbStrip(frame, Point2f(20, 20), Point2f(24, 23), 0.035).valid()) << "5 px: no strip";
    EXPECT_FALSE(limbStrip(frame, Point2f(-200, 20), Point2f(-150, 20), 0.035).valid()) << "outside the frame";
}
