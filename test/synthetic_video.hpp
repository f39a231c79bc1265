// This file is part of sportpose. Test helper: a synthetic video with known truth for optical-flow tests: textured
// stick figures walking or running over a textured floor while the camera pans, each figure's 14 posing features
// known on every frame. Rendered with OpenCV alone (warpAffine of a texture per body segment).
#ifndef SPORTPOSE_TEST_SYNTHETIC_VIDEO_HPP
#define SPORTPOSE_TEST_SYNTHETIC_VIDEO_HPP

#include <cmath>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/sportpose/body_model.hpp>

namespace sportpose_test {

//! How a synthetic clip moves. The defaults are a jog filmed at 25 fps by a panning broadcast camera.
struct SyntheticVideoSpec
{
    cv::Size size{640, 480};
    int frames = 6;
    int figures = 2;               //!< figures walking towards each other, so that they may cross
    double height_px = 180;        //!< a figure's height, pixels (a player in a wide shot at 720p to 1080p)
    double speed_px = 6;           //!< a figure's speed across the image, pixels per frame (2.5 m/s at 60 px/m, 25 fps)
    double stride_hz = 1.4;        //!< leg cycles per second
    double fps = 25;
    double thigh_swing_deg = 30;   //!< amplitude of a thigh's swing either side of the vertical
    double pan_px = 3;             //!< the camera's pan, pixels per frame (the floor moves the other way)
    double noise_grey = 2;         //!< standard deviation of the sensor noise added to every pixel, grey levels
};

//! The frames and, per frame, per figure, the 14 posing features (PosingFeature order) in pixels.
struct SyntheticVideo
{
    std::vector<cv::Mat> frames;                                 //!< BGR
    std::vector<std::vector<std::vector<cv::Point2f>>> truth;    //!< [frame][figure][feature]
    /** [frame][figure][feature]: whether the point is seen, i.e. on top at its pixel is one of the segments it
    joins (a knee behind the other leg, a hip behind the near thigh, a wrist in front of nothing of its own
    are not). */
    std::vector<std::vector<std::vector<bool>>> visible;
};

namespace synthetic_video_detail {

inline cv::Mat texture(cv::RNG& rng, cv::Size size, const cv::Scalar& base, double contrast, double blur)
{
    cv::Mat noise(size, CV_32FC3);
    rng.fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(1));
    cv::GaussianBlur(noise, noise, cv::Size(), blur);
    cv::normalize(noise, noise, -1, 1, cv::NORM_MINMAX);
    cv::Mat out;
    noise = noise * (contrast / 2) + base;
    noise.convertTo(out, CV_8UC3);
    return out;
}

// A segment from a to b, `width` wide, painted with `tex` moving rigidly with it (the texture's x along the
// segment, its y across; it reaches width / 2 past either end, so that joints are covered by both segments).
inline void paintSegment(cv::Mat& frame, const cv::Mat& tex, cv::Point2f a, cv::Point2f b, float width,
                         cv::Mat& labels, int label)
{
    cv::Point2f u = b - a;
    const float length = std::max(1.f, (float)std::hypot(u.x, u.y));
    u *= 1.f / length;
    const cv::Point2f v(-u.y, u.x);
    const cv::Point2f origin = a - u * (width / 2) - v * (width / 2);
    const cv::Rect source(0, 0, std::min(tex.cols, (int)std::ceil(length + width)), std::min(tex.rows, (int)width));
    // Only the box around the painted rectangle is warped (a whole frame per segment would be slow).
    const cv::Point2f corners[] = {origin, origin + u * (float)source.width, origin + v * (float)source.height,
                                   origin + u * (float)source.width + v * (float)source.height};
    cv::Rect box = cv::boundingRect(std::vector<cv::Point2f>(corners, corners + 4));
    box = (box + cv::Size(2, 2) - cv::Point(1, 1)) & cv::Rect(0, 0, frame.cols, frame.rows);
    if (box.empty())
        return;
    const cv::Mat M = (cv::Mat_<double>(2, 3) << u.x, v.x, origin.x - box.x, u.y, v.y, origin.y - box.y);
    cv::Mat roi = frame(box);
    cv::warpAffine(tex(source), roi, M, box.size(), cv::INTER_LINEAR, cv::BORDER_TRANSPARENT);
    const cv::Point polygon[] = {corners[0], corners[1], corners[3], corners[2]};
    cv::fillConvexPoly(labels, polygon, 4, cv::Scalar(label));
}

}  // namespace synthetic_video_detail

