// This file is part of sportpose. Test helper of sportpose_overlay: decodes an overlay output beside the
// input it was made from and checks what doc/overlay.md promises.
//
//   sportpose_overlay_check INPUT OUTPUT RECON [--grid-margin M] [--frames N] [--audio yes|no]
//
// - the output's video is H.264, it has as many frames as the input (or N), each at the input frame's time;
// - the audio stream is there (or, with --audio no, is not);
// - on frames of the reconstruction's range, the pixels under every visible bone of every player changed;
// - everywhere the overlay cannot have drawn (away from the floor grid, the poles, the players, the balls and the
//   label), the pixels are the input's within codec noise; frames outside the range are the input's everywhere.
// The input should be flat colour (lavfi `color`), on which codec noise is small. Prints what it measured; exits 0
// when every check passes, 1 otherwise (naming the check), 2 on bad usage.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/log.h>
}

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/sportpose/body_model.hpp>
#include <opencv2/sportpose/reconstruction_io.hpp>

#include "../clipped_projection.hpp"

using namespace cv;
using namespace cv::sportpose;

namespace {

//! A decoded clip, frame by frame, as Y, U, V planes.
class Clip
{
public:
    explicit Clip(const std::string& path) : path_(path)
    {
        if (avformat_open_input(&format_, path.c_str(), nullptr, nullptr) < 0 ||
            avformat_find_stream_info(format_, nullptr) < 0)
            throw std::runtime_error(path + ": cannot open");
        const AVCodec* codec = nullptr;
        video_ = av_find_best_stream(format_, AVMEDIA_TYPE_VIDEO, -1, -1, &codec, 0);
        if (video_ < 0 || !codec)
            throw std::runtime_error(path + ": no decodable video stream");
        has_audio_ = av_find_best_stream(format_, AVMEDIA_TYPE_AUDIO, -1, -1, nullptr, 0) >= 0;
        codec_name_ = avcodec_get_name(format_->streams[video_]->codecpar->codec_id);
        decoder_ = avcodec_alloc_context3(codec);
        avcodec_parameters_to_context(decoder_, format_->streams[video_]->codecpar);
        decoder_->pkt_timebase = format_->streams[video_]->time_base;
        if (avcodec_open2(decoder_, codec, nullptr) < 0)
            throw std::runtime_error(path + ": cannot open the decoder");
        frame_ = av_frame_alloc();
        packet_ = av_packet_alloc();
    }
    ~Clip()
    {
        av_packet_free(&packet_);
        av_frame_free(&frame_);
        avcodec_free_context(&decoder_);
        avformat_close_input(&format_);
    }
    const std::string& codecName() const { return codec_name_; }
    bool hasAudio() const { return has_audio_; }

