// This file is part of sportpose. FloorCalibrator's accuracy on real data (doc/accuracy.md):
//
//   sportpose_eval_calibration DATA_DIR [--json]
//
// DATA_DIR is the shared research data folder (../shared/data): its licences keep it out of the project, so the
// tool reads it from wherever it is. Three measurements:
//  1. the OpenCV left chessboard views: the 4 outer inner corners of each (an 8 x 5 square rectangle),
//     undistorted with left_intrinsics.yml, principal point from it, focal compared with its fx;
//  2. the World Cup 2014 ground-truth homographies: every goal area fully inside the image is calibrated from
//     its 4 corners, and the whole visible pitch (1 m grid) is reprojected against the ground truth;
//  3. the same homographies, every view calibrated from the pitch lines and circles in it (points marked along
//     their visible parts with noise, FloorCalibrator::calibrateFeatures), measured the same way.
// Exit 0 after printing the figures (whether or not the targets are met), 2 when the data cannot be read.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/sportpose.hpp>

namespace sp = cv::sportpose;
using nlohmann::json;

namespace {

const char* kUsage =
    "usage: sportpose_eval_calibration DATA_DIR [--json]\n\n"
    "Measures FloorCalibrator on real data: DATA_DIR/calib/chessboard (focal error of the 13 OpenCV left views\n"
    "from the 4 outer inner corners) and DATA_DIR/field/worldcup2014 (whole-pitch reprojection error of the\n"
    "camera calibrated from each fully visible goal area, and of every view calibrated from the pitch lines\n"
    "in it). Prints a table, or one JSON object with --json.\n";

// FloorCalibrator's accuracy targets on real data (doc/accuracy.md, "FloorCalibrator on real data").
const double kChessboardTargetPct = 0.75;  // median |focal error|, percent
const double kWorldCupTargetPx = 8.8;      // median whole-pitch reprojection error, pixels
const double kMetresPerYard = 0.9144;
// Mark-noise study: the best pinhole of each World Cup frame as the truth, its goal-area corners with Gaussian
// noise of these standard deviations (pixels, per coordinate), this many seeded trials per goal area.
const double kNoiseSigmasPx[] = {0.5, 1.0, 2.0};
const int kNoiseSigmaCount = 3;
const int kNoiseTrials = 10;

struct DataError : std::runtime_error
{
    using std::runtime_error::runtime_error;
};

json readJsonFile(const std::string& path)
{
    std::ifstream in(path);
    if (!in)
        throw DataError(path + ": cannot be opened");
    try
    {
        return json::parse(in);
    }
    catch (const json::exception& e)
    {
        throw DataError(path + ": not valid JSON (" + e.what() + ")");
    }
}

cv::Point2d jsonPoint(const json& p, const std::string& what)
{
    if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number())
        throw DataError(what + ": expected a point [x, y]");
    return cv::Point2d(p[0].get<double>(), p[1].get<double>());
}

cv::Matx33d jsonMatrix(const json& m, const std::string& what)
{
    if (!m.is_array() || m.size() != 3)
        throw DataError(what + ": expected a 3x3 matrix");
    cv::Matx33d H;
    for (int r = 0; r < 3; ++r)
    {
        if (!m[r].is_array() || m[r].size() != 3)
            throw DataError(what + ": expected a 3x3 matrix");
        for (int c = 0; c < 3; ++c)
        {
            if (!m[r][c].is_number())
                throw DataError(what + ": matrix entries must be numbers");
            H(r, c) = m[r][c].get<double>();
        }
    }
    return H;
}

//! Quantile with linear interpolation between order statistics (numpy's default).
double quantile(std::vector<double> v, double q)
{
    if (v.empty())
        return std::numeric_limits<double>::quiet_NaN();
    std::sort(v.begin(), v.end());
    const double pos = q * (v.size() - 1);
    const size_t lo = (size_t)std::floor(pos), hi = std::min(lo + 1, v.size() - 1);
    return v[lo] + (pos - lo) * (v[hi] - v[lo]);
}

double mean(const std::vector<double>& v)
{
    if (v.empty())
        return std::numeric_limits<double>::quiet_NaN();
    double s = 0;
    for (double x : v)
        s += x;
    return s / v.size();
}

struct Summary
{
    int count = 0;
    double median = NAN, mean = NAN, p90 = NAN, max = NAN;
};

Summary summarise(const std::vector<double>& v)
{
    Summary s;
    s.count = (int)v.size();
    if (v.empty())
        return s;
    s.median = quantile(v, 0.5);
    s.mean = mean(v);
    s.p90 = quantile(v, 0.9);
    s.max = *std::max_element(v.begin(), v.end());
    return s;
}

json toJson(const Summary& s)
{
    return {{"count", s.count}, {"median", s.median}, {"mean", s.mean}, {"p90", s.p90}, {"max", s.max}};
}

std::string fmt(double x, int precision)
{
    if (std::isinf(x))
        return x > 0 ? "inf" : "-inf";
    if (!std::isfinite(x))
        return "-";
    std::ostringstream o;
    o << std::fixed << std::setprecision(precision) << x;
    return o.str();
}

// ---------------------------------------------------------------------------------------------------------------
// 1. Chessboard

struct ChessboardView
{
    std::string name;
    double focal = NAN, focal_std = NAN, rms = NAN;
    double error_pct = NAN;      // signed, (f - fx) / fx
    double focal_all54 = NAN;    // the same view from all 54 corners (calibrateFloorPoints), for comparison
    std::string failure;         // non-empty when the calibrator refused the view
};

struct ChessboardResult
{
    double reference_fx = NAN;
    cv::Point2d principal_point;
    std::vector<ChessboardView> views;
    Summary abs_error_pct;       // |focal error| over the solved views, percent
    Summary abs_error_pct_all54;
    double joint_focal = NAN, joint_focal_std = NAN;  // the 13 views' 4 corners jointly (calibrateViews)
    int within_2_sigma = 0;
};

