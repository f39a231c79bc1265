// This file is part of sportpose. Test helper: a synthetic broadcast clip (synthetic truth). A lined, textured soccer
// pitch filmed by a camera that pans and zooms on a fixed head, with players as blobs running across it, rendered
// with cv::warpPerspective and written as MPEG-4; the scene a user would mark on it (template lines at chosen
// frames, the players' heads and ankles at their first and last frame).
#ifndef SPORTPOSE_TEST_SYNTHETIC_PITCH_VIDEO_HPP
#define SPORTPOSE_TEST_SYNTHETIC_PITCH_VIDEO_HPP

#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/sportpose.hpp>
#include <opencv2/videoio.hpp>

#include "synthetic_fields.hpp"
#include "synthetic_views.hpp"

namespace sportpose_test {

struct PitchClip
{
    cv::Size size{320, 180};
    int frames = 40;
    double fps = 25;
    cv::Vec3d head{52.5, -40, 16};             //!< the camera's fixed centre, world (= soccer floor) metres
    cv::Point2d aim_from{34, 30}, aim_to{64, 36};  //!< floor points at the image centre at the first and last frame
    double focal_from = 560, focal_to = 560 * 1.3;  //!< pixels: 30 % zoom over the clip
    std::vector<cv::sportpose::PinholeCamera> cameras;  //!< the truth, one per frame
    struct Runner
    {
        cv::Point2d from, velocity;  //!< floor metres, metres per frame
    };
    std::vector<Runner> runners{{{30, 25}, {0.25, 0.05}}, {{45, 40}, {0.15, -0.1}}, {{38, 15}, {0.3, 0.0}},
                                {{55, 30}, {0.2, 0.12}}};