    //! The next frame; false at the end.
    bool next(Mat& y, Mat& u, Mat& v, double& seconds)
    {
        for (;;)
        {
            const int r = avcodec_receive_frame(decoder_, frame_);
            if (r >= 0)
            {
                if (frame_->format != AV_PIX_FMT_YUV420P && frame_->format != AV_PIX_FMT_YUVJ420P)
                    throw std::runtime_error(path_ + ": not YUV 4:2:0");
                const int w = frame_->width, h = frame_->height;
                y = Mat(h, w, CV_8UC1, frame_->data[0], frame_->linesize[0]).clone();
                u = Mat((h + 1) / 2, (w + 1) / 2, CV_8UC1, frame_->data[1], frame_->linesize[1]).clone();
                v = Mat((h + 1) / 2, (w + 1) / 2, CV_8UC1, frame_->data[2], frame_->linesize[2]).clone();
                seconds = frame_->best_effort_timestamp * av_q2d(format_->streams[video_]->time_base);
                av_frame_unref(frame_);
                return true;
            }
            if (r == AVERROR_EOF)
                return false;
            if (eof_)
                return false;
            if (av_read_frame(format_, packet_) < 0)
            {
                eof_ = true;
                avcodec_send_packet(decoder_, nullptr);
                continue;
            }
            if (packet_->stream_index == video_)
                avcodec_send_packet(decoder_, packet_);
            av_packet_unref(packet_);
        }
    }

private:
    std::string path_, codec_name_;
    AVFormatContext* format_ = nullptr;
    AVCodecContext* decoder_ = nullptr;
    AVFrame* frame_ = nullptr;
    AVPacket* packet_ = nullptr;
    int video_ = -1;
    bool has_audio_ = false, eof_ = false;
};

int failures = 0;
void check(bool ok, const std::string& what)
{
    std::cout << (ok ? "ok:   " : "FAIL: ") << what << "\n";
    failures += ok ? 0 : 1;
}

// Where the overlay may have drawn at this frame: a generous superset, dilated past the codec's blocks.
Mat drawableMask(const Reconstruction& r, int frame, double grid_margin, Size size)
{
    Mat mask(size, CV_8UC1, Scalar(0));
    const double unit = std::min(2.5, std::max(0.5, size.height / 1080.0));
    const int slot = frame - r.frame_range[0];
    const sportpose_overlay::ClippedProjection projection(r.cameras[slot].camera, size, 0);
    auto segment = [&](const Vec3d& a, const Vec3d& b, int thickness) {
        Point2d p, q;
        if (projection.segment(a, b, p, q))
            line(mask, p, q, Scalar(255), thickness);
    };
    // The grid area: every pixel whose ray meets the floor inside it.
    double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
    for (const Vec3d& c : r.world_corners)
        x0 = std::min(x0, c[0]), y0 = std::min(y0, c[1]), x1 = std::max(x1, c[0]), y1 = std::max(y1, c[1]);
    x0 -= grid_margin, y0 -= grid_margin, x1 += grid_margin, y1 += grid_margin;
    const PinholeCamera& camera = r.cameras[slot].camera;
    const Vec3d eye = camera.position();
    const Matx33d world_from_pixel = camera.R().t() * camera.K().inv();
    for (int v = 0; v < size.height; ++v)
        for (int u = 0; u < size.width; ++u)
        {
            const Vec3d d = world_from_pixel * Vec3d(u, v, 1);
            if (d[2] >= 0)
                continue;
            const Vec3d p = eye + d * (-eye[2] / d[2]);
            if (p[0] >= x0 && p[0] <= x1 && p[1] >= y0 && p[1] <= y1)
                mask.at<uchar>(v, u) = 255;
        }
    for (const Vec3d& c : r.world_corners)
        segment(c, c + Vec3d(0, 0, 1.8), 1);
    for (const ReconstructionPlayer& p : r.players)
    {
        const std::vector<Vec3d>& j = p.frames[slot].joints;
        for (int a = 0; a < FEATURE_COUNT; ++a)
            for (int b = 0; b < FEATURE_COUNT; ++b)
                segment(j[a], j[b], 1);  // every pair: the convex hull of the body, roughly
        Point2d head;
        if (projection.point(j[FEATURE_HEAD], head))
            rectangle(mask, Point2d(head.x - 60 * unit, head.y - 60 * unit), Point2d(head.x + 60 * unit, head.y),
                      Scalar(255), FILLED);  // the id label
    }
    for (const ReconstructionBall& b : r.balls)
    {
        const Vec3d& at = b.frames[slot].position;
        segment(at, Vec3d(at[0], at[1], 0), 1);
        Point2d c;
        if (projection.point(at, c))
            circle(mask, c, (int)(std::max(3 * unit, 0.11 * projection.pixelsPerMetre(at)) + 2), Scalar(255), FILLED);
    }
    rectangle(mask, Point(0, 0), Point(size.width, (int)(70 * unit)), Scalar(255), FILLED);  // the label
    const int grow = (int)(16 + 14 * unit);
    dilate(mask, mask, getStructuringElement(MORPH_RECT, Size(2 * grow + 1, 2 * grow + 1)));
    return mask;
}

// The largest absolute difference of the three planes near (x, y) (luma pixels).
int changeAt(const Mat* in, const Mat* out, Point2d p)
{
    int best = 0;
    for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
        {
            const int x = (int)std::lround(p.x) + dx, y = (int)std::lround(p.y) + dy;
            if (x < 0 || y < 0 || x >= in[0].cols || y >= in[0].rows)
                continue;
            best = std::max(best, std::abs(in[0].at<uchar>(y, x) - out[0].at<uchar>(y, x)));
            for (int c = 1; c < 3; ++c)
                best = std::max(best, std::abs(in[c].at<uchar>(y / 2, x / 2) - out[c].at<uchar>(y / 2, x / 2)));
        }
    return best;
}

}  // namespace