ChessboardResult evalChessboard(const std::string& dir)
{
    const std::string yml = dir + "/left_intrinsics.yml";
    cv::Mat K, dist;
    cv::Size image_size;
    {
        // Checked first: FileStorage would also log its own error line for a missing file.
        if (!std::ifstream(yml))
            throw DataError(yml + ": cannot be opened");
        cv::FileStorage fs;
        try
        {
            fs.open(yml, cv::FileStorage::READ);
        }
        catch (const cv::Exception&)
        {
        }
        if (!fs.isOpened())
            throw DataError(yml + ": not a readable OpenCV YAML/XML file");
        fs["camera_matrix"] >> K;
        fs["distortion_coefficients"] >> dist;
        image_size = cv::Size((int)fs["image_width"], (int)fs["image_height"]);
        if (K.rows != 3 || K.cols != 3 || dist.empty() || image_size.width <= 0 || image_size.height <= 0)
            throw DataError(yml + ": camera_matrix, distortion_coefficients, image_width or image_height missing");
        K.convertTo(K, CV_64F);
        dist.convertTo(dist, CV_64F);
    }

    const std::string corners_path = dir + "/DERIVED_chessboard_corners_9x6.json";
    const json doc = readJsonFile(corners_path);
    if (!doc.contains("images") || !doc["images"].is_object())
        throw DataError(corners_path + ": no \"images\" object");
    const double square = doc.value("square_size_m_as_in_left_intrinsics_yml", 0.025);

    ChessboardResult result;
    result.reference_fx = K.at<double>(0, 0);
    result.principal_point = cv::Point2d(K.at<double>(0, 2), K.at<double>(1, 2));

    sp::FloorCalibrator::Params params;
    params.image_size = image_size;
    params.use_principal_point = true;
    params.principal_point = result.principal_point;
    const cv::Ptr<sp::FloorCalibrator> calibrator = sp::FloorCalibrator::create(params);

    // Board frame: corner (i, j) of the 9 x 6 grid at (i, j) squares; the outer inner corners 0, 8, 53, 45 go
    // round an 8 x 5 square rectangle.
    const int cols = 9, rows = 6;
    const int outer[4] = {0, cols - 1, cols * rows - 1, cols * (rows - 1)};
    const cv::Size2d rect_size(square * (cols - 1), square * (rows - 1));
    std::vector<cv::Point2d> board_points;
    for (int j = 0; j < rows; ++j)
        for (int i = 0; i < cols; ++i)
            board_points.emplace_back(square * i, square * j);

    std::vector<std::vector<cv::Point2d>> joint_image, joint_floor;
    std::vector<double> abs_errors, abs_errors_all;
    for (auto it = doc["images"].begin(); it != doc["images"].end(); ++it)
    {
        if (it.key().rfind("left", 0) != 0)
            continue;
        const json& pts = it.value();
        if (!pts.is_array() || pts.size() != (size_t)(cols * rows))
            throw DataError(corners_path + ": " + it.key() + ": expected 54 corners");
        std::vector<cv::Point2d> distorted;
        for (size_t k = 0; k < pts.size(); ++k)
            distorted.push_back(jsonPoint(pts[k], corners_path + ": " + it.key()));
        std::vector<cv::Point2d> undistorted;
        // P = K keeps the undistorted points in pixels of the same camera.
        cv::undistortPoints(distorted, undistorted, K, dist, cv::noArray(), K);

        ChessboardView view;
        view.name = it.key();
        std::vector<cv::Point2d> corners;
        for (int k : outer)
            corners.push_back(undistorted[k]);
        try
        {
            const sp::FloorCalibration c = calibrator->calibrate(corners, rect_size);
            view.focal = c.camera.fx;
            view.focal_std = c.focal_std_px;
            view.rms = c.rms_px;
            view.error_pct = 100.0 * (view.focal - result.reference_fx) / result.reference_fx;
            abs_errors.push_back(std::abs(view.error_pct));
            if (std::abs(view.focal - result.reference_fx) <= 2 * view.focal_std)
                ++result.within_2_sigma;
            joint_image.push_back(corners);
            joint_floor.push_back(sp::rectangleFloorPoints(rect_size));
        }
        catch (const cv::Exception& e)
        {
            view.failure = e.err;
        }
        try
        {
            // The calibrator takes its homography's general position from the first four points: the outer
            // corners first, then the other 50.
            std::vector<cv::Point2d> image_all, floor_all;
            for (int k : outer)
            {
                image_all.push_back(undistorted[k]);
                floor_all.push_back(board_points[k]);
            }
            for (int k = 0; k < cols * rows; ++k)
                if (std::find(std::begin(outer), std::end(outer), k) == std::end(outer))
                {
                    image_all.push_back(undistorted[k]);
                    floor_all.push_back(board_points[k]);
                }
            view.focal_all54 = calibrator->calibrateFloorPoints(image_all, floor_all).camera.fx;
            abs_errors_all.push_back(100.0 * std::abs(view.focal_all54 - result.reference_fx) / result.reference_fx);
        }
        catch (const cv::Exception&)
        {
        }
        result.views.push_back(view);
    }
    if (result.views.empty())
        throw DataError(corners_path + ": no left views");
    result.abs_error_pct = summarise(abs_errors);
    result.abs_error_pct_all54 = summarise(abs_errors_all);
    if (!joint_image.empty())
    {
        try
        {
            const std::vector<sp::FloorCalibration> joint = calibrator->calibrateViews(joint_image, joint_floor);
            result.joint_focal = joint.front().camera.fx;
            result.joint_focal_std = joint.front().focal_std_px;
        }
        catch (const cv::Exception&)
        {
        }
    }
    return result;
}

// ---------------------------------------------------------------------------------------------------------------
// 2. World Cup 2014

//! The pitch template in metres (template yards * 0.9144), checked against the metre template file.
struct PitchTemplate
{
    double length = 0, width = 0;            // metres
    double goal_depth = 6 * kMetresPerYard;  // goal area, metres
    double goal_width = 20 * kMetresPerYard;
    //! Corners c1..c4 of the goal area at one end (0: X = 0, 1: X = length), in order round it; c1c2 is the
    //! depth (along the pitch), c1c4 the width (along the goal line).
    std::vector<cv::Point2d> goalArea(int end) const
    {
        const double y0 = 0.5 * (width - goal_width), y1 = 0.5 * (width + goal_width);
        const double x0 = end == 0 ? 0.0 : length, x1 = end == 0 ? goal_depth : length - goal_depth;
        return {cv::Point2d(x0, y0), cv::Point2d(x1, y0), cv::Point2d(x1, y1), cv::Point2d(x0, y1)};
    }
};

PitchTemplate readTemplate(const std::string& path)
{
    const json doc = readJsonFile(path);
    if (!doc.contains("points") || !doc["points"].is_array() || doc["points"].empty())
        throw DataError(path + ": no \"points\" array");
    PitchTemplate t;
    std::vector<cv::Point2d> points;
    for (const json& p : doc["points"])
        points.push_back(jsonPoint(p, path));
    for (const cv::Point2d& p : points)
    {
        t.length = std::max(t.length, p.x);
        t.width = std::max(t.width, p.y);
    }
    // The goal-area corners of our template must be points of the file's (its line end points).
    for (int end = 0; end < 2; ++end)
        for (const cv::Point2d& c : t.goalArea(end))
        {
            double best = std::numeric_limits<double>::infinity();
            for (const cv::Point2d& p : points)
                best = std::min(best, cv::norm(p - c));
            if (best > 0.01)
                throw DataError(cv::format("%s: no goal-area corner near (%.3f, %.3f) m: the template is not the "
                                           "%.2f x %.2f m pitch with 6 x 20 yd goal areas this tool assumes",
                                           path.c_str(), c.x, c.y, t.length, t.width));
        }
    return t;
}

struct WorldCupSample
{
    std::string split, frame;
    int end = 0;                   // which goal area: 0 at X = 0, 1 at X = length
    double focal = NAN, focal_std = NAN;
    double mean_px = NAN, max_px = NAN;
    int grid_points = 0;           // visible pitch grid points compared
    int behind_calibrated = 0;     // of those, behind the calibrated camera (left out of the mean)
    std::string failure;
    // Diagnostics: what limits the figure above.
    double oracle_mean_px = NAN;   // best pinhole (centred principal point) fitted to the whole visible grid
    double oracle_focal = NAN;
    double given_focal_mean_px = NAN;  // the 4 corners again, with the focal fixed to oracle_focal
    double focal_orthogonality = NAN;  // closed-form focal of the ground truth from h1' w h2 = 0 alone
    double focal_equal_norms = NAN;    // ... and from h1' w h1 = h2' w h2 alone
    // Mark-noise study, per kNoiseSigmasPx: whole-pitch error against the best pinhole (infinity when the
    // calibrator refused the view) and |focal error| in percent of the successful trials.
    std::vector<std::vector<double>> noise_error_px, noise_focal_error_pct;
    std::vector<int> noise_within_2_sigma;  // successful trials with |f - f_true| <= 2 focal_std (scaled to the noise)
};

struct WorldCupResult
{
    PitchTemplate pitch;
    std::map<std::string, int> frames;            // split -> frames in the file
    std::vector<WorldCupSample> samples;
};

//! Image of a template point (metres) by a template(yards)->image homography; w > 0 is in front once the
//! homography's sign has been fixed.
cv::Vec3d applyHomography(const cv::Matx33d& H, const cv::Point2d& metres)
{
    return H * cv::Vec3d(metres.x / kMetresPerYard, metres.y / kMetresPerYard, 1.0);
}