/** A clip of spec.frames frames whose figures are placed by @p seed (start positions, phases, directions,
textures). Each figure is a pelvis moving at spec.speed_px per frame with a small bob, legs swinging at
spec.stride_hz with the knees bending, arms swinging against the legs, a textured trunk and head. */
inline SyntheticVideo renderSyntheticVideo(const SyntheticVideoSpec& spec, uint64_t seed)
{
    using namespace cv::sportpose;
    using namespace synthetic_video_detail;
    cv::RNG rng(seed);
    const double H = spec.height_px;
    const cv::Size floor_size(spec.size.width + (int)std::ceil(std::abs(spec.pan_px) * spec.frames) + 64,
                              spec.size.height);
    const cv::Mat floor = texture(rng, floor_size, cv::Scalar(60, 120, 70), 90, 2.0);
    struct Figure
    {
        cv::Point2f start;
        double direction, phase;
        std::vector<cv::Mat> textures;  // trunk, head, then one per limb segment
    };
    std::vector<Figure> figures;
    for (int k = 0; k < spec.figures; ++k)
    {
        Figure f;
        f.direction = k % 2 == 0 ? 1 : -1;
        // Start apart, walking towards each other: they may cross within a clip.
        const double x0 = f.direction > 0 ? rng.uniform(0.15, 0.45) : rng.uniform(0.55, 0.85);
        f.start = cv::Point2f((float)(x0 * spec.size.width), (float)(rng.uniform(0.45, 0.6) * spec.size.height));
        f.phase = rng.uniform(0.0, 2 * CV_PI);
        const cv::Scalar shirt(rng.uniform(40, 220), rng.uniform(40, 220), rng.uniform(40, 220));
        const cv::Scalar shorts(rng.uniform(20, 200), rng.uniform(20, 200), rng.uniform(20, 200));
        const cv::Scalar skin(90, 130, 180);
        f.textures.push_back(texture(rng, cv::Size((int)H, (int)H), shirt, 110, 1.5));
        f.textures.push_back(texture(rng, cv::Size((int)H, (int)H), skin * 0.8, 90, 1.5));
        for (int s = 0; s < 8; ++s)  // thighs, shanks (shorts, skin), upper arms, forearms
            f.textures.push_back(texture(rng, cv::Size((int)H, (int)H), s < 2 ? shorts : s < 4 ? skin : s < 6 ? shirt : skin,
                                         110, 1.5));
        figures.push_back(f);
    }
    SyntheticVideo video;
    for (int t = 0; t < spec.frames; ++t)
    {
        cv::Mat frame, labels(spec.size, CV_32S, cv::Scalar(-1));
        // The camera pans right: the floor moves left in the image by pan_px a frame (sub-pixel, interpolated).
        const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, -spec.pan_px * t - 32, 0, 1, 0);
        cv::warpAffine(floor, frame, shift, spec.size, cv::INTER_LINEAR, cv::BORDER_REFLECT);
        std::vector<std::vector<cv::Point2f>> truth;
        for (size_t fi = 0; fi < figures.size(); ++fi)
        {
            const Figure& f = figures[fi];
            const int base = 16 * (int)fi;
            const double phi = 2 * CV_PI * spec.stride_hz * t / spec.fps + f.phase;
            const double swing = spec.thigh_swing_deg * CV_PI / 180;
            const float dir = (float)f.direction;
            // The pelvis in the image: the figure's own motion minus the camera's pan, bobbing twice a stride.
            const cv::Point2f pelvis = f.start + cv::Point2f((float)((dir * spec.speed_px - spec.pan_px) * t),
                                                             (float)(0.012 * H * std::cos(2 * phi)));
            auto at = [](cv::Point2f from, double angle, double length) {  // angle from the downward vertical
                return from + cv::Point2f((float)(length * std::sin(angle)), (float)(length * std::cos(angle)));
            };
            std::vector<cv::Point2f> j(FEATURE_COUNT);
            j[FEATURE_PELVIS] = pelvis;
            // Seen three-quarters on: the two sides a little apart in the image.
            const cv::Point2f side((float)(0.05 * H), (float)(0.005 * H));
            j[FEATURE_L_HIP] = pelvis - side;
            j[FEATURE_R_HIP] = pelvis + side;
            const cv::Point2f neck = pelvis + cv::Point2f((float)(dir * 0.03 * H), (float)(-0.30 * H));
            j[FEATURE_L_SHOULDER] = neck - side * 1.6f;
            j[FEATURE_R_SHOULDER] = neck + side * 1.6f;
            j[FEATURE_HEAD] = neck + cv::Point2f((float)(dir * 0.02 * H), (float)(-0.12 * H));
            for (int s = 0; s < 2; ++s)  // left, right
            {
                const double leg = dir * swing * std::sin(phi + s * CV_PI);
                const double knee = 0.5 * swing * (1 + std::sin(phi + s * CV_PI + CV_PI / 2));  // bends behind
                const int hip = s ? FEATURE_R_HIP : FEATURE_L_HIP;
                const int kn = s ? FEATURE_R_KNEE : FEATURE_L_KNEE, an = s ? FEATURE_R_ANKLE : FEATURE_L_ANKLE;
                j[kn] = at(j[hip], leg, 0.245 * H);
                j[an] = at(j[kn], leg - dir * knee, 0.245 * H);
                const double arm = -0.8 * leg;
                const int sh = s ? FEATURE_R_SHOULDER : FEATURE_L_SHOULDER;
                const int el = s ? FEATURE_R_ELBOW : FEATURE_L_ELBOW, wr = s ? FEATURE_R_WRIST : FEATURE_L_WRIST;
                j[el] = at(j[sh], arm, 0.17 * H);
                j[wr] = at(j[el], arm + dir * 0.6, 0.16 * H);
            }
            // Far side first, then trunk and head, then the near side.
            const float limb = (float)(0.055 * H);
            auto legs = [&](int s) {
                const int hip = s ? FEATURE_R_HIP : FEATURE_L_HIP, kn = s ? FEATURE_R_KNEE : FEATURE_L_KNEE;
                const int an = s ? FEATURE_R_ANKLE : FEATURE_L_ANKLE;
                paintSegment(frame, f.textures[2 + s], j[hip], j[kn], limb * 1.2f, labels, base + 2 + s);
                paintSegment(frame, f.textures[4 + s], j[kn], j[an], limb, labels, base + 4 + s);
            };
            auto arms = [&](int s) {
                const int sh = s ? FEATURE_R_SHOULDER : FEATURE_L_SHOULDER, el = s ? FEATURE_R_ELBOW : FEATURE_L_ELBOW;
                const int wr = s ? FEATURE_R_WRIST : FEATURE_L_WRIST;
                paintSegment(frame, f.textures[6 + s], j[sh], j[el], limb * 0.9f, labels, base + 6 + s);
                paintSegment(frame, f.textures[8 + s], j[el], j[wr], limb * 0.8f, labels, base + 8 + s);
            };
            legs(1);
            arms(1);
            paintSegment(frame, f.textures[0], pelvis + cv::Point2f(0, (float)(0.04 * H)), neck, (float)(0.2 * H),
                         labels, base);
            paintSegment(frame, f.textures[1], neck, j[FEATURE_HEAD] + cv::Point2f(0, (float)(-0.02 * H)),
                         (float)(0.1 * H), labels, base + 1);
            legs(0);
            arms(0);
            truth.push_back(j);
        }
        // Which segments each feature joins (by label within a figure), to tell whether it is seen.
        static const std::vector<std::vector<int>> own = {
            {0}, {1}, {0, 2}, {0, 3}, {2, 4}, {3, 5}, {4}, {5}, {0, 6}, {0, 7}, {6, 8}, {7, 9}, {8}, {9}};
        std::vector<std::vector<bool>> visible;
        for (size_t fi = 0; fi < truth.size(); ++fi)
        {
            std::vector<bool> v(FEATURE_COUNT, false);
            for (int k = 0; k < FEATURE_COUNT; ++k)
            {
                const cv::Point q(cvRound(truth[fi][k].x), cvRound(truth[fi][k].y));
                if (!cv::Rect(0, 0, spec.size.width, spec.size.height).contains(q))
                    continue;
                const int label = labels.at<int>(q);
                for (int o : own[k])
                    v[k] = v[k] || label == 16 * (int)fi + o;
            }
            visible.push_back(v);
        }
        cv::GaussianBlur(frame, frame, cv::Size(), 0.7);  // the lens: no pixel-sharp edges
        cv::Mat noise(frame.size(), CV_16SC3);
        rng.fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(spec.noise_grey));
        cv::Mat noisy;
        frame.convertTo(noisy, CV_16SC3);
        noisy += noise;
        noisy.convertTo(frame, CV_8UC3);
        video.frames.push_back(frame);
        video.truth.push_back(truth);
        video.visible.push_back(visible);
    }
    return video;
}

}  // namespace sportpose_test

#endif
