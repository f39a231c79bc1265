// This file is part of sportpose. End-to-end tests of `sportpose calibrate` (README.md, "The command line"): the
// tool is run as a user runs it, its stdout, stderr and exit code captured.
#include <gtest/gtest.h>

#ifdef SPORTPOSE_HAVE_CLI

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/sportpose.hpp>

#include "cli_runner.hpp"
#include "synthetic_views.hpp"

using namespace cv;
using namespace cv::sportpose;
using namespace sportpose_test;

namespace {

std::string number(double x)
{
    return cv::format("%.17g", x);
}

std::vector<std::string> calibrateArgs(const SyntheticView& v, const std::vector<Point2d>& corners)
{
    std::vector<std::string> a = {"calibrate", "--image-size", std::to_string(v.image_size.width),
                                  std::to_string(v.image_size.height), "--rect-size", number(v.rect_size.width),
                                  number(v.rect_size.height), "--corners"};
    for (const Point2d& c : corners)
    {
        a.push_back(number(c.x));
        a.push_back(number(c.y));
    }
    return a;
}

std::vector<std::string> calibrateArgs(const SyntheticView& v)
{
    return calibrateArgs(v, v.image_corners);
}

std::vector<std::string> operator+(std::vector<std::string> a, const std::vector<std::string>& b)
{
    a.insert(a.end(), b.begin(), b.end());
    return a;
}

std::string joined(const std::vector<std::string>& args)
{
    std::string s;
    for (const std::string& a : args)
        s += a + " ";
    return s;
}

// A failure as README.md ("The command line") says: the exit code, one line on stderr that begins `error:`,
// nothing on stdout.
void expectFailure(const std::vector<std::string>& args, int exit_code, const std::string& must_mention = "")
{
    const CliRun r = runCli(args);
    const std::string what = "sportpose " + joined(args) + "\nstderr: " + r.err;
    EXPECT_EQ(r.exit_code, exit_code) << what;
    EXPECT_EQ(r.out, "") << what;
    EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << what;
    ASSERT_FALSE(r.err.empty()) << what;
    EXPECT_EQ(r.err.back(), '\n') << what;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "more than one line: " << what;
    if (!must_mention.empty())
    {
        EXPECT_NE(r.err.find(must_mention), std::string::npos) << "does not name " << must_mention << ": " << what;
    }
}

nlohmann::json runJson(const std::vector<std::string>& args)
{
    const CliRun r = runCli(args + std::vector<std::string>{"--json"});
    EXPECT_EQ(r.exit_code, 0) << joined(args) << "\nstderr: " << r.err;
    EXPECT_EQ(r.err, "");
    nlohmann::json j;
    try
    {
        j = nlohmann::json::parse(r.out);  // one object and nothing else: parse() refuses trailing text
    }
    catch (const nlohmann::json::exception& e)
    {
        ADD_FAILURE() << "stdout is not one JSON object: " << e.what() << "\n" << r.out;
    }
    return j;
}

Vec3d vec3(const nlohmann::json& j)
{
    EXPECT_TRUE(j.is_array());
    EXPECT_EQ(j.size(), 3u);
    return Vec3d(j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>());
}

SyntheticView courtView(int floor_y_sign = 1)
{
    const Vec3d centre(20, floor_y_sign * 10, 0);
    return makeView(lookAtCamera(2100, Point2d(959.5, 539.5), centre + Vec3d(3, -floor_y_sign * 55.0, 18), centre,
                                 0.01),
                    Size(1920, 1080), Size2d(40, 20), floor_y_sign);
}

}  // namespace

