// This file is part of sportpose. Floor tracking: the floor's motion measured from frame to frame, chained from the
// key-frames on the camera model, the drift between two key-frames spread (synthetic truth, a rendered MPEG-4 clip).
#include <gtest/gtest.h>

#include <cstdio>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <opencv2/sportpose.hpp>

#include "synthetic_pitch_video.hpp"

using namespace cv;
using namespace cv::sportpose;
using namespace sportpose_test;

namespace {

Matx33d imageHWorld(const PinholeCamera& c)
{
    const Matx33d R = c.R();
    return c.K() * Matx33d(R(0, 0), R(0, 1), c.tvec[0], R(1, 0), R(1, 1), c.tvec[1], R(2, 0), R(2, 1), c.tvec[2]);
}

PitchClip clip()
{
    PitchClip c;
    pitchClipCameras(c);
    return c;
}

// The exact motions of a clip's cameras, optionally each turned by a small rotation (a drift of the tracking).
std::vector<FloorMotion> exactMotions(const PitchClip& clip, double drift_rad = 0)
{
    std::vector<FloorMotion> out;
    Matx33d turn;
    Rodrigues(Vec3d(0, drift_rad, 0.3 * drift_rad), turn);
    for (int f = 1; f < clip.frames; ++f)
    {
        FloorMotion m;
        m.frame = f;
        m.ok = true;
        const PinholeCamera& c = clip.cameras[(size_t)f];
        m.next_H_previous = c.K() * turn * c.K().inv() * imageHWorld(c) * imageHWorld(clip.cameras[(size_t)f - 1]).inv();
        // Points on the floor in both frames, where the motion takes them.
        for (int v = 60; v < 180; v += 30)
            for (int u = 10; u < 320; u += 40)
                m.previous_points.push_back(Point2f((float)u, (float)v));
        for (const Point2f& p : m.previous_points)
        {
            const Vec3d x = m.next_H_previous * Vec3d(p.x, p.y, 1);
            m.next_points.push_back(Point2f((float)(x[0] / x[2]), (float)(x[1] / x[2])));
        }
        out.push_back(m);
    }
    return out;
}

KeyframeCameras anchors(const PitchClip& clip, const std::vector<int>& frames)
{
    KeyframeCameras kc;
    kc.model = CAMERA_MODEL_PTZ;
    for (int f : frames)
    {
        KeyframeCamera k;
        k.frame = f;
        k.camera = clip.cameras[(size_t)f];
        k.from_floor = true;
        kc.cameras.push_back(k);
    }
    return kc;
}

double worstOver(const PitchClip& clip, const KeyframeCameras& kc, int* worst_frame = nullptr)
{
    double worst = 0;
    for (int f = 0; f < clip.frames; ++f)
    {
        const double e = floorGridMaxError(clip.cameras[(size_t)f], kc.at(f), clip.size);
        if (e > worst && worst_frame)
            *worst_frame = f;
        worst = std::max(worst, e);
    }
    return worst;
}

std::string soccerTemplate()
{
    return testDataDir() + "/../../samples/data/fields/soccer.json";
}

}  // namespace

TEST(Sportpose_FloorTracker, trackRecoversAKnownHomography)
{
    Matx33d texture_H_world;
    const Mat texture = pitchTexture(12, 20, texture_H_world);
    const Mat a = texture(Rect(500, 400, 320, 180)).clone();
    // A small turn and zoom about the image centre.
    const Matx33d H = Matx33d(1, 0, 160, 0, 1, 90, 0, 0, 1) * Matx33d(1.01, 0.005, 2.5, -0.004, 1.012, -1.5, 2e-5, 1e-5, 1) *
                      Matx33d(1, 0, -160, 0, 1, -90, 0, 0, 1);
    Mat b;
    warpPerspective(a, b, Mat(H), a.size(), INTER_LINEAR, BORDER_REFLECT);
    const FloorMotion m = FloorTracker::create()->track(a, b);
    ASSERT_TRUE(m.ok);
    EXPECT_GT(m.inliers, 100);
    double worst = 0;
    for (int v = 20; v < 160; v += 20)
        for (int u = 20; u < 300; u += 20)
        {
            const Vec3d t = H * Vec3d(u, v, 1), e = m.next_H_previous * Vec3d(u, v, 1);
            worst = std::max(worst, norm(Point2d(t[0] / t[2] - e[0] / e[2], t[1] / t[2] - e[1] / e[2])));
        }
    EXPECT_LT(worst, 0.1);
    // Nothing to track: not ok, and said so.
    EXPECT_FALSE(FloorTracker::create()->track(Mat(a.size(), CV_8UC3, Scalar::all(90)), b).ok);
}