bool insideImage(const cv::Point2d& p, const cv::Size& size)
{
    // OpenCV pixel convention: the image covers [-0.5, W - 0.5] x [-0.5, H - 0.5].
    return p.x >= -0.5 && p.x <= size.width - 0.5 && p.y >= -0.5 && p.y <= size.height - 0.5;
}

//! The focal each image-of-the-absolute-conic constraint alone gives for H with principal point pp and square
//! pixels (NaN when that constraint gives no positive f^2). A homography of a real pinhole gives twice the same.
void constraintFocals(const cv::Matx33d& H, const cv::Point2d& pp, double& f_orthogonality, double& f_equal_norms)
{
    const cv::Matx33d Hc = cv::Matx33d(1, 0, -pp.x, 0, 1, -pp.y, 0, 0, 1) * H;
    const double a1 = Hc(0, 0), b1 = Hc(1, 0), c1 = Hc(2, 0), a2 = Hc(0, 1), b2 = Hc(1, 1), c2 = Hc(2, 1);
    const double f2_orth = -(a1 * a2 + b1 * b2) / (c1 * c2);
    const double f2_eq = -(a1 * a1 + b1 * b1 - a2 * a2 - b2 * b2) / (c1 * c1 - c2 * c2);
    f_orthogonality = f2_orth > 0 ? std::sqrt(f2_orth) : NAN;
    f_equal_norms = f2_eq > 0 ? std::sqrt(f2_eq) : NAN;
}

//! Mean image distance between a calibrated camera's projection of floor points and their true image; points
//! behind the camera are counted in `behind` and left out.
double gridError(const sp::FloorCalibration& c, const std::vector<cv::Point2d>& floor,
                 const std::vector<cv::Point2d>& image, int& behind, double& max_px, int& compared)
{
    std::vector<double> errors;
    behind = 0;
    for (size_t k = 0; k < floor.size(); ++k)
    {
        const cv::Vec3d X = c.floorToWorld(floor[k]);
        if (!(c.camera.toCamera(X)[2] > 0))
        {
            ++behind;
            continue;
        }
        errors.push_back(cv::norm(c.camera.project(X) - image[k]));
    }
    compared = (int)errors.size();
    max_px = errors.empty() ? NAN : *std::max_element(errors.begin(), errors.end());
    return mean(errors);
}

//! Calibrates from noisy marks of the goal-area corners as a pinhole camera `truth` sees them, and measures the
//! whole-pitch error against `truth`: what a user marking real frames of the same geometry would get.
void noiseStudy(const sp::FloorCalibration& truth, const std::vector<cv::Point2d>& corner_floor,
                const std::vector<cv::Point2d>& grid_floor, const cv::Size2d& rect_size,
                const cv::Ptr<sp::FloorCalibrator>& calibrator, WorldCupSample& s)
{
    std::vector<cv::Point2d> exact_corners, grid_image;
    for (const cv::Point2d& f : corner_floor)
        exact_corners.push_back(truth.camera.project(truth.floorToWorld(f)));
    for (const cv::Point2d& f : grid_floor)
        grid_image.push_back(truth.camera.project(truth.floorToWorld(f)));
    // One seed per goal area, so every figure is reproducible and independent of the evaluation order.
    std::seed_seq seed{(unsigned)(s.split == "test"), (unsigned)std::strtoul(s.frame.c_str(), nullptr, 10),
                       (unsigned)s.end};
    std::mt19937 rng(seed);
    s.noise_error_px.assign(kNoiseSigmaCount, {});
    s.noise_focal_error_pct.assign(kNoiseSigmaCount, {});
    s.noise_within_2_sigma.assign(kNoiseSigmaCount, 0);
    for (int k = 0; k < kNoiseSigmaCount; ++k)
    {
        std::normal_distribution<double> noise(0.0, kNoiseSigmasPx[k]);
        for (int t = 0; t < kNoiseTrials; ++t)
        {
            std::vector<cv::Point2d> marked = exact_corners;
            for (cv::Point2d& p : marked)
            {
                p.x += noise(rng);
                p.y += noise(rng);
            }
            try
            {
                const sp::FloorCalibration c = calibrator->calibrate(marked, rect_size);
                int behind = 0, compared = 0;
                double max_px = 0;
                const double e = gridError(c, grid_floor, grid_image, behind, max_px, compared);
                s.noise_error_px[k].push_back(behind > 0 ? std::numeric_limits<double>::infinity() : e);
                s.noise_focal_error_pct[k].push_back(100.0 * std::abs(c.camera.fx - truth.camera.fx) /
                                                     truth.camera.fx);
                // focal_std_px is for Params::point_noise_px = 1 px; it scales linearly with the noise.
                if (std::abs(c.camera.fx - truth.camera.fx) <= 2 * c.focal_std_px * kNoiseSigmasPx[k])
                    ++s.noise_within_2_sigma[k];
            }
            catch (const cv::Exception&)
            {
                s.noise_error_px[k].push_back(std::numeric_limits<double>::infinity());
            }
        }
    }
}

WorldCupSample evalGoalArea(const std::string& split, const std::string& frame, int end, cv::Matx33d H,
                            const PitchTemplate& pitch, const sp::FloorCalibrator::Params& params, bool& usable)
{
    WorldCupSample s;
    s.split = split;
    s.frame = frame;
    s.end = end;
    usable = false;
    const cv::Size image_size = params.image_size;
    const std::vector<cv::Point2d> corners_m = pitch.goalArea(end);
    // Fix the homography's sign so that the goal area is in front (w > 0); a goal area that straddles the
    // horizon cannot be wholly visible.
    if (applyHomography(H, corners_m[0])[2] < 0)
        H = -H;
    std::vector<cv::Point2d> image_corners;
    for (const cv::Point2d& c : corners_m)
    {
        const cv::Vec3d x = applyHomography(H, c);
        if (!(x[2] > 0))
            return s;
        const cv::Point2d p(x[0] / x[2], x[1] / x[2]);
        if (!insideImage(p, image_size))
            return s;
        image_corners.push_back(p);
    }
    usable = true;

    // Floor coordinates (a, b) of a template point: a along c1->c2, b along c1->c4, exactly as the calibrator
    // was given the corners; the world point is then FloorCalibration::floorToWorld(a, b).
    const cv::Point2d c1 = corners_m[0];
    const cv::Point2d e_a = (corners_m[1] - c1) * (1.0 / cv::norm(corners_m[1] - c1));
    const cv::Point2d e_b = (corners_m[3] - c1) * (1.0 / cv::norm(corners_m[3] - c1));
    auto floorCoords = [&](const cv::Point2d& P) { return cv::Point2d((P - c1).dot(e_a), (P - c1).dot(e_b)); };

    // The visible 1 m grid of the pitch and its ground-truth image.
    std::vector<cv::Point2d> grid_floor, grid_image;
    for (int i = 0; i <= (int)std::floor(pitch.length + 1e-9); ++i)
        for (int j = 0; j <= (int)std::floor(pitch.width + 1e-9); ++j)
        {
            const cv::Point2d P(i, j);
            const cv::Vec3d x = applyHomography(H, P);
            if (!(x[2] > 0))
                continue;
            const cv::Point2d p(x[0] / x[2], x[1] / x[2]);
            if (!insideImage(p, image_size))
                continue;
            grid_floor.push_back(floorCoords(P));
            grid_image.push_back(p);
        }

    const cv::Size2d rect_size(pitch.goal_depth, pitch.goal_width);
    const cv::Ptr<sp::FloorCalibrator> calibrator = sp::FloorCalibrator::create(params);
    try
    {
        const sp::FloorCalibration c = calibrator->calibrate(image_corners, rect_size);
        s.focal = c.camera.fx;
        s.focal_std = c.focal_std_px;
        s.mean_px = gridError(c, grid_floor, grid_image, s.behind_calibrated, s.max_px, s.grid_points);
    }
    catch (const cv::Exception& e)
    {
        s.failure = e.err;
    }

    const cv::Point2d pp((image_size.width - 1) * 0.5, (image_size.height - 1) * 0.5);
    constraintFocals(H, pp, s.focal_orthogonality, s.focal_equal_norms);
    // What any camera with the principal point at the centre and square pixels can reach on this frame: the
    // pinhole fitted to the whole visible grid. Its residual measures how far the ground truth is from that model.
    if (grid_floor.size() >= 4)
    {
        int behind = 0, compared = 0;
        double max_px = 0;
        sp::FloorCalibration oracle;
        std::vector<cv::Point2d> corner_floor;
        for (const cv::Point2d& c : corners_m)
            corner_floor.push_back(floorCoords(c));
        try
        {
            // The goal-area corners first: the calibrator needs its first four points in general position.
            std::vector<cv::Point2d> fit_image = image_corners, fit_floor = corner_floor;
            fit_image.insert(fit_image.end(), grid_image.begin(), grid_image.end());
            fit_floor.insert(fit_floor.end(), grid_floor.begin(), grid_floor.end());
            oracle = calibrator->calibrateFloorPoints(fit_image, fit_floor);
            s.oracle_mean_px = gridError(oracle, grid_floor, grid_image, behind, max_px, compared);
            s.oracle_focal = oracle.camera.fx;
        }
        catch (const cv::Exception&)
        {
        }
        // The same 4 corners with that focal given: how much of the error is the focal's.
        if (s.oracle_focal > 0)
        {
            noiseStudy(oracle, corner_floor, grid_floor, rect_size, calibrator, s);
            sp::FloorCalibrator::Params given = params;
            given.focal = s.oracle_focal;
            try
            {
                const sp::FloorCalibration c = sp::FloorCalibrator::create(given)->calibrate(image_corners, rect_size);
                s.given_focal_mean_px = gridError(c, grid_floor, grid_image, behind, max_px, compared);
            }
            catch (const cv::Exception&)
            {
            }
        }
    }
    return s;
}