    cv::Point2d runnerAt(size_t r, int frame) const { return runners[r].from + runners[r].velocity * frame; }
};

//! The truth cameras of @p clip: the aim and the focal (log scale) moving smoothly from first to last frame.
inline void pitchClipCameras(PitchClip& clip)
{
    clip.cameras.clear();
    const cv::Point2d pp((clip.size.width - 1) * 0.5, (clip.size.height - 1) * 0.5);
    for (int f = 0; f < clip.frames; ++f)
    {
        // An ease-in-out pan, as an operator starts and stops it.
        const double s = double(f) / (clip.frames - 1), t = 0.5 - 0.5 * std::cos(CV_PI * s);
        const cv::Point2d aim = clip.aim_from + (clip.aim_to - clip.aim_from) * t;
        const double focal = clip.focal_from * std::pow(clip.focal_to / clip.focal_from, s);
        clip.cameras.push_back(lookAtCamera(focal, pp, clip.head, cv::Vec3d(aim.x, aim.y, 0), 0.01 * s));
    }
}

/** The floor texture: grass with mowing stripes and blurred noise, the soccer template's lines and circles in
white, at @p px_per_m pixels a metre over [-margin, 105 + margin] x [-margin, 68 + margin]; @p texture_H_world
maps world floor (x, y, 1) to its pixels. */
inline cv::Mat pitchTexture(double px_per_m, double margin, cv::Matx33d& texture_H_world, unsigned seed = 7)
{
    const cv::sportpose::FieldTemplate soccer = shippedField("soccer");
    texture_H_world = cv::Matx33d(px_per_m, 0, margin * px_per_m, 0, px_per_m, margin * px_per_m, 0, 0, 1);
    const cv::Size size((int)std::ceil((105 + 2 * margin) * px_per_m), (int)std::ceil((68 + 2 * margin) * px_per_m));
    cv::Mat noise(size, CV_32F);
    cv::RNG rng(seed);
    rng.fill(noise, cv::RNG::NORMAL, 0, 1);
    cv::GaussianBlur(noise, noise, cv::Size(), 0.25 * px_per_m);
    cv::normalize(noise, noise, -1, 1, cv::NORM_MINMAX);
    cv::Mat green(size, CV_8UC3);
    for (int v = 0; v < size.height; ++v)
        for (int u = 0; u < size.width; ++u)
        {
            const double x = u / px_per_m - margin;
            const double stripe = (int)std::floor(x / 5.5) % 2 == 0 ? 12 : -12;
            const double n = 45 * noise.at<float>(v, u);
            green.at<cv::Vec3b>(v, u) = cv::Vec3b(cv::saturate_cast<uchar>(40 + 0.5 * n + 0.3 * stripe),
                                                  cv::saturate_cast<uchar>(120 + n + stripe),
                                                  cv::saturate_cast<uchar>(50 + 0.5 * n + 0.3 * stripe));
        }
    const auto tex = [&](const cv::Point2d& p) {
        const cv::Vec3d t = texture_H_world * cv::Vec3d(p.x, p.y, 1);
        return cv::Point((int)std::lround(t[0] * 16), (int)std::lround(t[1] * 16));
    };
    const int width = std::max(1, (int)std::lround(0.12 * px_per_m));
    const cv::Scalar white(235, 240, 235);
    for (const cv::sportpose::FieldLine& l : soccer.lines)
        cv::line(green, tex(l.a), tex(l.b), white, width, cv::LINE_AA, 4);
    for (const cv::sportpose::FieldCircle& c : soccer.circles)
        cv::circle(green, tex(c.centre), (int)std::lround(c.radius * px_per_m * 16), white, width, cv::LINE_AA, 4);
    return green;
}

/** Frame @p f of @p clip on @p texture (pitchTexture()): drawn at twice the size and averaged down, as a camera's
sensor integrates over a pixel. */
inline cv::Mat renderPitchFrame(const PitchClip& clip, int f, const cv::Mat& texture, const cv::Matx33d& texture_H_world)
{
    // A pixel u of the clip covers the big pixels 2u and 2u + 1: their centre is 2u + 0.5.
    const cv::Matx33d big_H_image(2, 0, 0.5, 0, 2, 0.5, 0, 0, 1);
    const cv::Size big(2 * clip.size.width, 2 * clip.size.height);
    const cv::sportpose::PinholeCamera& c = clip.cameras[(size_t)f];
    const cv::Matx33d R = c.R();
    const cv::Matx33d image_H_world =
        c.K() * cv::Matx33d(R(0, 0), R(0, 1), c.tvec[0], R(1, 0), R(1, 1), c.tvec[1], R(2, 0), R(2, 1), c.tvec[2]);
    cv::Mat frame;
    cv::warpPerspective(texture, frame, cv::Mat(big_H_image * image_H_world * texture_H_world.inv()), big,
                        cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(70, 60, 80));
    // The players: dark blobs from the floor to 1.8 m, half a metre wide.
    for (size_t r = 0; r < clip.runners.size(); ++r)
    {
        const cv::Point2d p = clip.runnerAt(r, f);
        const cv::Point2d foot = c.project(cv::Vec3d(p.x, p.y, 0)), top = c.project(cv::Vec3d(p.x, p.y, 1.8));
        const cv::Point2d side = c.project(cv::Vec3d(p.x + 0.5, p.y, 0.9)) - c.project(cv::Vec3d(p.x, p.y, 0.9));
        const cv::Point2d centre = (foot + top) * 0.5;
        const cv::Point2d bc(2 * centre.x + 0.5, 2 * centre.y + 0.5);
        cv::ellipse(frame, cv::RotatedRect(bc, cv::Size2f((float)(2 * cv::norm(side)), (float)(2 * cv::norm(top - foot))),
                                           0.f),
                    r % 2 ? cv::Scalar(30, 30, 200) : cv::Scalar(200, 200, 40), cv::FILLED, cv::LINE_AA);
    }
    cv::Mat small;
    cv::resize(frame, small, clip.size, 0, 0, cv::INTER_AREA);
    return small;
}

/** Renders @p clip into @p path (MPEG-4 part 2 through cv::VideoWriter); false when no writer could be opened.
With @p interlaced, @p clip's frames are fields: frame k of the video weaves the top rows of field 2k and the
bottom rows of field 2k + 1, at half @p clip's rate, as an interlaced camera takes them. */
inline bool writePitchClip(const PitchClip& clip, const std::string& path, bool interlaced = false)
{
    cv::Matx33d texture_H_world;
    const cv::Mat texture = pitchTexture(12, 20, texture_H_world);
    cv::VideoWriter writer(path, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), interlaced ? clip.fps / 2 : clip.fps,
                           clip.size);
    if (!writer.isOpened())
        return false;
    writer.set(cv::VIDEOWRITER_PROP_QUALITY, 100);
    for (int f = 0; f < clip.frames; f += interlaced ? 2 : 1)
    {
        cv::Mat frame = renderPitchFrame(clip, f, texture, texture_H_world);
        if (interlaced)
        {
            const cv::Mat bottom = renderPitchFrame(clip, f + 1, texture, texture_H_world);
            for (int r = 1; r < frame.rows; r += 2)
                bottom.row(r).copyTo(frame.row(r));
        }
        writer.write(frame);
    }
    return true;
}