TEST(Sportpose_FloorTracker, paramsSaveAndLoadAndAreChecked)
{
    FloorTracker::Params p;
    p.max_points = 123;
    p.horizon_margin = 0.2;
    FileStorage out("tracker.yml", FileStorage::WRITE | FileStorage::MEMORY);
    out << "tracker" << "{";
    p.write(out);
    out << "}";
    FileStorage in(out.releaseAndGetString(), FileStorage::READ | FileStorage::MEMORY);
    FloorTracker::Params back;
    back.read(in["tracker"]);
    EXPECT_EQ(back.max_points, 123);
    EXPECT_EQ(back.horizon_margin, 0.2);
    EXPECT_EQ(back.window_px, p.window_px);
    p.window_px = 4;
    EXPECT_THROW(FloorTracker::create(p), cv::Exception);
}

TEST(Sportpose_FloorTracking, exactMotionsFromOneKeyframeGiveTheTruthAtEveryFrame)
{
    const PitchClip c = clip();
    KeyframeCameras kc = anchors(c, {12});
    kc.tracked = anchorFloorMotion(kc, exactMotions(c));
    ASSERT_EQ(kc.tracked.size(), (size_t)c.frames - 1);
    EXPECT_LT(worstOver(c, kc), 1e-4);
    EXPECT_EQ(kc.sourceAt(0), CAMERA_SOURCE_TRACKED);
    EXPECT_EQ(kc.sourceAt(12), CAMERA_SOURCE_MARKED);
    EXPECT_EQ(kc.sourceAt(39), CAMERA_SOURCE_TRACKED);
    for (const TrackedCamera& t : kc.tracked)
        EXPECT_LT(t.residual_px, 1e-3) << "frame " << t.frame;
}

TEST(Sportpose_FloorTracking, theDriftBetweenTwoKeyframesIsSpreadOverTheFramesBetween)
{
    const PitchClip c = clip();
    const std::vector<FloorMotion> drifting = exactMotions(c, 2e-4);  // 0.1 px a frame at this focal
    KeyframeCameras one = anchors(c, {0}), two = anchors(c, {0, 39});
    one.tracked = anchorFloorMotion(one, drifting);
    two.tracked = anchorFloorMotion(two, drifting);
    const double open = floorGridMaxError(c.cameras[30], one.at(30), c.size);
    EXPECT_GT(open, 2.0);  // the drift, not closed
    // Closed on the last frame: the largest error is at most a small fraction of it, half-way.
    EXPECT_LT(worstOver(c, two), 0.2);
    EXPECT_EQ(two.sourceAt(39), CAMERA_SOURCE_MARKED);
    // A motion that could not be measured splits the chain: each side is still tracked from its key-frame.
    std::vector<FloorMotion> broken = exactMotions(c);
    broken[19].ok = false;  // into frame 20
    KeyframeCameras split = anchors(c, {0, 39});
    split.tracked = anchorFloorMotion(split, broken);
    EXPECT_EQ(split.tracked.size(), (size_t)c.frames - 2);
    EXPECT_LT(worstOver(c, split), 1e-4);
    // A static camera has nothing to track.
    KeyframeCameras fixed = anchors(c, {0});
    fixed.model = CAMERA_MODEL_STATIC;
    EXPECT_TRUE(anchorFloorMotion(fixed, drifting).empty());
}

