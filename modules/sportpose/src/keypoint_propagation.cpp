// This file is part of sportpose, a module in the style of OpenCV contrib.
// Image points carried through frames: pyramidal Lucas–Kanade with a forward–backward check.
#include "precomp.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "opencv2/sportpose/body_model.hpp"

#include "opencv2/sportpose/keypoint_propagation.hpp"

namespace cv {
namespace sportpose {

KeypointPropagationParams::KeypointPropagationParams()
    : window_size(9), max_level(3), max_forward_backward_px(1.0), max_iterations(30), epsilon(0.01),
      min_eigen_threshold(1e-4), samples_per_bone(3), max_bone_residual_px(1.5)
{
}

namespace {

void checkParams(const KeypointPropagationParams& p)
{
    CV_CheckGE(p.window_size, 5, "KeypointPropagationParams::window_size");
    CV_CheckLE(p.window_size, 101, "KeypointPropagationParams::window_size");
    CV_CheckEQ(p.window_size % 2, 1, "KeypointPropagationParams::window_size must be odd");
    CV_CheckGE(p.max_level, 0, "KeypointPropagationParams::max_level");
    CV_CheckLE(p.max_level, 8, "KeypointPropagationParams::max_level");
    CV_CheckGT(p.max_forward_backward_px, 0.0, "KeypointPropagationParams::max_forward_backward_px");
    CV_CheckGE(p.max_iterations, 1, "KeypointPropagationParams::max_iterations");
    CV_CheckLE(p.max_iterations, 1000, "KeypointPropagationParams::max_iterations");
    CV_CheckGT(p.epsilon, 0.0, "KeypointPropagationParams::epsilon");
    CV_CheckGE(p.min_eigen_threshold, 0.0, "KeypointPropagationParams::min_eigen_threshold");
    CV_CheckLT(p.min_eigen_threshold, 1.0, "KeypointPropagationParams::min_eigen_threshold");
    CV_CheckGE(p.samples_per_bone, 0, "KeypointPropagationParams::samples_per_bone");
    CV_CheckLE(p.samples_per_bone, 10, "KeypointPropagationParams::samples_per_bone");
    CV_CheckGT(p.max_bone_residual_px, 0.0, "KeypointPropagationParams::max_bone_residual_px");
}

// One frame as the tracker wants it: grey, and its pyramid built once for both directions.
std::vector<Mat> pyramidOf(const Mat& frame, const KeypointPropagationParams& p)
{
    Mat grey;
    if (frame.channels() == 3)
        cvtColor(frame, grey, COLOR_BGR2GRAY);
    else
        grey = frame;
    std::vector<Mat> pyramid;
    buildOpticalFlowPyramid(grey, pyramid, Size(p.window_size, p.window_size), p.max_level);
    return pyramid;
}

bool inside(const Point2f& q, const Size& size)
{
    return q.x >= 0 && q.y >= 0 && q.x <= size.width - 1 && q.y <= size.height - 1;
}

}  // namespace

void KeypointPropagationParams::write(FileStorage& fs) const
{
    fs << "window_size" << window_size << "max_level" << max_level << "max_forward_backward_px"
       << max_forward_backward_px << "max_iterations" << max_iterations << "epsilon" << epsilon
       << "min_eigen_threshold" << min_eigen_threshold << "samples_per_bone" << samples_per_bone
       << "max_bone_residual_px" << max_bone_residual_px;
}

void KeypointPropagationParams::read(const FileNode& node)
{
    KeypointPropagationParams p = *this;
    auto number = [&](const char* key, auto& field) {
        const FileNode n = node[key];
        if (n.empty())
            return;
        if (!(n.isReal() || n.isInt()))
            CV_Error_(Error::StsBadArg, ("KeypointPropagationParams: '%s' must be a number", key));
        field = n.isInt() ? (std::remove_reference_t<decltype(field)>)(int)n
                          : (std::remove_reference_t<decltype(field)>)(double)n;
    };
    number("window_size", p.window_size);
    number("max_level", p.max_level);
    number("max_forward_backward_px", p.max_forward_backward_px);
    number("max_iterations", p.max_iterations);
    number("epsilon", p.epsilon);
    number("min_eigen_threshold", p.min_eigen_threshold);
    number("samples_per_bone", p.samples_per_bone);
    number("max_bone_residual_px", p.max_bone_residual_px);
    checkParams(p);
    *this = p;
}

namespace {

// The checked inputs of both functions.
struct Inputs
{
    std::vector<Mat> frames;
    std::vector<Point2f> points;
};

Inputs checkedInputs(InputArrayOfArrays frames_, InputArray points_, const KeypointPropagationParams& params,
                     const char* who)
{
    checkParams(params);
    Inputs in;
    frames_.getMatVector(in.frames);
    if (in.frames.size() < 2)
        CV_Error_(Error::StsBadArg, ("%s: at least two frames (the points' and one to carry them to), got %d", who,
                                     (int)in.frames.size()));
    for (size_t i = 0; i < in.frames.size(); ++i)
    {
        const Mat& f = in.frames[i];
        if (f.depth() != CV_8U || (f.channels() != 1 && f.channels() != 3))
            CV_Error_(Error::StsBadArg, ("%s: frame %d must be an 8-bit image of 1 or 3 channels", who, (int)i));
        if (f.size() != in.frames[0].size())
            CV_Error_(Error::StsBadSize, ("%s: frame %d is %dx%d, frame 0 is %dx%d", who, (int)i, f.cols, f.rows,
                                          in.frames[0].cols, in.frames[0].rows));
    }
    const Mat points = points_.getMat();
    if (!points.empty())
    {
        const int n = points.checkVector(2, CV_32F);
        if (n < 0)
            CV_Error_(Error::StsBadArg, ("%s: points must be a vector of Point2f", who));
        points.reshape(2, n).copyTo(in.points);
    }
    for (const Point2f& q : in.points)
        if (!std::isfinite(q.x) || !std::isfinite(q.y))
            CV_Error_(Error::StsBadArg, ("%s: a point is not finite", who));
    return in;
}

// One step of the tracker for every point of `from`: where it is on the next frame, whether it was tracked
// there (forward and back within the check, inside the image), and its forward-backward distance (-1 where the
// tracker lost it).
struct Step
{
    std::vector<Point2f> to;
    std::vector<uchar> ok;
    std::vector<float> fb;
};

Step track(const std::vector<Mat>& previous, const std::vector<Mat>& next, const std::vector<Point2f>& from,
           const Size& size, const KeypointPropagationParams& params, const std::vector<Point2f>* guess = nullptr)
{
    Step s;
    s.ok.assign(from.size(), 0);
    s.fb.assign(from.size(), -1.f);
    if (from.empty())
        return s;
    const Size window(params.window_size, params.window_size);
    const TermCriteria criteria(TermCriteria::COUNT | TermCriteria::EPS, params.max_iterations, params.epsilon);
    std::vector<Point2f> backward;
    std::vector<uchar> forward_ok, backward_ok;
    std::vector<float> unused;
    int flags = 0;
    if (guess)
    {
        s.to = *guess;
        backward = from;
        flags = OPTFLOW_USE_INITIAL_FLOW;
    }
    calcOpticalFlowPyrLK(previous, next, from, s.to, forward_ok, unused, window, params.max_level, criteria, flags,
                         params.min_eigen_threshold);
    calcOpticalFlowPyrLK(next, previous, s.to, backward, backward_ok, unused, window, params.max_level, criteria,
                         flags, params.min_eigen_threshold);
    for (size_t i = 0; i < from.size(); ++i)
    {
        if (!forward_ok[i] || !backward_ok[i] || !inside(s.to[i], size))
            continue;
        s.fb[i] = (float)norm(backward[i] - from[i]);
        s.ok[i] = s.fb[i] <= params.max_forward_backward_px;
    }
    return s;
}

void writeOutputs(const std::vector<Point2f>& carried, const std::vector<uchar>& status,
                  const std::vector<float>& errors, OutputArray carried_, OutputArray status_, OutputArray errors_)
{
    Mat(carried).copyTo(carried_);
    Mat(status).copyTo(status_);
    if (errors_.needed())
        Mat(errors).copyTo(errors_);
}

}  // namespace

void propagateKeypoints(InputArrayOfArrays frames_, InputArray points_, OutputArray carried_, OutputArray status_,
                        OutputArray errors_, const KeypointPropagationParams& params)
{
    const Inputs in = checkedInputs(frames_, points_, params, "propagateKeypoints");
    const size_t n = in.points.size();
    const Size size = in.frames[0].size();
    std::vector<Point2f> carried = in.points;
    std::vector<uchar> status(n, 1);
    std::vector<float> errors(n, 0.f);
    for (size_t i = 0; i < n; ++i)
        if (!inside(in.points[i], size))
            status[i] = 0, errors[i] = -1.f;
    std::vector<Mat> previous = pyramidOf(in.frames[0], params);
    for (size_t f = 1; f < in.frames.size(); ++f)
    {
        std::vector<Mat> next = pyramidOf(in.frames[f], params);
        std::vector<size_t> active;
        std::vector<Point2f> from;
        for (size_t i = 0; i < n; ++i)
            if (status[i])
            {
                active.push_back(i);
                from.push_back(carried[i]);
            }
        if (active.empty())
            break;
        const Step step = track(previous, next, from, size, params);
        for (size_t a = 0; a < active.size(); ++a)
        {
            const size_t i = active[a];
            errors[i] = step.fb[a] < 0 ? -1.f : std::max(errors[i], step.fb[a]);
            if (!step.ok[a])
            {
                status[i] = 0;
                if (step.fb[a] >= 0)
                    errors[i] = step.fb[a];
                continue;
            }
            carried[i] = step.to[a];
        }
        previous.swap(next);
    }
    writeOutputs(carried, status, errors, carried_, status_, errors_);
}

std::vector<Vec2i> posingFeatureBones()
{
    return {{FEATURE_L_HIP, FEATURE_L_KNEE},       {FEATURE_L_KNEE, FEATURE_L_ANKLE},
            {FEATURE_R_HIP, FEATURE_R_KNEE},       {FEATURE_R_KNEE, FEATURE_R_ANKLE},
            {FEATURE_L_SHOULDER, FEATURE_L_ELBOW}, {FEATURE_L_ELBOW, FEATURE_L_WRIST},
            {FEATURE_R_SHOULDER, FEATURE_R_ELBOW}, {FEATURE_R_ELBOW, FEATURE_R_WRIST},
            {FEATURE_L_HIP, FEATURE_L_SHOULDER},   {FEATURE_R_HIP, FEATURE_R_SHOULDER},
            {FEATURE_L_HIP, FEATURE_R_HIP},        {FEATURE_L_SHOULDER, FEATURE_R_SHOULDER},
            {FEATURE_PELVIS, FEATURE_HEAD}};
}

void propagateSkeleton(InputArrayOfArrays frames_, InputArray points_, InputArray bones_, OutputArray carried_,
                       OutputArray status_, OutputArray errors_, const KeypointPropagationParams& params)
{
    const Inputs in = checkedInputs(frames_, points_, params, "propagateSkeleton");
    const int n = (int)in.points.size();
    std::vector<Vec2i> bones;
    const Mat bones_mat = bones_.getMat();
    if (!bones_mat.empty())
    {
        const int nb = bones_mat.checkVector(2, CV_32S);
        if (nb < 0)
            CV_Error(Error::StsBadArg, "propagateSkeleton: bones must be a vector of Vec2i");
        bones_mat.reshape(2, nb).copyTo(bones);
    }
    for (const Vec2i& b : bones)
        if (b[0] < 0 || b[1] < 0 || b[0] >= n || b[1] >= n || b[0] == b[1])
            CV_Error_(Error::StsOutOfRange, ("propagateSkeleton: bone (%d, %d) does not join two of the %d points",
                                             b[0], b[1], n));
    const Size size = in.frames[0].size();
    std::vector<Point2f> carried = in.points;
    std::vector<uchar> status(n, 1);
    std::vector<float> errors(n, 0.f);
    for (int i = 0; i < n; ++i)
        if (!inside(in.points[i], size))
            status[i] = 0;
    const int k = params.samples_per_bone;
    // Each joint's motion over the last frame: where the tracker starts looking on the next (a swinging limb moves
    // tens of pixels a frame, about as much as on the frame before).
    std::vector<Point2f> velocity(n, Point2f(0, 0));
    std::vector<Mat> previous = pyramidOf(in.frames[0], params);
    for (size_t f = 1; f < in.frames.size(); ++f)
    {
        std::vector<Mat> next = pyramidOf(in.frames[f], params);
        // The live joints, then k samples along every bone whose two joints are live.
        std::vector<Point2f> from, guess;
        std::vector<int> joint_at(n, -1);
        for (int i = 0; i < n; ++i)
            if (status[i])
            {
                joint_at[i] = (int)from.size();
                from.push_back(carried[i]);
                guess.push_back(carried[i] + velocity[i]);
            }
        std::vector<int> samples_at(bones.size(), -1);
        for (size_t b = 0; b < bones.size(); ++b)
            if (status[bones[b][0]] && status[bones[b][1]])
            {
                samples_at[b] = (int)from.size();
                for (int s = 1; s <= k; ++s)
                {
                    const float t = (float)s / (float)(k + 1);
                    from.push_back(carried[bones[b][0]] + (carried[bones[b][1]] - carried[bones[b][0]]) * t);
                    guess.push_back(from.back() + velocity[bones[b][0]] * (1 - t) + velocity[bones[b][1]] * t);
                }
            }
        const Step step = track(previous, next, from, size, params, &guess);
        // Each bone's rigid motion from its tracked points, and where it puts its joints.
        std::vector<std::vector<Point2f>> placed(n);
        for (size_t b = 0; b < bones.size(); ++b)
        {
            if (samples_at[b] < 0)
                continue;
            std::vector<Point2f> src, dst;
            auto add = [&](int at) {
                if (at >= 0 && step.ok[at])
                {
                    src.push_back(from[at]);
                    dst.push_back(step.to[at]);
                }
            };
            add(joint_at[bones[b][0]]);
            add(joint_at[bones[b][1]]);
            for (int s = 0; s < k; ++s)
                add(samples_at[b] + s);
            if (src.size() < 3)
                continue;  // two points always fit: no evidence that the bone moved rigidly
            const Mat M = estimateAffinePartial2D(src, dst, noArray(), LMEDS);
            if (M.empty())
                continue;
            std::vector<Point2f> moved;
            transform(src, moved, M);
            std::vector<double> residuals;
            for (size_t i = 0; i < src.size(); ++i)
                residuals.push_back(norm(moved[i] - dst[i]));
            std::nth_element(residuals.begin(), residuals.begin() + residuals.size() / 2, residuals.end());
            if (residuals[residuals.size() / 2] > params.max_bone_residual_px)
                continue;
            std::vector<Point2f> ends = {from[joint_at[bones[b][0]]], from[joint_at[bones[b][1]]]}, ends_moved;
            transform(ends, ends_moved, M);
            placed[bones[b][0]].push_back(ends_moved[0]);
            placed[bones[b][1]].push_back(ends_moved[1]);
        }
        for (int i = 0; i < n; ++i)
        {
            if (!status[i])
                continue;
            const int at = joint_at[i];
            std::vector<Point2f> votes = placed[i];
            if (!votes.empty() && step.ok[at])
            {
                // Its own track counts where it agrees with its bones: else it slid onto the background.
                Point2f mean(0, 0);
                for (const Point2f& v : votes)
                    mean += v * (1.f / votes.size());
                const float gap = (float)norm(step.to[at] - mean);
                errors[i] = std::max(errors[i], gap);
                if (gap <= params.max_forward_backward_px)
                    votes.push_back(step.to[at]);
            }
            else if (step.ok[at])
                votes.push_back(step.to[at]);
            if (votes.empty())
            {
                status[i] = 0;
                errors[i] = -1.f;
                continue;
            }
            std::vector<float> xs, ys;
            for (const Point2f& v : votes)
                xs.push_back(v.x), ys.push_back(v.y);
            std::nth_element(xs.begin(), xs.begin() + xs.size() / 2, xs.end());
            std::nth_element(ys.begin(), ys.begin() + ys.size() / 2, ys.end());
            const Point2f median(xs[xs.size() / 2], ys[ys.size() / 2]);
            if (!inside(median, size))
            {
                status[i] = 0;
                errors[i] = -1.f;
                continue;
            }
            velocity[i] = median - carried[i];
            carried[i] = median;
        }
        previous.swap(next);
    }
    for (int i = 0; i < n; ++i)
        if (!status[i])
            errors[i] = -1.f;
    writeOutputs(carried, status, errors, carried_, status_, errors_);
}

}  // namespace sportpose
}  // namespace cv