//! Frame names like "12.jpg" in numeric order.
bool frameLess(const std::string& a, const std::string& b)
{
    const long na = std::strtol(a.c_str(), nullptr, 10), nb = std::strtol(b.c_str(), nullptr, 10);
    return na != nb ? na < nb : a < b;
}

WorldCupResult evalWorldCup(const std::string& dir)
{
    WorldCupResult result;
    result.pitch = readTemplate(dir + "/DERIVED_worldcup2014_template_meters.json");
    const std::string path = dir + "/DERIVED_worldcup2014_homographies.json";
    const json doc = readJsonFile(path);
    cv::Size image_size(1280, 720);
    if (doc.contains("image_size"))
    {
        const cv::Point2d s = jsonPoint(doc["image_size"], path + ": image_size");
        image_size = cv::Size((int)s.x, (int)s.y);
    }
    sp::FloorCalibrator::Params params;
    params.image_size = image_size;  // principal point at the image centre, square pixels: as the tool would

    for (const char* split : {"train_val", "test"})
    {
        if (!doc.contains(split) || !doc[split].is_object())
            throw DataError(path + ": no \"" + split + "\" object");
        std::vector<std::string> names;
        for (auto it = doc[split].begin(); it != doc[split].end(); ++it)
            names.push_back(it.key());
        std::sort(names.begin(), names.end(), frameLess);
        result.frames[split] = (int)names.size();
        for (const std::string& name : names)
        {
            const cv::Matx33d H = jsonMatrix(doc[split][name], path + ": " + split + "/" + name);
            for (int end = 0; end < 2; ++end)
            {
                bool usable = false;
                WorldCupSample s = evalGoalArea(split, name, end, H, result.pitch, params, usable);
                if (usable)
                    result.samples.push_back(s);
            }
        }
    }
    return result;
}

struct SplitSummary
{
    int frames_total = 0, frames_used = 0, samples = 0, failures = 0, behind_points = 0;
    int focal_within_2_sigma_of_best = 0;   // |f - f_best pinhole| <= 2 focal_std_px (at 1 px)
    Summary error_px;
    double median_failures_worst_px = NAN;  // median when a refused goal area counts as the worst error
    // Diagnostics.
    Summary oracle_px, given_focal_px;
    Summary focal_vs_best_pct;               // |f - f_best pinhole| / f_best, percent
    Summary relative_focal_std_pct;          // focal_std_px / f, percent
    Summary constraint_disagreement_pct;     // |f_orthogonality - f_equal_norms| / their mean, percent
};

SplitSummary summariseSplit(const WorldCupResult& r, const std::string& split)
{
    SplitSummary s;
    std::vector<std::string> used;
    std::vector<double> errors, errors_worst, oracle, given, vs_best, rel_std, disagreement;
    for (const WorldCupSample& w : r.samples)
    {
        if (!split.empty() && w.split != split)
            continue;
        ++s.samples;
        used.push_back(w.split + "/" + w.frame);
        if (std::isfinite(w.oracle_mean_px))
            oracle.push_back(w.oracle_mean_px);
        if (std::isfinite(w.given_focal_mean_px))
            given.push_back(w.given_focal_mean_px);
        if (std::isfinite(w.focal_orthogonality) && std::isfinite(w.focal_equal_norms))
            disagreement.push_back(200.0 * std::abs(w.focal_orthogonality - w.focal_equal_norms) /
                                   (w.focal_orthogonality + w.focal_equal_norms));
        if (!w.failure.empty())
        {
            ++s.failures;
            errors_worst.push_back(std::numeric_limits<double>::infinity());
            continue;
        }
        errors.push_back(w.mean_px);
        errors_worst.push_back(w.mean_px);
        s.behind_points += w.behind_calibrated;
        rel_std.push_back(100.0 * w.focal_std / w.focal);
        if (w.oracle_focal > 0)
        {
            vs_best.push_back(100.0 * std::abs(w.focal - w.oracle_focal) / w.oracle_focal);
            if (std::abs(w.focal - w.oracle_focal) <= 2 * w.focal_std)
                ++s.focal_within_2_sigma_of_best;
        }
    }
    std::sort(used.begin(), used.end());
    s.frames_used = (int)(std::unique(used.begin(), used.end()) - used.begin());
    for (const auto& kv : r.frames)
        if (split.empty() || kv.first == split)
            s.frames_total += kv.second;
    s.error_px = summarise(errors);
    if (!errors_worst.empty())
    {
        // The lower median with the failures at the top: no interpolation towards infinity.
        std::sort(errors_worst.begin(), errors_worst.end());
        s.median_failures_worst_px = quantile(errors_worst, 0.5);
        if (!std::isfinite(s.median_failures_worst_px))
            s.median_failures_worst_px = errors_worst[(errors_worst.size() - 1) / 2];
    }
    s.oracle_px = summarise(oracle);
    s.given_focal_px = summarise(given);
    s.focal_vs_best_pct = summarise(vs_best);
    s.relative_focal_std_pct = summarise(rel_std);
    s.constraint_disagreement_pct = summarise(disagreement);
    return s;
}

struct NoiseSummary
{
    double sigma_px = 0;
    int trials = 0, failures = 0;         // failures: refused, or part of the visible pitch put behind the camera
    int within_2_sigma = 0;               // successful trials whose focal error is within 2 reported sigma
    Summary error_px;                     // failures counted as infinitely bad (median and p90 stay meaningful)
    Summary focal_error_pct;              // over the successful trials
};