TEST(Sportpose_FloorTracking, maskLeavesOutThePlayersAndWhatLiesAboveTheFloor)
{
    PitchClip c = clip();
    c.head = Vec3d(52.5, -40, 6);  // low: the horizon is in view
    c.aim_from = c.aim_to = Point2d(52.5, 60);
    pitchClipCameras(c);
    const Scene scene = parseScene(pitchClipScene(c, {0, 39}, "clip.mp4", soccerTemplate()).dump(), false, "s.json");
    KeyframeCameras kc = anchors(c, {0, 39});
    const Mat mask = floorTrackingMask(scene, kc, 20);
    ASSERT_EQ(mask.size(), c.size);
    const Vec3d horizon = horizonLine(c.cameras[20]);
    const double v_horizon = -(horizon[0] * 160 + horizon[2]) / horizon[1];
    ASSERT_GT(v_horizon, 10);
    EXPECT_EQ(mask.at<uchar>(std::max(0, (int)v_horizon - 5), 160), 0);
    EXPECT_EQ(mask.at<uchar>(c.size.height - 2, 5), 255);
    // Each runner, half-way between its two marked frames, is masked.
    for (size_t r = 0; r < c.runners.size(); ++r)
    {
        const Point2d p = c.runnerAt(r, 20);
        const Point2d u = c.cameras[20].project(Vec3d(p.x, p.y, 0.9));
        if (Rect(0, 0, c.size.width, c.size.height).contains(Point((int)u.x, (int)u.y)))
        {
            EXPECT_EQ(mask.at<uchar>((int)u.y, (int)u.x), 0) << "runner " << r;
        }
    }
}

TEST(Sportpose_FloorTracking, panningZoomingVideoMarkedOnItsFirstAndLastFrameIsTrackedWithinAPixel)
{
    const PitchClip c = clip();
    const std::string video = ::testing::TempDir() + "sportpose_pitch_pan_zoom.mp4";
    ASSERT_TRUE(writePitchClip(c, video)) << "no MPEG-4 writer";
    const Scene scene =
        parseScene(pitchClipScene(c, {0, c.frames - 1}, video, soccerTemplate()).dump(), false, "pan.json");
    const KeyframeCameras keyframes = solveKeyframeCameras(scene);
    ASSERT_EQ(keyframes.cameras.size(), 2u);
    for (const KeyframeCamera& k : keyframes.cameras)
        ASSERT_LT(floorGridMaxError(c.cameras[(size_t)k.frame], k.camera, c.size), 0.05) << "key-frame " << k.frame;
    const double interpolated = worstOver(c, keyframes);
    const KeyframeCameras tracked = trackFloor(scene.video_path, scene, keyframes);
    EXPECT_EQ(tracked.tracked.size(), (size_t)c.frames - 2);
    int worst_frame = -1;
    const double worst = worstOver(c, tracked, &worst_frame);
    EXPECT_LT(worst, 1.0) << "frame " << worst_frame << "; on the model between the marks: " << interpolated << " px";
    for (const TrackedCamera& t : tracked.tracked)
    {
        EXPECT_EQ(tracked.sourceAt(t.frame), CAMERA_SOURCE_TRACKED);
        EXPECT_LT(t.residual_px, 0.5) << "frame " << t.frame;
    }
    RecordProperty("worst_px", format("%.3f", worst));
    RecordProperty("interpolated_worst_px", format("%.3f", interpolated));
    std::printf("tracked: worst %.3f px (frame %d); interpolated on the model: %.2f px\n", worst, worst_frame,
                interpolated);

    // One marked frame: a measured camera at every other frame, chained from it alone.
    const Scene first_only =
        parseScene(pitchClipScene(c, {0}, video, soccerTemplate()).dump(), false, "pan_first.json");
    const KeyframeCameras from_one = trackFloor(video, first_only, solveKeyframeCameras(first_only));
    EXPECT_EQ(from_one.tracked.size(), (size_t)c.frames - 1);
    const double open = worstOver(c, from_one);
    std::printf("tracked from the first frame alone: worst %.3f px\n", open);
    EXPECT_LT(open, 2.0);
    std::remove(video.c_str());
}

