// This file is part of sportpose. Tests of the pinhole camera value type.
#include <gtest/gtest.h>
#include <opencv2/sportpose.hpp>

using namespace cv;
using namespace cv::sportpose;

namespace {

PinholeCamera someCamera()
{
    PinholeCamera c;
    c.fx = c.fy = 2100;
    c.cx = 960;
    c.cy = 540;
    c.rvec = Vec3d(1.9, 0.1, -0.2);
    c.tvec = Vec3d(-3.0, 1.2, 25.0);
    return c;
}

}  // namespace

TEST(Sportpose_PinholeCamera, projectsAlongItsOwnRays)
{
    const PinholeCamera c = someCamera();
    const Point2d uv(1234.5, 321.25);
    const Vec3d X = c.position() + 30.0 * c.rayDirection(uv);
    const Point2d back = c.project(X);
    EXPECT_NEAR(back.x, uv.x, 1e-9);
    EXPECT_NEAR(back.y, uv.y, 1e-9);
    EXPECT_NEAR(norm(c.toCamera(c.position())), 0.0, 1e-12);
}

TEST(Sportpose_PinholeCamera, fileStorageRoundTrip)
{
    const PinholeCamera c = someCamera();
    FileStorage out("camera.yml", FileStorage::WRITE | FileStorage::MEMORY);
    write(out, "camera", c);
    const std::string text = out.releaseAndGetString();
    FileStorage in(text, FileStorage::READ | FileStorage::MEMORY);
    PinholeCamera r;
    read(in["camera"], r);
    EXPECT_EQ(r.fx, c.fx);
    EXPECT_EQ(r.cy, c.cy);
    EXPECT_EQ(r.rvec, c.rvec);
    EXPECT_EQ(r.tvec, c.tvec);
}

TEST(Sportpose_PinholeCamera, readRejectsMissingAndNonPositiveFields)
{
    FileStorage in("{\"camera\": {\"fx\": 1, \"fy\": 1, \"cx\": 0, \"cy\": 0, \"rvec\": [0, 0]}}",
                   FileStorage::READ | FileStorage::MEMORY | FileStorage::FORMAT_JSON);
    PinholeCamera r;
    EXPECT_THROW(read(in["camera"], r), cv::Exception);
    FileStorage in2("{\"camera\": {\"fx\": -1, \"fy\": 1, \"cx\": 0, \"cy\": 0, \"rvec\": [0, 0, 0], "
                    "\"tvec\": [0, 0, 1]}}",
                    FileStorage::READ | FileStorage::MEMORY | FileStorage::FORMAT_JSON);
    EXPECT_THROW(read(in2["camera"], r), cv::Exception);
}