std::vector<NoiseSummary> summariseNoise(const WorldCupResult& r)
{
    std::vector<NoiseSummary> out;
    for (int k = 0; k < kNoiseSigmaCount; ++k)
    {
        NoiseSummary n;
        n.sigma_px = kNoiseSigmasPx[k];
        std::vector<double> errors, focal;
        for (const WorldCupSample& w : r.samples)
        {
            if ((int)w.noise_error_px.size() <= k)
                continue;
            for (double e : w.noise_error_px[k])
            {
                ++n.trials;
                if (!std::isfinite(e))
                    ++n.failures;
                errors.push_back(e);
            }
            focal.insert(focal.end(), w.noise_focal_error_pct[k].begin(), w.noise_focal_error_pct[k].end());
            n.within_2_sigma += w.noise_within_2_sigma[k];
        }
        std::sort(errors.begin(), errors.end());
        n.error_px.count = (int)errors.size();
        if (!errors.empty())
        {
            // Order statistics without interpolation, so that an infinite neighbour does not leak in.
            n.error_px.median = errors[(errors.size() - 1) / 2];
            n.error_px.p90 = errors[(size_t)std::floor(0.9 * (errors.size() - 1))];
            n.error_px.max = errors.back();
        }
        n.focal_error_pct = summarise(focal);
        out.push_back(n);
    }
    return out;
}

// ---------------------------------------------------------------------------------------------------------------
// 3. World Cup 2014 from the lines in view (FloorCalibrator::calibrateFeatures)

// Points a user marks along a line or circle: at most this many, spread over its visible part, which must span
// at least kMinMarkedSpanPx pixels (a stub at the image border is not marked), with kLineNoisePx Gaussian noise.
const int kPointsPerLine = 6;
const double kMinMarkedSpanPx = 30;
const double kLineNoisePx = 1.0;
const double kLinesTargetPx = 4.0;      // whole-pitch median
const double kLinesRefusalTargetPct = 2.0;

//! The dataset's pitch markings in metres: straight lines (collinear segments joined) and circles fitted to the
//! polylines of its arcs.
struct PitchMarkings
{
    std::vector<std::pair<cv::Point2d, cv::Point2d>> lines;
    std::vector<std::pair<cv::Point2d, double>> circles;  // centre, radius
};

PitchMarkings readMarkings(const std::string& path)
{
    const json doc = readJsonFile(path);
    if (!doc.contains("points") || !doc.contains("line_segment_index"))
        throw DataError(path + ": no \"points\" or \"line_segment_index\"");
    std::vector<cv::Point2d> points;
    for (const json& p : doc["points"])
        points.push_back(jsonPoint(p, path));
    std::vector<std::pair<cv::Point2d, cv::Point2d>> straight, arcs;
    for (const json& s : doc["line_segment_index"])
    {
        const cv::Point2d a = points.at(s.at(0).get<size_t>()), b = points.at(s.at(1).get<size_t>());
        (cv::norm(a - b) > 3.0 ? straight : arcs).push_back({a, b});
    }
    PitchMarkings m;
    // Join collinear straight segments into one line (the touch lines come in four pieces).
    std::vector<bool> used(straight.size(), false);
    for (size_t i = 0; i < straight.size(); ++i)
    {
        if (used[i])
            continue;
        cv::Point2d a = straight[i].first, b = straight[i].second;
        const cv::Point2d d = (b - a) * (1.0 / cv::norm(b - a));
        const auto offLine = [&](const cv::Point2d& p) { return std::abs((p - a).cross(d)); };
        // Only pieces that touch: the two penalty areas' sides are collinear but no line joins them.
        const auto touches = [&](const std::pair<cv::Point2d, cv::Point2d>& s) {
            for (const cv::Point2d& p : {s.first, s.second})
                if (cv::norm(p - a) < 1e-3 || cv::norm(p - b) < 1e-3)
                    return true;
            return false;
        };
        for (bool grown = true; grown;)
        {
            grown = false;
        for (size_t j = i + 1; j < straight.size(); ++j)
            if (!used[j] && offLine(straight[j].first) < 1e-3 && offLine(straight[j].second) < 1e-3 &&
                touches(straight[j]))
            {
                grown = true;
                used[j] = true;
                for (const cv::Point2d& p : {straight[j].first, straight[j].second})
                {
                    if ((p - a).dot(d) < 0)
                        a = p;
                    if ((p - b).dot(d) > 0)
                        b = p;
                }
            }
        }
        m.lines.push_back({a, b});
    }
    // Arcs: chains of short segments, each fitted by a least-squares circle (Kasa).
    std::vector<bool> arc_used(arcs.size(), false);
    for (size_t i = 0; i < arcs.size(); ++i)
    {
        if (arc_used[i])
            continue;
        std::vector<cv::Point2d> chain = {arcs[i].first, arcs[i].second};
        arc_used[i] = true;
        for (bool grown = true; grown;)
        {
            grown = false;
            for (size_t j = 0; j < arcs.size(); ++j)
                if (!arc_used[j] && (cv::norm(arcs[j].first - chain.back()) < 1e-6))
                {
                    chain.push_back(arcs[j].second);
                    arc_used[j] = grown = true;
                }
        }
        cv::Mat A((int)chain.size(), 3, CV_64F), rhs((int)chain.size(), 1, CV_64F);
        for (int k = 0; k < A.rows; ++k)
        {
            A.at<double>(k, 0) = 2 * chain[k].x;
            A.at<double>(k, 1) = 2 * chain[k].y;
            A.at<double>(k, 2) = 1;
            rhs.at<double>(k) = chain[k].dot(chain[k]);
        }
        cv::Mat x;
        cv::solve(A, rhs, x, cv::DECOMP_SVD);
        const cv::Point2d c(x.at<double>(0), x.at<double>(1));
        m.circles.push_back({c, std::sqrt(x.at<double>(2) + c.dot(c))});
    }
    return m;
}

struct LinesSample
{
    std::string split, frame;
    int lines = 0, circles = 0, marks = 0;
    double mean_px = NAN, focal = NAN, focal_std = NAN;
    cv::Point2d principal_point{NAN, NAN};
    double oracle_mean_px = NAN;  // best centred pinhole fitted to the whole visible grid
    double centred_mean_px = NAN; // the same marks, the principal point held at the image centre
    std::string failure;
};

//! Up to kPointsPerLine image points, evenly spread over the visible part of a floor curve, noisy.
std::vector<cv::Point2d> markAlong(const cv::Matx33d& H, const std::vector<cv::Point2d>& curve, const cv::Size& size,
                                   std::mt19937& rng)
{
    std::vector<cv::Point2d> visible;
    for (const cv::Point2d& P : curve)
    {
        const cv::Vec3d x = applyHomography(H, P);
        if (!(x[2] > 0))
            continue;
        const cv::Point2d p(x[0] / x[2], x[1] / x[2]);
        if (insideImage(p, size))
            visible.push_back(p);
    }
    double span = 0;
    for (const cv::Point2d& p : visible)
        span = std::max(span, cv::norm(p - visible.front()));
    std::vector<cv::Point2d> out;
    if (visible.size() < 2 || span < kMinMarkedSpanPx)
        return out;
    std::normal_distribution<double> noise(0.0, kLineNoisePx);
    const int n = std::min<int>(kPointsPerLine, (int)visible.size());
    for (int k = 0; k < n; ++k)
    {
        const cv::Point2d p = visible[(size_t)std::lround(k * (visible.size() - 1.0) / (n - 1))];
        out.emplace_back(p.x + noise(rng), p.y + noise(rng));
    }
    return out;
}

