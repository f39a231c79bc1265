// This file is part of sportpose. `sportpose calibrate`: camera from one image of a floor rectangle, or of the floor
// points, lines and circles in view (doc/formats.md, "Floor features").
#include <cmath>
#include <iomanip>
#include <iostream>

#include <opencv2/sportpose.hpp>

#include "cli_common.hpp"

namespace sportpose_cli {

namespace {

const char* kUsage =
    "usage: sportpose calibrate --image-size W H --rect-size A B --corners u1 v1 u2 v2 u3 v3 u4 v4\n"
    "                           [--principal-point CX CY] [--focal F] [--json]\n"
    "       sportpose calibrate --image-size W H --features FILE.json\n"
    "                           [--principal-point CX CY] [--focal F] [--json]\n\n"
    "Camera from one image of a floor rectangle of known size. The corners c1..c4 go round the rectangle;\n"
    "A = |c1c2| and B = |c1c4| in metres. The world frame: origin at c1, X along c1->c2, Z up towards the\n"
    "camera. --principal-point defaults to the image centre; --focal fixes the focal length (pixels), which\n"
    "makes views of a floor parallel to the image solvable. --json prints one JSON object on stdout.\n\n"
    "With --features, the camera comes from whatever is in view: FILE holds {\"points\": [{\"floor\": [a, b],\n"
    "\"image\": [u, v]}, ...], \"lines\": [{\"floor\": [[a1, b1], [a2, b2]], \"image\": [[u, v], ...]}, ...],\n"
    "\"circles\": [{\"centre\": [a, b], \"radius\": r, \"image\": [[u, v], ...]}, ...]} (each list optional):\n"
    "floor points in floor coordinates (metres), two or more image points anywhere along each visible line\n"
    "(its floor end points given), points along circles. The world point of (a, b) is (a, floor_y_sign * b, 0),\n"
    "Z up towards the camera; the output says floor_y_sign. Unless --principal-point is given, the principal\n"
    "point is estimated too, held near the image centre by a prior of 3 % of the image width.\n";

struct CalibrateOptions
{
    std::vector<double> image_size, rect_size, corners, principal_point;
    std::string features;
    double focal = 0;
    bool json = false;
};

CalibrateOptions parse(Args& args)
{
    CalibrateOptions o;
    while (!args.empty())
    {
        const std::string a = args.next();
        if (a == "--help" || a == "-h")
        {
            std::cout << kUsage;
            std::exit(EXIT_OK);
        }
        else if (a == "--image-size")
            o.image_size = args.numbers(a, 2);
        else if (a == "--rect-size")
            o.rect_size = args.numbers(a, 2);
        else if (a == "--corners")
            o.corners = args.numbers(a, 8);
        else if (a == "--features")
            o.features = args.value(a);
        else if (a == "--principal-point")
            o.principal_point = args.numbers(a, 2);
        else if (a == "--focal")
        {
            o.focal = args.numbers(a, 1)[0];
            if (!(o.focal > 0))
                throw CliError("--focal: must be positive, got " + std::to_string(o.focal));
        }
        else if (a == "--json")
            o.json = true;
        else
            throw CliError("calibrate: unknown option '" + a + "' (see sportpose calibrate --help)");
    }
    if (o.image_size.empty())
        throw CliError("calibrate: --image-size W H is required");
    if (!o.features.empty() && (!o.rect_size.empty() || !o.corners.empty()))
        throw CliError("calibrate: --features replaces --rect-size and --corners; give one or the other");
    if (o.rect_size.empty() && o.features.empty())
        throw CliError("calibrate: --rect-size A B is required");
    if (o.corners.empty() && o.features.empty())
        throw CliError("calibrate: --corners u1 v1 u2 v2 u3 v3 u4 v4 is required");
    for (double v : o.image_size)
        if (!(v >= 1) || v != std::floor(v) || v > 1e6)
            throw CliError("--image-size: W and H must be positive whole numbers of pixels");
    for (double v : o.rect_size)
        if (!(v > 0))
            throw CliError("--rect-size: A and B must be positive (metres)");
    return o;
}

nlohmann::json cameraJson(const cv::sportpose::FloorCalibration& calib)
{
    const cv::sportpose::PinholeCamera& cam = calib.camera;
    const cv::Matx33d R = cam.R();
    nlohmann::json j;
    j["fx"] = cam.fx;
    j["fy"] = cam.fy;
    j["cx"] = cam.cx;
    j["cy"] = cam.cy;
    j["rvec"] = jsonArray(cam.rvec, 3);
    j["tvec"] = jsonArray(cam.tvec, 3);
    j["R"] = nlohmann::json::array();
    for (int r = 0; r < 3; ++r)
        j["R"].push_back({R(r, 0), R(r, 1), R(r, 2)});
    j["camera_position"] = jsonArray(cam.position(), 3);
    return j;
}

// --features: the JSON of the rectangle's form without world_corners, with floor_y_sign.
int calibrateFeatures(const cv::sportpose::FloorCalibrator::Params& params, const CalibrateOptions& o)
{
    using namespace cv::sportpose;
    const FloorFeatures features = readFloorFeatures(o.features);
    const FloorCalibration calib = FloorCalibrator::create(params)->calibrateFeatures(features);
    const PinholeCamera& cam = calib.camera;
    if (o.json)
    {
        nlohmann::json j = cameraJson(calib);
        j["rms_px"] = calib.rms_px;
        j["focal_std_px"] = std::isfinite(calib.focal_std_px) ? nlohmann::json(calib.focal_std_px) : nlohmann::json();
        j["floor_y_sign"] = calib.floor_y_sign;
        printJson(j);
        return EXIT_OK;
    }
    const cv::Vec3d position = cam.position();
    std::cout << std::fixed << std::setprecision(2);
    std::cout << "focal        " << cam.fx << " px";
    if (std::isfinite(calib.focal_std_px))
        std::cout << " +- " << calib.focal_std_px << " px (1 px mark noise)";
    else
        std::cout << " (fixed)";
    std::cout << "\nprincipal    " << cam.cx << ", " << cam.cy << " px\n";
    std::cout << "camera at    " << position[0] << ", " << position[1] << ", " << position[2] << " m (world, Z up)\n";
    std::cout << std::setprecision(3) << "rms          " << calib.rms_px << " px over " << features.markCount()
              << " marks\n";
    std::cout << "floor        (a, b) is world (a, " << (calib.floor_y_sign > 0 ? "" : "-") << "b, 0): floor "
              << "coordinates turn " << (calib.floor_y_sign > 0 ? "counter-clockwise" : "clockwise")
              << " seen from above\n";
    return EXIT_OK;
}

}  // namespace

int runCalibrate(Args& args)
{
    const CalibrateOptions o = parse(args);
    using namespace cv::sportpose;
    FloorCalibrator::Params params;
    params.image_size = cv::Size((int)o.image_size[0], (int)o.image_size[1]);
    if (!o.principal_point.empty())
    {
        params.use_principal_point = true;
        params.principal_point = cv::Point2d(o.principal_point[0], o.principal_point[1]);
        params.principal_point_sigma = 0;  // given: held, for the features too
    }
    params.focal = o.focal;
    if (!o.features.empty())
        return calibrateFeatures(params, o);
    std::vector<cv::Point2d> corners;
    for (int i = 0; i < 4; ++i)
        corners.emplace_back(o.corners[2 * i], o.corners[2 * i + 1]);
    const cv::Size2d rect(o.rect_size[0], o.rect_size[1]);
    const FloorCalibration calib = FloorCalibrator::create(params)->calibrate(corners, rect);

    const PinholeCamera& cam = calib.camera;
    const cv::Matx33d R = cam.R();
    const cv::Vec3d position = cam.position();
    std::vector<cv::Vec3d> world_corners;
    for (const cv::Point2d& p : rectangleFloorPoints(rect))
        world_corners.push_back(calib.floorToWorld(p));

    if (o.json)
    {
        nlohmann::json j;
        j["fx"] = cam.fx;
        j["fy"] = cam.fy;
        j["cx"] = cam.cx;
        j["cy"] = cam.cy;
        j["rvec"] = jsonArray(cam.rvec, 3);
        j["tvec"] = jsonArray(cam.tvec, 3);
        j["R"] = nlohmann::json::array();
        for (int r = 0; r < 3; ++r)
            j["R"].push_back({R(r, 0), R(r, 1), R(r, 2)});
        j["camera_position"] = jsonArray(position, 3);
        j["world_corners"] = nlohmann::json::array();
        for (const cv::Vec3d& c : world_corners)
            j["world_corners"].push_back(jsonArray(c, 3));
        j["rms_px"] = calib.rms_px;
        j["focal_std_px"] = std::isfinite(calib.focal_std_px) ? nlohmann::json(calib.focal_std_px) : nlohmann::json();
        printJson(j);
        return EXIT_OK;
    }
    const cv::Vec3d rvec = cam.rvec;
    std::cout << std::fixed << std::setprecision(2);
    std::cout << "focal        " << cam.fx << " px";
    if (std::isfinite(calib.focal_std_px))
        std::cout << " +- " << calib.focal_std_px << " px (1 px corner noise)";
    else
        std::cout << " (fixed)";
    std::cout << "\nprincipal    " << cam.cx << ", " << cam.cy << " px\n";
    std::cout << "camera at    " << position[0] << ", " << position[1] << ", " << position[2] << " m (world, Z up)\n";
    std::cout << "rotation     " << std::setprecision(2) << cv::norm(rvec) * 180 / CV_PI << " deg about ("
              << std::setprecision(4) << rvec[0] / cv::norm(rvec) << ", " << rvec[1] / cv::norm(rvec) << ", "
              << rvec[2] / cv::norm(rvec) << ")\n";
    std::cout << std::setprecision(3) << "rms          " << calib.rms_px << " px\n";
    std::cout << "corners      " << (calib.floor_y_sign > 0 ? "counter-clockwise" : "clockwise")
              << " seen from above; c4 at (0, " << world_corners[3][1] << ", 0)\n";
    return EXIT_OK;
}

}  // namespace sportpose_cli