/** The scene a user marks on @p clip: the soccer template's lines and circle (up to 6 points along each, exact) at
@p floor_frames, each runner's head, pelvis and ankles at the first and last frame, camera model "ptz" with a
focal per key-frame, and @p video as its video. */
inline nlohmann::json pitchClipScene(const PitchClip& clip, const std::vector<int>& floor_frames,
                                     const std::string& video, const std::string& template_path)
{
    const cv::sportpose::FieldTemplate soccer = shippedField("soccer");
    std::mt19937 rng(3);
    const auto jp = [](const cv::Point2d& p) { return nlohmann::json{p.x, p.y}; };
    nlohmann::json floor_kf = nlohmann::json::array();
    for (int f : floor_frames)
    {
        const cv::sportpose::FloorFeatures features = fieldFeatures(soccer, clip.cameras[(size_t)f], clip.size, 6, 0.0,
                                                                    rng);
        nlohmann::json lines = nlohmann::json::array(), circles = nlohmann::json::array();
        const auto image = [&](const std::vector<cv::Point2d>& points) {
            nlohmann::json a = nlohmann::json::array();
            for (const cv::Point2d& p : points)
                a.push_back(jp(p));
            return a;
        };
        for (const cv::sportpose::FloorLineFeature& l : features.lines)
            lines.push_back({{"template_line", l.name}, {"image", image(l.image)}});
        for (const cv::sportpose::FloorCircleFeature& c : features.circles)
            circles.push_back({{"template_circle", c.name}, {"image", image(c.image)}});
        floor_kf.push_back({{"frame", f}, {"lines", lines}, {"circles", circles}});
    }
    nlohmann::json players = nlohmann::json::array();
    for (size_t r = 0; r < clip.runners.size(); ++r)
    {
        nlohmann::json keyframes = nlohmann::json::array();
        for (int f : {0, clip.frames - 1})
        {
            const cv::sportpose::PinholeCamera& c = clip.cameras[(size_t)f];
            const cv::Point2d p = clip.runnerAt(r, f);
            const auto at = [&](double dx, double z) { return jp(c.project(cv::Vec3d(p.x + dx, p.y, z))); };
            keyframes.push_back({{"frame", f},
                                 {"keypoints", {{"head", at(0, 1.65)}, {"pelvis", at(0, 0.95)},
                                                {"l_ankle", at(-0.1, 0.08)}, {"r_ankle", at(0.1, 0.08)}}}});
        }
        players.push_back({{"id", "p" + std::to_string(r + 1)}, {"stature", 1.8}, {"keyframes", keyframes}});
    }
    return {{"image_size", {clip.size.width, clip.size.height}},
            {"fps", clip.fps},
            {"video", video},
            {"frame_range", {0, clip.frames - 1}},
            {"camera", {{"model", "ptz"}, {"intrinsics", "per_keyframe"}}},
            {"floor", {{"template", template_path}, {"keyframes", floor_kf}}},
            {"players", players}};
}

/** The largest image distance, over the 1 m floor grid that @p truth sees, between @p camera's projection and
@p truth's. */
inline double floorGridMaxError(const cv::sportpose::PinholeCamera& truth, const cv::sportpose::PinholeCamera& camera,
                                const cv::Size& size)
{
    double worst = 0;
    for (double a = -20; a <= 125; a += 1)
        for (double b = -20; b <= 88; b += 1)
        {
            cv::Point2d u;
            if (seen(truth, size, cv::Point2d(a, b), u))
                worst = std::max(worst, cv::norm(camera.project(cv::Vec3d(a, b, 0)) - u));
        }
    return worst;
}

}  // namespace sportpose_test

#endif