LinesSample evalLinesView(const std::string& split, const std::string& frame, cv::Matx33d H,
                          const PitchMarkings& m, const PitchTemplate& pitch, const sp::FloorCalibrator& calibrator,
                          const sp::FloorCalibrator& centred, const cv::Size& size)
{
    LinesSample s;
    s.split = split;
    s.frame = frame;
    if (applyHomography(H, cv::Point2d(pitch.length / 2, pitch.width / 2))[2] < 0 &&
        applyHomography(H, cv::Point2d(0, 0))[2] < 0)
        H = -H;
    std::seed_seq seed{(unsigned)(split == "test"), (unsigned)std::strtoul(frame.c_str(), nullptr, 10), 7u};
    std::mt19937 rng(seed);
    sp::FloorFeatures features;
    for (const auto& l : m.lines)
    {
        std::vector<cv::Point2d> curve;
        for (int k = 0; k <= 1000; ++k)
            curve.push_back(l.first + (l.second - l.first) * (k / 1000.0));
        const std::vector<cv::Point2d> image = markAlong(H, curve, size, rng);
        if (!image.empty())
            features.lines.push_back(sp::FloorLineFeature{l.first, l.second, image, ""});
    }
    for (const auto& c : m.circles)
    {
        std::vector<cv::Point2d> curve;
        for (int k = 0; k < 1440; ++k)
            curve.push_back(c.first + c.second * cv::Point2d(std::cos(k * CV_PI / 720), std::sin(k * CV_PI / 720)));
        // Only the drawn part of an arc (the penalty arcs lie outside the penalty area).
        std::vector<cv::Point2d> drawn;
        for (const cv::Point2d& P : curve)
            if (c.first.x > 20 && c.first.x < pitch.length - 20)
                drawn.push_back(P);
            else if (std::abs(P.x - (c.first.x < 20 ? 0.0 : pitch.length)) > 16.4592 + 1e-6)
                drawn.push_back(P);
        const std::vector<cv::Point2d> image = markAlong(H, drawn, size, rng);
        if (!image.empty())
            features.circles.push_back(sp::FloorCircleFeature{c.first, c.second, image, ""});
    }
    s.lines = (int)features.lines.size();
    s.circles = (int)features.circles.size();
    s.marks = features.markCount();

    // The visible 1 m grid of the pitch and its ground-truth image.
    std::vector<cv::Point2d> grid_floor, grid_image;
    for (int i = 0; i <= (int)std::floor(pitch.length + 1e-9); ++i)
        for (int j = 0; j <= (int)std::floor(pitch.width + 1e-9); ++j)
        {
            const cv::Vec3d x = applyHomography(H, cv::Point2d(i, j));
            if (!(x[2] > 0))
                continue;
            const cv::Point2d p(x[0] / x[2], x[1] / x[2]);
            if (!insideImage(p, size))
                continue;
            grid_floor.emplace_back(i, j);
            grid_image.push_back(p);
        }
    int behind = 0, compared = 0;
    double max_px = 0;
    try
    {
        const sp::FloorCalibration c = calibrator.calibrateFeatures(features);
        s.focal = c.camera.fx;
        s.principal_point = cv::Point2d(c.camera.cx, c.camera.cy);
        s.focal_std = c.focal_std_px;
        s.mean_px = gridError(c, grid_floor, grid_image, behind, max_px, compared);
        if (behind > 0)
            s.mean_px = std::numeric_limits<double>::infinity();
    }
    catch (const cv::Exception& e)
    {
        s.failure = e.err;
    }
    try
    {
        int centred_behind = 0;
        s.centred_mean_px = gridError(centred.calibrateFeatures(features), grid_floor, grid_image, centred_behind,
                                      max_px, compared);
        if (centred_behind > 0)
            s.centred_mean_px = std::numeric_limits<double>::infinity();
    }
    catch (const cv::Exception&)
    {
    }
    if (grid_floor.size() >= 4)
        try
        {
            // The four extreme grid points first: calibrateFloorPoints takes its start from the first four.
            size_t ext[4] = {0, 0, 0, 0};
            for (size_t k = 0; k < grid_image.size(); ++k)
            {
                const cv::Point2d& p = grid_image[k];
                const auto key = [&](size_t i, int which) {
                    const cv::Point2d& q = grid_image[i];
                    return which == 0 ? q.x + q.y : which == 1 ? q.x - q.y : which == 2 ? -q.x - q.y : q.y - q.x;
                };
                for (int w = 0; w < 4; ++w)
                    if ((w == 0 ? p.x + p.y : w == 1 ? p.x - p.y : w == 2 ? -p.x - p.y : p.y - p.x) > key(ext[w], w))
                        ext[w] = k;
            }
            std::vector<cv::Point2d> fit_image, fit_floor;
            for (size_t k : ext)
            {
                fit_image.push_back(grid_image[k]);
                fit_floor.push_back(grid_floor[k]);
            }
            fit_image.insert(fit_image.end(), grid_image.begin(), grid_image.end());
            fit_floor.insert(fit_floor.end(), grid_floor.begin(), grid_floor.end());
            const sp::FloorCalibration oracle = calibrator.calibrateFloorPoints(fit_image, fit_floor);
            s.oracle_mean_px = gridError(oracle, grid_floor, grid_image, behind, max_px, compared);
        }
        catch (const cv::Exception&)
        {
        }
    return s;
}

struct LinesResult
{
    std::vector<LinesSample> samples;
    int refused = 0;
    Summary error_px, oracle_px, centred_px, focal_rel_std_pct;
    double median_failures_worst_px = NAN;
};

LinesResult evalWorldCupLines(const std::string& dir)
{
    const PitchTemplate pitch = readTemplate(dir + "/DERIVED_worldcup2014_template_meters.json");
    const PitchMarkings markings = readMarkings(dir + "/DERIVED_worldcup2014_template_meters.json");
    const std::string path = dir + "/DERIVED_worldcup2014_homographies.json";
    const json doc = readJsonFile(path);
    cv::Size size(1280, 720);
    if (doc.contains("image_size"))
    {
        const cv::Point2d s = jsonPoint(doc["image_size"], path + ": image_size");
        size = cv::Size((int)s.x, (int)s.y);
    }
    sp::FloorCalibrator::Params params;
    params.image_size = size;
    // The dataset's template coordinates turn clockwise seen from above (its Y axis points from the near touch
    // line to the far one as image rows do): a user naming template lines knows which way round the template is,
    // and it tells a midfield view from its mirror image.
    params.floor_y_sign = -1;
    const cv::Ptr<sp::FloorCalibrator> calibrator = sp::FloorCalibrator::create(params);
    params.principal_point_sigma = 0;
    const cv::Ptr<sp::FloorCalibrator> centred = sp::FloorCalibrator::create(params);
    LinesResult r;
    std::vector<double> errors, worst, oracle, rel_std, held;
    for (const char* split : {"train_val", "test"})
    {
        std::vector<std::string> names;
        for (auto it = doc.at(split).begin(); it != doc.at(split).end(); ++it)
            names.push_back(it.key());
        std::sort(names.begin(), names.end(), frameLess);
        for (const std::string& name : names)
        {
            const cv::Matx33d H = jsonMatrix(doc[split][name], path + ": " + split + "/" + name);
            LinesSample s = evalLinesView(split, name, H, markings, pitch, *calibrator, *centred, size);
            if (std::isfinite(s.oracle_mean_px))
                oracle.push_back(s.oracle_mean_px);
            if (std::isfinite(s.centred_mean_px))
                held.push_back(s.centred_mean_px);
            if (!s.failure.empty() || !std::isfinite(s.mean_px))
            {
                ++r.refused;
                worst.push_back(std::numeric_limits<double>::infinity());
            }
            else
            {
                errors.push_back(s.mean_px);
                worst.push_back(s.mean_px);
                rel_std.push_back(100 * s.focal_std / s.focal);
            }
            r.samples.push_back(s);
        }
    }
    r.error_px = summarise(errors);
    r.oracle_px = summarise(oracle);
    r.centred_px = summarise(held);
    r.focal_rel_std_pct = summarise(rel_std);
    std::sort(worst.begin(), worst.end());
    if (!worst.empty())
        r.median_failures_worst_px = worst[(worst.size() - 1) / 2];
    return r;
}

