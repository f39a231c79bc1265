// This file is part of sportpose, a module in the style of OpenCV contrib.
// Image points carried through frames: pyramidal Lucas–Kanade with a forward–backward check.
#include "precomp.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "opencv2/sportpose/body_model.hpp"

#include "opencv2/sportpose/keypoint_propagation.hpp"

#include "point_tracking.hpp"

namespace cv {
namespace sportpose {

KeypointPropagationParams::KeypointPropagationParams()
    : window_size(9), max_level(3), max_forward_backward_px(1.0), max_iterations(30), epsilon(0.01),
      min_eigen_threshold(1e-4), samples_per_bone(3), max_bone_residual_px(1.5), trunk_inlier_px(0.5),
      limb_strip_half_width(0.035), max_limb_cost_ratio(0.35)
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
    CV_CheckGT(p.trunk_inlier_px, 0.0, "KeypointPropagationParams::trunk_inlier_px");
    CV_CheckGT(p.limb_strip_half_width, 0.0, "KeypointPropagationParams::limb_strip_half_width");
    CV_CheckLE(p.limb_strip_half_width, 0.25, "KeypointPropagationParams::limb_strip_half_width");
    CV_CheckGT(p.max_limb_cost_ratio, 0.0, "KeypointPropagationParams::max_limb_cost_ratio");
    CV_CheckLE(p.max_limb_cost_ratio, 1.0, "KeypointPropagationParams::max_limb_cost_ratio");
}

}  // namespace

namespace detail {

Mat greyFrame(const Mat& frame)
{
    if (frame.channels() == 1)
        return frame;
    Mat grey;
    cvtColor(frame, grey, COLOR_BGR2GRAY);
    return grey;
}

std::vector<Mat> trackerPyramid(const Mat& frame, const KeypointPropagationParams& p)
{
    std::vector<Mat> pyramid;
    buildOpticalFlowPyramid(greyFrame(frame), pyramid, Size(p.window_size, p.window_size), p.max_level);
    return pyramid;
}

bool insideImage(const Point2f& q, const Size& size)
{
    return q.x >= 0 && q.y >= 0 && q.x <= size.width - 1 && q.y <= size.height - 1;
}

}  // namespace detail

void KeypointPropagationParams::write(FileStorage& fs) const
{
    fs << "window_size" << window_size << "max_level" << max_level << "max_forward_backward_px"
       << max_forward_backward_px << "max_iterations" << max_iterations << "epsilon" << epsilon
       << "min_eigen_threshold" << min_eigen_threshold << "samples_per_bone" << samples_per_bone
       << "max_bone_residual_px" << max_bone_residual_px << "trunk_inlier_px" << trunk_inlier_px
       << "limb_strip_half_width" << limb_strip_half_width << "max_limb_cost_ratio" << max_limb_cost_ratio;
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
    number("trunk_inlier_px", p.trunk_inlier_px);
    number("limb_strip_half_width", p.limb_strip_half_width);
    number("max_limb_cost_ratio", p.max_limb_cost_ratio);
    checkParams(p);
    *this = p;
}

namespace detail {

PropagationInputs checkedPropagationInputs(InputArrayOfArrays frames_, InputArray points_,
                                           const KeypointPropagationParams& params, const char* who)
{
    checkParams(params);
    PropagationInputs in;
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

TrackStep trackStep(const std::vector<Mat>& previous, const std::vector<Mat>& next, const std::vector<Point2f>& from,
                    const Size& size, const KeypointPropagationParams& params, const std::vector<Point2f>* guess)
{
    TrackStep s;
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
        if (!forward_ok[i] || !backward_ok[i] || !insideImage(s.to[i], size))
            continue;
        s.fb[i] = (float)norm(backward[i] - from[i]);
        s.ok[i] = s.fb[i] <= params.max_forward_backward_px;
    }
    return s;
}

void writePropagationOutputs(const std::vector<Point2f>& carried, const std::vector<uchar>& status,
                             const std::vector<float>& errors, OutputArray carried_, OutputArray status_,
                             OutputArray errors_)
{
    Mat(carried).copyTo(carried_);
    Mat(status).copyTo(status_);
    if (errors_.needed())
        Mat(errors).copyTo(errors_);
}

}  // namespace detail

void propagateKeypoints(InputArrayOfArrays frames_, InputArray points_, OutputArray carried_, OutputArray status_,
                        OutputArray errors_, const KeypointPropagationParams& params)
{
    const detail::PropagationInputs in = detail::checkedPropagationInputs(frames_, points_, params,
                                                                          "propagateKeypoints");
    const size_t n = in.points.size();
    const Size size = in.frames[0].size();
    std::vector<Point2f> carried = in.points;
    std::vector<uchar> status(n, 1);
    std::vector<float> errors(n, 0.f);
    for (size_t i = 0; i < n; ++i)
        if (!detail::insideImage(in.points[i], size))
            status[i] = 0, errors[i] = -1.f;
    std::vector<Mat> previous = detail::trackerPyramid(in.frames[0], params);
    for (size_t f = 1; f < in.frames.size(); ++f)
    {
        std::vector<Mat> next = detail::trackerPyramid(in.frames[f], params);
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
        const detail::TrackStep step = detail::trackStep(previous, next, from, size, params);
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
    detail::writePropagationOutputs(carried, status, errors, carried_, status_, errors_);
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

}  // namespace sportpose
}  // namespace cv