// A pan filmed by an interlaced camera: each frame weaves two fields 20 ms apart. Tracked by its top field, the
// floor is where it was at the top field's instant; tracked woven, every edge is combed. (The fields alone have
// half the rows, and the first frames of the ease-in pan hardly comb: a few pixels, not the progressive clip's 0.75.)
TEST(Sportpose_FloorTracking, anInterlacedPanIsTrackedByItsTopField)
{
    PitchClip fields;  // one camera per field, at 50 fields a second
    fields.frames = 80;
    fields.fps = 50;
    for (PitchClip::Runner& r : fields.runners)
        r.velocity *= 0.5;
    pitchClipCameras(fields);
    PitchClip top = fields;  // the truth of each frame: its top field's
    top.frames = 40;
    top.fps = 25;
    top.cameras.clear();
    for (int f = 0; f < top.frames; ++f)
        top.cameras.push_back(fields.cameras[(size_t)(2 * f)]);
    for (PitchClip::Runner& r : top.runners)
        r.velocity *= 2;
    const std::string video = ::testing::TempDir() + "sportpose_pitch_interlaced.mp4";
    ASSERT_TRUE(writePitchClip(fields, video, true)) << "no MPEG-4 writer";
    VideoCapture capture(video);
    Mat frame;
    for (int f = 0; f <= 20; ++f)  // mid-pan
        ASSERT_TRUE(capture.read(frame));
    EXPECT_TRUE(looksInterlaced(frame));
    Mat deinterlaced;
    keepTopField(frame, deinterlaced);
    EXPECT_FALSE(looksInterlaced(deinterlaced));

    const Scene scene =
        parseScene(pitchClipScene(top, {0, top.frames - 1}, video, soccerTemplate()).dump(), false, "pal.json");
    const KeyframeCameras keyframes = solveKeyframeCameras(scene);
    int worst_frame = -1;
    const double by_field = worstOver(top, trackFloor(video, scene, keyframes), &worst_frame);
    FloorTracker::Params woven_params;
    woven_params.deinterlace = false;
    const double woven = worstOver(top, trackFloor(video, scene, keyframes, woven_params));
    std::printf("interlaced: worst %.3f px by the top field (frame %d), %.3f px woven\n", by_field, worst_frame, woven);
    EXPECT_LT(by_field, 0.9 * woven);
    std::remove(video.c_str());
}

TEST(Sportpose_FloorTracking, aProgressiveFrameIsNotTakenForFields)
{
    const PitchClip c = clip();
    Matx33d texture_H_world;
    const Mat texture = pitchTexture(12, 20, texture_H_world);
    const Mat frame = renderPitchFrame(c, 10, texture, texture_H_world);
    EXPECT_FALSE(looksInterlaced(frame));
    Mat grey;
    cvtColor(frame, grey, COLOR_BGR2GRAY);
    EXPECT_FALSE(looksInterlaced(grey));
    Mat top;
    keepTopField(grey, top);
    ASSERT_EQ(top.size(), grey.size());
    for (int r = 0; r < grey.rows; r += 2)
        EXPECT_EQ(norm(top.row(r), grey.row(r), NORM_INF), 0) << "row " << r;
    EXPECT_THROW(looksInterlaced(Mat(2, 10, CV_8UC1, Scalar(0))), cv::Exception);
    EXPECT_THROW(keepTopField(Mat(4, 4, CV_32F, Scalar(0)), top), cv::Exception);
}

TEST(Sportpose_FloorTracking, aVideoThatCannotServeIsNamed)
{
    const PitchClip c = clip();
    const Scene scene = parseScene(pitchClipScene(c, {0, 39}, "missing.mp4", soccerTemplate()).dump(), false, "s.json");
    const KeyframeCameras kc = solveKeyframeCameras(scene);
    try
    {
        trackFloor("/nonexistent/missing.mp4", scene, kc);
        ADD_FAILURE() << "a missing video was taken";
    }
    catch (const cv::Exception& e)
    {
        EXPECT_NE(e.err.find("missing.mp4"), std::string::npos) << e.err;
    }
    // A video shorter than the scene.
    PitchClip short_clip = c;
    short_clip.frames = 10;
    pitchClipCameras(short_clip);
    const std::string video = ::testing::TempDir() + "sportpose_pitch_short.mp4";
    ASSERT_TRUE(writePitchClip(short_clip, video));
    try
    {
        trackFloor(video, scene, kc);
        ADD_FAILURE() << "a short video was taken";
    }
    catch (const cv::Exception& e)
    {
        EXPECT_NE(e.err.find("ends after 10 frames"), std::string::npos) << e.err;
    }
    std::remove(video.c_str());
}