void printLines(const LinesResult& r)
{
    const double refused_pct = 100.0 * r.refused / std::max<size_t>(1, r.samples.size());
    std::cout << "\nWorld Cup 2014 from the pitch lines in view (every view; up to " << kPointsPerLine
              << " points along each line and circle spanning >= " << kMinMarkedSpanPx << " px, "
              << kLineNoisePx << " px noise; error = mean over the visible 1 m grid)\n";
    std::cout << "  views  refused  refused_%  median_px  mean_px  p90_px   max_px  median_px_refused_as_worst  "
                 "best_pinhole_median_px  centre_held_median_px  focal_std/f_median_%\n";
    std::cout << std::setw(7) << r.samples.size() << std::setw(9) << r.refused << std::setw(11) << fmt(refused_pct, 2)
              << std::setw(11) << fmt(r.error_px.median, 2) << std::setw(9) << fmt(r.error_px.mean, 2) << std::setw(8)
              << fmt(r.error_px.p90, 2) << std::setw(9) << fmt(r.error_px.max, 1) << std::setw(28)
              << fmt(r.median_failures_worst_px, 2) << std::setw(24) << fmt(r.oracle_px.median, 2) << std::setw(23)
              << fmt(r.centred_px.median, 2) << std::setw(22) << fmt(r.focal_rel_std_pct.median, 1) << "\n";
    const bool met = r.error_px.median <= kLinesTargetPx && refused_pct <= kLinesRefusalTargetPct;
    std::cout << "  target median <= " << kLinesTargetPx << " px and refusals <= " << kLinesRefusalTargetPct
              << " %: " << (met ? "met" : "MISSED") << "\n";
    for (const LinesSample& s : r.samples)
        if (!s.failure.empty())
            std::cout << "  refused " << s.split << "/" << s.frame << " (" << s.lines << " lines, " << s.circles
                      << " circles): " << s.failure << "\n";
        else if (!std::isfinite(s.mean_px))
            std::cout << "  refused " << s.split << "/" << s.frame << ": part of the visible pitch behind the camera\n";
}

json toJson(const LinesResult& r)
{
    json samples = json::array();
    for (const LinesSample& s : r.samples)
    {
        json j = {{"split", s.split}, {"frame", s.frame}, {"lines", s.lines}, {"circles", s.circles},
                  {"marks", s.marks}, {"mean_px", s.mean_px}, {"focal_px", s.focal}, {"focal_std_px", s.focal_std},
                  {"principal_point", {s.principal_point.x, s.principal_point.y}},
                  {"best_pinhole_mean_px", s.oracle_mean_px}, {"centre_held_mean_px", s.centred_mean_px}};
        if (!s.failure.empty())
            j["failure"] = s.failure;
        samples.push_back(j);
    }
    const double refused_pct = 100.0 * r.refused / std::max<size_t>(1, r.samples.size());
    return {{"views", r.samples.size()}, {"refused", r.refused}, {"refused_pct", refused_pct},
            {"points_per_line", kPointsPerLine}, {"min_marked_span_px", kMinMarkedSpanPx},
            {"noise_px", kLineNoisePx}, {"error_px", toJson(r.error_px)},
            {"median_px_refused_as_worst", r.median_failures_worst_px}, {"best_pinhole_px", toJson(r.oracle_px)},
            {"centre_held_px", toJson(r.centred_px)}, {"relative_focal_std_pct", toJson(r.focal_rel_std_pct)}, {"target_median_px", kLinesTargetPx},
            {"target_refused_pct", kLinesRefusalTargetPct},
            {"target_met", r.error_px.median <= kLinesTargetPx && refused_pct <= kLinesRefusalTargetPct},
            {"samples", samples}};
}

// ---------------------------------------------------------------------------------------------------------------
// Output

void printTable(const ChessboardResult& cb, const WorldCupResult& wc)
{
    std::cout << "FloorCalibrator on real data\n\n";
    std::cout << "Chessboard (OpenCV left views, 4 outer inner corners = 0.200 x 0.125 m rectangle, undistorted; "
                 "reference fx = "
              << fmt(cb.reference_fx, 2) << " px, principal point (" << fmt(cb.principal_point.x, 2) << ", "
              << fmt(cb.principal_point.y, 2) << "))\n";
    std::cout << "  view        focal_px  error_%  focal_std_px  |err|/std  rms_px  focal_54pts_px\n";
    for (const ChessboardView& v : cb.views)
    {
        std::cout << "  " << std::left << std::setw(10) << v.name << std::right;
        if (!v.failure.empty())
        {
            std::cout << "  failed: " << v.failure << "\n";
            continue;
        }
        std::cout << std::setw(10) << fmt(v.focal, 1) << std::setw(9) << fmt(v.error_pct, 2) << std::setw(14)
                  << fmt(v.focal_std, 1) << std::setw(11)
                  << fmt(std::abs(v.focal - cb.reference_fx) / v.focal_std, 2) << std::setw(8) << fmt(v.rms, 3)
                  << std::setw(16) << fmt(v.focal_all54, 1) << "\n";
    }
    const Summary& e = cb.abs_error_pct;
    std::cout << "  |focal error| %: median " << fmt(e.median, 2) << ", mean " << fmt(e.mean, 2) << ", p90 "
              << fmt(e.p90, 2) << ", max " << fmt(e.max, 2) << " over " << e.count << " of " << cb.views.size()
              << " views; within 2 sigma: " << cb.within_2_sigma << "\n";
    const Summary& a = cb.abs_error_pct_all54;
    std::cout << "  (all 54 corners per view: median " << fmt(a.median, 2) << " %, mean " << fmt(a.mean, 2)
              << " %; the 4-corner views jointly, one focal: " << fmt(cb.joint_focal, 1) << " +- "
              << fmt(cb.joint_focal_std, 1) << " px)\n";
    const bool cb_met = e.median <= kChessboardTargetPct;
    std::cout << "  target median <= " << kChessboardTargetPct << " %: " << (cb_met ? "met" : "MISSED") << "\n\n";

    std::cout << "World Cup 2014 (goal areas 6 x 20 yd fully inside 1280x720, principal point at the centre; "
                 "error = mean over the visible 1 m pitch grid, pitch "
              << fmt(wc.pitch.length, 2) << " x " << fmt(wc.pitch.width, 2) << " m)\n";
    std::cout << "  split      frames  used  goal_areas  failed  median_px  mean_px  p90_px   max_px  "
                 "median_px_failed_as_worst\n";
    for (const std::string split : {"train_val", "test", ""})
    {
        const SplitSummary s = summariseSplit(wc, split);
        std::cout << "  " << std::left << std::setw(9) << (split.empty() ? "all" : split) << std::right
                  << std::setw(8) << s.frames_total << std::setw(6) << s.frames_used << std::setw(12) << s.samples
                  << std::setw(8) << s.failures << std::setw(11) << fmt(s.error_px.median, 2) << std::setw(9)
                  << fmt(s.error_px.mean, 2) << std::setw(8) << fmt(s.error_px.p90, 2) << std::setw(9)
                  << fmt(s.error_px.max, 1) << std::setw(27) << fmt(s.median_failures_worst_px, 2) << "\n";
    }
    const SplitSummary all = summariseSplit(wc, "");
    const bool wc_met = all.error_px.median <= kWorldCupTargetPx;
    std::cout << "  target median <= " << kWorldCupTargetPx << " px (all): " << (wc_met ? "met" : "MISSED") << "\n";
    std::cout << "  diagnostics (medians)  best_pinhole_px  4_corners_given_best_focal_px  |f-f_best|_%  "
                 "focal_std/f_%  constraint_focals_disagree_%  f_within_2_sigma_of_f_best\n";
    for (const std::string split : {"train_val", "test", ""})
    {
        const SplitSummary s = summariseSplit(wc, split);
        std::cout << "  " << std::left << std::setw(21) << (split.empty() ? "all" : split) << std::right
                  << std::setw(17) << fmt(s.oracle_px.median, 2) << std::setw(31) << fmt(s.given_focal_px.median, 2)
                  << std::setw(14) << fmt(s.focal_vs_best_pct.median, 1) << std::setw(15)
                  << fmt(s.relative_focal_std_pct.median, 1) << std::setw(29)
                  << fmt(s.constraint_disagreement_pct.median, 1) << std::setw(20)
                  << cv::format("%d / %d", s.focal_within_2_sigma_of_best, s.focal_vs_best_pct.count) << "\n";
    }
    std::cout << "  mark-noise study (best pinhole of each goal-area frame as truth, its 4 corners + Gaussian noise, "
              << kNoiseTrials << " trials each; failures = refused or pitch behind the camera)\n";
    std::cout << "  noise_px  trials  failures  median_px  p90_px  focal_error_median_%  focal_error_p90_%  "
                 "focal_within_2_sigma_%\n";
    for (const NoiseSummary& n : summariseNoise(wc))
        std::cout << std::setw(10) << fmt(n.sigma_px, 1) << std::setw(8) << n.trials << std::setw(10) << n.failures
                  << std::setw(11) << fmt(n.error_px.median, 2) << std::setw(8) << fmt(n.error_px.p90, 2)
                  << std::setw(22) << fmt(n.focal_error_pct.median, 2) << std::setw(19)
                  << fmt(n.focal_error_pct.p90, 2) << std::setw(24)
                  << fmt(100.0 * n.within_2_sigma / std::max(1, n.trials - n.failures), 1) << "\n";
    for (const WorldCupSample& w : wc.samples)
        if (!w.failure.empty())
            std::cout << "  failed " << w.split << "/" << w.frame << " (goal area " << w.end << "): " << w.failure
                      << "\n";
}