TEST(Sportpose_CliCalibrate, jsonHasExactlyTheContractFields)
{
    const SyntheticView v = courtView();
    const nlohmann::json j = runJson(calibrateArgs(v));
    ASSERT_TRUE(j.is_object());
    std::set<std::string> keys;
    for (auto it = j.begin(); it != j.end(); ++it)
        keys.insert(it.key());
    EXPECT_EQ(keys, (std::set<std::string>{"fx", "fy", "cx", "cy", "rvec", "tvec", "R", "camera_position",
                                           "world_corners", "rms_px", "focal_std_px"}));
    for (const char* k : {"fx", "fy", "cx", "cy", "rms_px", "focal_std_px"})
        EXPECT_TRUE(j.at(k).is_number()) << k;
    ASSERT_TRUE(j.at("R").is_array());
    ASSERT_EQ(j.at("R").size(), 3u);
    ASSERT_TRUE(j.at("world_corners").is_array());
    ASSERT_EQ(j.at("world_corners").size(), 4u);

    // The same numbers as the library's, and consistent with one another.
    FloorCalibrator::Params p;
    p.image_size = v.image_size;
    const FloorCalibration lib = FloorCalibrator::create(p)->calibrate(v.image_corners, v.rect_size);
    EXPECT_NEAR(j["fx"].get<double>(), lib.camera.fx, 1e-9 * lib.camera.fx);
    EXPECT_EQ(j["fx"].get<double>(), j["fy"].get<double>());
    EXPECT_EQ(j["cx"].get<double>(), 959.5);
    EXPECT_EQ(j["cy"].get<double>(), 539.5);
    EXPECT_NEAR(j["focal_std_px"].get<double>(), lib.focal_std_px, 1e-6 * lib.focal_std_px);
    EXPECT_NEAR(j["rms_px"].get<double>(), lib.rms_px, 1e-9);
    PinholeCamera cam;
    cam.fx = cam.fy = j["fx"].get<double>();
    cam.cx = j["cx"].get<double>();
    cam.cy = j["cy"].get<double>();
    cam.rvec = vec3(j["rvec"]);
    cam.tvec = vec3(j["tvec"]);
    const Matx33d R = cam.R();
    for (int r = 0; r < 3; ++r)
    {
        const Vec3d row = vec3(j["R"][r]);
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(row[c], R(r, c), 1e-12) << "R(" << r << ", " << c << ")";
    }
    EXPECT_LT(norm(vec3(j["camera_position"]) - cam.position()), 1e-9);
    // The truth, end to end through the text interface.
    EXPECT_NEAR(cam.fx, v.camera.fx, 1e-9 * v.camera.fx);
    EXPECT_LT(norm(cam.position() - v.camera.position()), 1e-6);
    EXPECT_LT(j["rms_px"].get<double>(), 1e-6);
    const Vec3d expected[4] = {Vec3d(0, 0, 0), Vec3d(40, 0, 0), Vec3d(40, 20, 0), Vec3d(0, 20, 0)};
    for (int i = 0; i < 4; ++i)
    {
        EXPECT_EQ(vec3(j["world_corners"][i]), expected[i]) << "corner " << i + 1;
        EXPECT_LT(norm(cam.project(expected[i]) - v.image_corners[i]), 1e-6) << "corner " << i + 1;
    }
}

TEST(Sportpose_CliCalibrate, clockwiseCornersPutC4OnNegativeY)
{
    const SyntheticView v = courtView(-1);
    const nlohmann::json j = runJson(calibrateArgs(v));
    ASSERT_TRUE(j.contains("world_corners"));
    EXPECT_EQ(vec3(j["world_corners"][1]), Vec3d(40, 0, 0));
    EXPECT_EQ(vec3(j["world_corners"][2]), Vec3d(40, -20, 0));
    EXPECT_EQ(vec3(j["world_corners"][3]), Vec3d(0, -20, 0));
    EXPECT_GT(vec3(j["camera_position"])[2], 0);
    EXPECT_LT(norm(vec3(j["camera_position"]) - v.camera.position()), 1e-6);
}

TEST(Sportpose_CliCalibrate, fixedFocalGivesNullFocalStd)
{
    const SyntheticView v = courtView();
    const nlohmann::json j = runJson(calibrateArgs(v) + std::vector<std::string>{"--focal", "2100"});
    ASSERT_TRUE(j.contains("focal_std_px"));
    EXPECT_TRUE(j["focal_std_px"].is_null());
    EXPECT_EQ(j["fx"].get<double>(), 2100.0);
    EXPECT_EQ(j["fy"].get<double>(), 2100.0);
    EXPECT_LT(norm(vec3(j["camera_position"]) - v.camera.position()), 1e-6);
}