int main(int argc, char** argv)
{
    if (argc < 4)
    {
        std::cerr << "usage: sportpose_overlay_check INPUT OUTPUT RECON [--grid-margin M] [--frames N] "
                     "[--audio yes|no]\n";
        return 2;
    }
    double grid_margin = 5;
    long expected_frames = -1;
    bool expect_audio = true;
    std::string dump;  // --dump PREFIX: PREFIX<frame>.png of the first drawn frame, to see what differs where
    for (int i = 4; i + 1 < argc; i += 2)
    {
        const std::string a = argv[i];
        if (a == "--grid-margin")
            grid_margin = std::atof(argv[i + 1]);
        else if (a == "--frames")
            expected_frames = std::atol(argv[i + 1]);
        else if (a == "--dump")
            dump = argv[i + 1];
        else if (a == "--audio")
            expect_audio = std::string(argv[i + 1]) == "yes";
        else
        {
            std::cerr << "unknown argument " << a << "\n";
            return 2;
        }
    }
    av_log_set_level(AV_LOG_QUIET);
    try
    {
        const Reconstruction recon = readReconstruction(argv[3]);
        Clip input(argv[1]), output(argv[2]);
        check(output.codecName() == "h264", "the output's video codec is h264 (" + output.codecName() + ")");
        check(output.hasAudio() == expect_audio, std::string("the output ") + (expect_audio ? "has" : "has no") +
                                                     " audio stream");
        Mat in[3], out[3];
        double t_in = 0, t_out = 0, worst_time = 0;
        long frames = 0, input_frames = 0, bones = 0, changed_bones = 0, drawn_frames = 0;
        long outside_samples = 0, outside_noisy = 0;
        int outside_worst = 0, passthrough_worst = 0;
        for (;;)
        {
            const bool has_in = input.next(in[0], in[1], in[2], t_in);
            const bool has_out = output.next(out[0], out[1], out[2], t_out);
            input_frames += has_in;
            if (!has_out)
            {
                while (input.next(in[0], in[1], in[2], t_in))
                    ++input_frames;
                break;
            }
            if (!has_in)
            {
                ++frames;
                continue;
            }
            worst_time = std::max(worst_time, std::abs(t_in - t_out));
            const int f = (int)frames++;
            if (in[0].size() != out[0].size())
                throw std::runtime_error("frame sizes differ");
            if (f < recon.frame_range[0] || f > recon.frame_range[1])
            {
                for (int c = 0; c < 3; ++c)
                {
                    Mat d;
                    absdiff(in[c], out[c], d);
                    double m;
                    minMaxLoc(d, nullptr, &m);
                    passthrough_worst = std::max(passthrough_worst, (int)m);
                }
                continue;
            }
            ++drawn_frames;
            const int slot = f - recon.frame_range[0];
            const sportpose_overlay::ClippedProjection projection(recon.cameras[slot].camera, in[0].size(), 0);
            for (const ReconstructionPlayer& p : recon.players)
            {
                const std::vector<Vec3d>& j = p.frames[slot].joints;
                const int limbs[][2] = {{FEATURE_L_HIP, FEATURE_L_KNEE},           {FEATURE_L_KNEE, FEATURE_L_ANKLE},
                                        {FEATURE_R_HIP, FEATURE_R_KNEE},           {FEATURE_R_KNEE, FEATURE_R_ANKLE},
                                        {FEATURE_L_SHOULDER, FEATURE_L_ELBOW},     {FEATURE_L_ELBOW, FEATURE_L_WRIST},
                                        {FEATURE_R_SHOULDER, FEATURE_R_ELBOW},     {FEATURE_R_ELBOW, FEATURE_R_WRIST},
                                        {FEATURE_L_SHOULDER, FEATURE_R_SHOULDER}};
                for (const auto& l : limbs)
                {
                    Point2d a, b;
                    if (!projection.point(j[l[0]], a) || !projection.point(j[l[1]], b))
                        continue;
                    ++bones;
                    const int change = changeAt(in, out, 0.5 * (a + b));
                    changed_bones += change >= 12;
                    if (change < 12)
                        std::cout << "      frame " << f << " " << p.id << " " << posingFeatureName(l[0]) << "-"
                                  << posingFeatureName(l[1]) << ": changed by " << change << " only\n";
                }
            }
            const Mat mask = drawableMask(recon, f, grid_margin, in[0].size());
            if (!dump.empty() && drawn_frames == 1)
            {
                // Grey: where the overlay may draw; white: differences beyond it; the output's luma below.
                Mat picture = mask / 3, d;
                absdiff(in[0], out[0], d);
                picture.setTo(Scalar(255), (d > 3) & (mask == 0));
                vconcat(picture, out[0], picture);
                imwrite(dump + std::to_string(f) + ".png", picture);
            }
            for (int y = 0; y < in[0].rows; ++y)
                for (int x = 0; x < in[0].cols; ++x)
                {
                    if (mask.at<uchar>(y, x))
                        continue;
                    int d = std::abs(in[0].at<uchar>(y, x) - out[0].at<uchar>(y, x));
                    d = std::max(d, std::abs(in[1].at<uchar>(y / 2, x / 2) - out[1].at<uchar>(y / 2, x / 2)));
                    d = std::max(d, std::abs(in[2].at<uchar>(y / 2, x / 2) - out[2].at<uchar>(y / 2, x / 2)));
                    ++outside_samples;
                    outside_noisy += d > 3;
                    outside_worst = std::max(outside_worst, d);
                }
        }
        const long want = expected_frames >= 0 ? expected_frames : input_frames;
        check(frames == want, "frame count " + std::to_string(frames) + ", expected " + std::to_string(want) +
                                  " (input " + std::to_string(input_frames) + ")");
        check(worst_time < 1e-3, "each frame at its input time (worst difference " + std::to_string(worst_time) +
                                     " s)");
        check(drawn_frames > 0 && bones > 0 && changed_bones == bones,
              std::to_string(changed_bones) + " of " + std::to_string(bones) + " bone midpoints changed (" +
                  std::to_string(drawn_frames) + " frames drawn)");
        check(outside_samples > 0 && outside_noisy <= outside_samples / 1000 && outside_worst <= 12,
              "away from anything drawn " + std::to_string(outside_noisy) + " of " +
                  std::to_string(outside_samples) + " pixels differ by more than 3, at most by " +
                  std::to_string(outside_worst));
        check(passthrough_worst <= 12,
              "frames outside the range differ from the input by at most " + std::to_string(passthrough_worst));
    }
    catch (const std::exception& e)
    {
        std::cout << "FAIL: " << e.what() << "\n";
        return 1;
    }
    return failures ? 1 : 0;
}