json toJson(const ChessboardResult& cb, const WorldCupResult& wc)
{
    json views = json::array();
    for (const ChessboardView& v : cb.views)
    {
        json j = {{"view", v.name}, {"focal_px", v.focal}, {"error_pct", v.error_pct},
                  {"focal_std_px", v.focal_std}, {"rms_px", v.rms}, {"focal_54_points_px", v.focal_all54}};
        if (!v.failure.empty())
            j["failure"] = v.failure;
        views.push_back(j);
    }
    json chessboard = {{"reference_fx_px", cb.reference_fx},
                       {"principal_point", {cb.principal_point.x, cb.principal_point.y}},
                       {"views", views},
                       {"abs_focal_error_pct", toJson(cb.abs_error_pct)},
                       {"abs_focal_error_pct_54_points", toJson(cb.abs_error_pct_all54)},
                       {"within_2_sigma", cb.within_2_sigma},
                       {"joint_focal_px", cb.joint_focal},
                       {"joint_focal_std_px", cb.joint_focal_std},
                       {"target_median_pct", kChessboardTargetPct},
                       {"target_met", cb.abs_error_pct.median <= kChessboardTargetPct}};
    json samples = json::array();
    for (const WorldCupSample& w : wc.samples)
    {
        json j = {{"split", w.split}, {"frame", w.frame}, {"goal_area", w.end}, {"focal_px", w.focal},
                  {"focal_std_px", w.focal_std}, {"mean_px", w.mean_px}, {"max_px", w.max_px},
                  {"grid_points", w.grid_points}, {"behind_calibrated_camera", w.behind_calibrated},
                  {"best_pinhole_mean_px", w.oracle_mean_px}, {"best_pinhole_focal_px", w.oracle_focal},
                  {"given_best_focal_mean_px", w.given_focal_mean_px},
                  {"constraint_focal_orthogonality_px", w.focal_orthogonality},
                  {"constraint_focal_equal_norms_px", w.focal_equal_norms}};
        if (!w.failure.empty())
            j["failure"] = w.failure;
        samples.push_back(j);
    }
    json splits;
    for (const std::string split : {"train_val", "test", ""})
    {
        const SplitSummary s = summariseSplit(wc, split);
        splits[split.empty() ? "all" : split] = {{"frames", s.frames_total},   {"frames_used", s.frames_used},
                                                 {"goal_areas", s.samples},    {"failures", s.failures},
                                                 {"error_px", toJson(s.error_px)},
                                                 {"median_px_failed_as_worst", s.median_failures_worst_px},
                                                 {"best_pinhole_px", toJson(s.oracle_px)},
                                                 {"given_best_focal_px", toJson(s.given_focal_px)},
                                                 {"focal_within_2_sigma_of_best", s.focal_within_2_sigma_of_best},
                                                 {"focal_vs_best_pinhole_pct", toJson(s.focal_vs_best_pct)},
                                                 {"relative_focal_std_pct", toJson(s.relative_focal_std_pct)},
                                                 {"constraint_focals_disagreement_pct",
                                                  toJson(s.constraint_disagreement_pct)},
                                                 {"points_behind_calibrated_camera", s.behind_points}};
    }
    json noise = json::array();
    for (const NoiseSummary& n : summariseNoise(wc))
        noise.push_back({{"sigma_px", n.sigma_px},
                         {"trials", n.trials},
                         {"failures", n.failures},
                         {"median_px", n.error_px.median},
                         {"p90_px", n.error_px.p90},
                         {"focal_within_2_sigma", n.within_2_sigma},
                         {"focal_error_pct", toJson(n.focal_error_pct)}});
    const SplitSummary all = summariseSplit(wc, "");
    json worldcup = {{"mark_noise_study", noise},{"pitch_m", {wc.pitch.length, wc.pitch.width}},
                     {"goal_area_m", {wc.pitch.goal_depth, wc.pitch.goal_width}},
                     {"splits", splits},
                     {"samples", samples},
                     {"target_median_px", kWorldCupTargetPx},
                     {"target_met", all.error_px.median <= kWorldCupTargetPx}};
    return {{"chessboard", chessboard}, {"worldcup2014", worldcup}};
}

}  // namespace

int main(int argc, char** argv)
{
    std::string data_dir;
    bool as_json = false;
    for (int i = 1; i < argc; ++i)
    {
        const std::string a = argv[i];
        if (a == "--help" || a == "-h")
        {
            std::cout << kUsage;
            return 0;
        }
        if (a == "--json")
            as_json = true;
        else if (!a.empty() && a[0] == '-')
        {
            std::cerr << "error: unknown option '" << a << "' (see --help)\n";
            return 2;
        }
        else if (data_dir.empty())
            data_dir = a;
        else
        {
            std::cerr << "error: more than one DATA_DIR given ('" << data_dir << "', '" << a << "')\n";
            return 2;
        }
    }
    if (data_dir.empty())
    {
        std::cerr << "error: DATA_DIR is required (usage: sportpose_eval_calibration DATA_DIR [--json])\n";
        return 2;
    }
    std::error_code ec;
    if (!std::filesystem::is_directory(data_dir, ec))
    {
        std::cerr << "error: " << data_dir << ": not a folder (expected the shared data folder, ../shared/data)\n";
        return 2;
    }
    try
    {
        const ChessboardResult cb = evalChessboard(data_dir + "/calib/chessboard");
        const WorldCupResult wc = evalWorldCup(data_dir + "/field/worldcup2014");
        const LinesResult lines = evalWorldCupLines(data_dir + "/field/worldcup2014");
        if (as_json)
        {
            json j = toJson(cb, wc);
            j["worldcup2014_lines"] = toJson(lines);
            std::cout << j.dump(2) << "\n";
        }
        else
        {
            printTable(cb, wc);
            printLines(lines);
        }
    }
    catch (const DataError& e)
    {
        std::cerr << "error: " << e.what() << "\n";
        return 2;
    }
    catch (const cv::Exception& e)
    {
        std::cerr << "error: " << data_dir << ": " << e.err << "\n";
        return 2;
    }
    catch (const json::exception& e)
    {
        // A field of the expected name but the wrong type in one of the JSON files.
        std::cerr << "error: " << data_dir << ": unexpected JSON content (" << e.what() << ")\n";
        return 2;
    }
    return 0;
}