TEST(Sportpose_CliCalibrate, principalPointOption)
{
    const Point2d pp(1010, 512);
    const Vec3d centre(20, 10, 0);
    const SyntheticView v = makeView(lookAtCamera(2400, pp, centre + Vec3d(-6, -70, 16), centre, -0.02),
                                     Size(1920, 1080), Size2d(40, 20), 1);
    const nlohmann::json j = runJson(calibrateArgs(v) + std::vector<std::string>{"--principal-point", "1010", "512"});
    ASSERT_TRUE(j.contains("cx"));
    EXPECT_EQ(j["cx"].get<double>(), 1010.0);
    EXPECT_EQ(j["cy"].get<double>(), 512.0);
    EXPECT_NEAR(j["fx"].get<double>(), 2400.0, 1e-6);
    // Options in any order.
    std::vector<std::string> args = {"calibrate", "--json", "--principal-point", "1010", "512"};
    const std::vector<std::string> rest = calibrateArgs(v);
    args.insert(args.end(), rest.begin() + 1, rest.end());
    const CliRun r = runCli(args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(nlohmann::json::parse(r.out)["fx"], j["fx"]);
    // Without the option the principal point is the centre of the given image size.
    std::vector<std::string> small = calibrateArgs(v);
    small[2] = "1280";
    small[3] = "720";
    const nlohmann::json centred = runJson(small);
    ASSERT_TRUE(centred.contains("cx"));
    EXPECT_EQ(centred["cx"].get<double>(), 639.5);
    EXPECT_EQ(centred["cy"].get<double>(), 359.5);
}

TEST(Sportpose_CliCalibrate, frontoParallelViewNeedsTheFocal)
{
    const Vec3d centre(20, 10, 0);
    const SyntheticView v = makeView(lookAtCamera(1000, Point2d(959.5, 539.5), centre + Vec3d(0, 0, 30), centre, 0.2),
                                     Size(1920, 1080), Size2d(40, 20), 1);
    expectFailure(calibrateArgs(v), 3, "focal");
    expectFailure(calibrateArgs(v) + std::vector<std::string>{"--json"}, 3, "focal");
    const nlohmann::json j = runJson(calibrateArgs(v) + std::vector<std::string>{"--focal", "1000"});
    ASSERT_TRUE(j.contains("camera_position"));
    EXPECT_LT(norm(vec3(j["camera_position"]) - Vec3d(20, 10, 30)), 1e-6);
    EXPECT_TRUE(j["focal_std_px"].is_null());
}

TEST(Sportpose_CliCalibrate, humanReadableOutputAndHelp)
{
    const SyntheticView v = courtView();
    const CliRun r = runCli(calibrateArgs(v));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.err, "");
    EXPECT_NE(r.out.find("2100.00 px"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("counter-clockwise"), std::string::npos) << r.out;
    for (const std::vector<std::string>& help : {std::vector<std::string>{"calibrate", "--help"},
                                                 std::vector<std::string>{"--help"}})
    {
        const CliRun h = runCli(help);
        EXPECT_EQ(h.exit_code, 0) << joined(help);
        EXPECT_NE(h.out.find("usage"), std::string::npos) << h.out;
        EXPECT_EQ(h.err, "");
    }
    EXPECT_NE(runCli({"calibrate", "--help"}).out.find("--corners"), std::string::npos);
}

TEST(Sportpose_CliCalibrate, badUsageExits2)
{
    const std::vector<std::string> image = {"--image-size", "1920", "1080"}, rect = {"--rect-size", "40", "20"},
                                   corners = {"--corners", "312", "880", "1610", "870", "1350", "420", "560", "425"};
    const std::vector<std::string> calibrate = {"calibrate"};
    const std::vector<std::string> good = calibrate + image + rect + corners;
    ASSERT_EQ(runCli(good).exit_code, 0);
    auto with = [&](const std::vector<std::string>& args) { return good + args; };
    struct Case
    {
        std::vector<std::string> args;
        std::string mentions;
    };
    const std::vector<Case> cases = {
        {{"calibrat"}, "calibrat"},                                        // unknown command
        {with({"--fcoal", "2000"}), "--fcoal"},                            // unknown option
        {with({"2000"}), "2000"},                                          // stray word
        {calibrate + rect + corners, "--image-size"},                      // missing options
        {calibrate + image + corners, "--rect-size"},
        {calibrate + image + rect, "--corners"},
        {calibrate + image + rect + std::vector<std::string>{"--corners", "312", "880", "1610", "870", "1350",
                                                            "420", "560"}, "--corners"},  // 7 numbers at the end
        {calibrate + image + std::vector<std::string>{"--corners", "312", "880", "1610", "870", "1350", "420",
                                                      "560", "--json"} + rect, "--corners"},  // 7, then an option
        {calibrate + image + corners + std::vector<std::string>{"--rect-size", "40"}, "--rect-size"},
        {calibrate + std::vector<std::string>{"--image-size", "abc", "1080"} + rect + corners, "abc"},
        {calibrate + image + std::vector<std::string>{"--rect-size", "40", "nan"} + corners, "--rect-size"},
        {calibrate + image + std::vector<std::string>{"--rect-size", "inf", "20"} + corners, "--rect-size"},
        {calibrate + image + rect + std::vector<std::string>{"--corners", "312", "880", "1610", "870", "1350",
                                                            "420x", "560", "425"}, "420x"},
        {calibrate + image + rect + std::vector<std::string>{"--corners", "312", "880", "1610", "NaN", "1350",
                                                            "420", "560", "425"}, "--corners"},
        {calibrate + image + rect + std::vector<std::string>{"--corners", "312", "880", "1610", "870", "1350",
                                                            "420", "-inf", "425"}, "--corners"},
        {calibrate + image + rect + std::vector<std::string>{"--corners", "312", "880", "1610", "870", "1350",
                                                            "420", "560", ""}, "--corners"},  // empty word
        {calibrate + image + std::vector<std::string>{"--rect-size", "0", "20"} + corners, "--rect-size"},
        {calibrate + image + std::vector<std::string>{"--rect-size", "40", "-20"} + corners, "--rect-size"},
        {calibrate + std::vector<std::string>{"--image-size", "0", "1080"} + rect + corners, "--image-size"},
        {calibrate + std::vector<std::string>{"--image-size", "1920.5", "1080"} + rect + corners, "--image-size"},
        {calibrate + std::vector<std::string>{"--image-size", "1920", "-1080"} + rect + corners, "--image-size"},
        {with({"--focal", "0"}), "--focal"},
        {with({"--focal", "-2100"}), "--focal"},
        {with({"--focal", "abc"}), "--focal"},
        {with({"--focal", "nan"}), "--focal"},
        {with({"--focal"}), "--focal"},
        {with({"--focal", "--json"}), "--focal"},
        {with({"--principal-point", "960"}), "--principal-point"},
        {with({"--principal-point", "960", "nan"}), "--principal-point"},
        // A bow tie: the corners are not in order around the rectangle.
        {calibrate + image + rect + std::vector<std::string>{"--corners", "312", "880", "1350", "420", "1610",
                                                            "870", "560", "425"}, "order"},
    };
    for (const Case& c : cases)
        expectFailure(c.args, 2, c.mentions);
    // No command at all: one error line too, nothing on stdout.
    const CliRun none = runCli({});
    EXPECT_EQ(none.exit_code, 2);
    EXPECT_EQ(none.out, "");
    EXPECT_EQ(none.err, "error: no command given (see sportpose --help)\n");
    // With --json the failure is the same: no JSON on stdout.
    expectFailure(with({"--json", "--focal", "abc"}), 2, "--focal");
}

TEST(Sportpose_CliCalibrate, unsolvableGeometryExits3)
{
    const std::vector<std::string> head = {"calibrate", "--image-size", "1920", "1080", "--rect-size", "40", "20",
                                           "--corners"};
    const std::vector<std::vector<std::string>> corners = {
        {"312", "880", "1610", "870", "1610", "870", "560", "425"},  // c2 = c3
        {"100", "100", "200", "200", "300", "300", "560", "425"},   // c1 c2 c3 collinear
        {"100", "100", "200", "100", "300", "100", "400", "100"},   // all on one line
        {"500", "500", "500", "500", "500", "500", "500", "500"},   // one point
    };
    for (const auto& c : corners)
    {
        expectFailure(head + c, 3);
        expectFailure(head + c + std::vector<std::string>{"--json"}, 3);
        // A fixed focal does not make a degenerate rectangle solvable.
        expectFailure(head + c + std::vector<std::string>{"--focal", "2000"}, 3);
    }
}


namespace {

// A features file in a temporary folder; removed with the test's folder by the caller.
std::string writeFeatures(const std::string& name, const nlohmann::json& j)
{
    const std::string path = ::testing::TempDir() + "/" + name;
    std::ofstream(path) << j.dump();
    return path;
}

nlohmann::json jp(const Point2d& p)
{
    return {p.x, p.y};
}

// The court of courtView() seen as a user marks it: its four sides as lines (three points each, none a corner)
// and one corner as a point.
nlohmann::json courtFeatures(const SyntheticView& v)
{
    nlohmann::json lines = nlohmann::json::array();
    for (int s = 0; s < 4; ++s)
    {
        const Point2d a = v.floor_corners[s], b = v.floor_corners[(s + 1) % 4];
        nlohmann::json image = nlohmann::json::array();
        for (double t : {0.2, 0.5, 0.7})
            image.push_back(jp(v.project({a + (b - a) * t})[0]));
        lines.push_back({{"floor", {jp(a), jp(b)}}, {"image", image}});
    }
    return {{"points", {{{"floor", jp(v.floor_corners[0])}, {"image", jp(v.image_corners[0])}}}}, {"lines", lines}};
}

}  // namespace

TEST(Sportpose_CliCalibrate, featuresGiveTheCameraWithFloorYSignAndNoCorners)
{
    const SyntheticView v = courtView();
    const std::string file = writeFeatures("court_features.json", courtFeatures(v));
    const nlohmann::json j = runJson({"calibrate", "--image-size", "1920", "1080", "--features", file});
    std::set<std::string> keys;
    for (auto it = j.begin(); it != j.end(); ++it)
        keys.insert(it.key());
    EXPECT_EQ(keys, (std::set<std::string>{"fx", "fy", "cx", "cy", "rvec", "tvec", "R", "camera_position", "rms_px",
                                           "focal_std_px", "floor_y_sign"}));
    EXPECT_NEAR(j["fx"].get<double>(), v.camera.fx, 1e-4 * v.camera.fx);
    EXPECT_LT(norm(vec3(j["camera_position"]) - v.camera.position()), 1e-3);
    EXPECT_EQ(j["floor_y_sign"].get<int>(), 1);
    std::remove(file.c_str());
}

TEST(Sportpose_CliCalibrate, badFeaturesAreExit2AndAnUnobservableFocalExit3)
{
    const SyntheticView v = courtView();
    const std::vector<std::string> base = {"calibrate", "--image-size", "1920", "1080", "--features"};
    nlohmann::json one_point = courtFeatures(v);
    one_point["lines"][1]["image"] = {one_point["lines"][1]["image"][0]};
    expectFailure(base + std::vector<std::string>{writeFeatures("one_point.json", one_point)}, 2, "lines[1]");
    nlohmann::json too_few = courtFeatures(v);
    too_few["lines"].erase(0);
    too_few["lines"].erase(0);
    expectFailure(base + std::vector<std::string>{writeFeatures("too_few.json", too_few)}, 2, "too few");
    const std::string nan = ::testing::TempDir() + "/nan.json";
    std::ofstream(nan) << "{\"points\": [{\"floor\": [0, 0], \"image\": [NaN, 3]}]}";
    expectFailure(base + std::vector<std::string>{nan}, 2, "nan.json");
    expectFailure(base + std::vector<std::string>{::testing::TempDir() + "/no_such_file.json"}, 2, "no_such_file");
    expectFailure({"calibrate", "--image-size", "1920", "1080", "--features", nan, "--rect-size", "1", "1"}, 2);

    // Straight down on the court: the floor parallel to the image, the focal not observable.
    const SyntheticView top =
        makeView(lookAtCamera(2100, Point2d(959.5, 539.5), Vec3d(20, 10, 30), Vec3d(20, 10, 0)), Size(1920, 1080),
                 Size2d(40, 20), 1);
    expectFailure(base + std::vector<std::string>{writeFeatures("top.json", courtFeatures(top))}, 3, "focal");
}

#endif  // SPORTPOSE_HAVE_CLI
