// This file is part of sportpose. The calibration demo: a real image of a planar rectangle of known size (an
// OpenCV chessboard view), calibrated by FloorCalibrator from its four corners as a user would mark them, then
// drawn over: the rectangle, a grid, the horizon side and the paper's height-check poles.
//
//   sportpose_demo_calibration IMAGE INTRINSICS.yml OUTPUT.png [--json]
//
// The board's distortion is known (INTRINSICS.yml): the four corners are undistorted before calibration, and
// the overlay is re-distorted so that it lands on the original pixels.
#include <cstdio>
#include <iostream>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/sportpose.hpp>

using namespace cv;
using namespace cv::sportpose;

namespace {

const Size kInnerCorners(9, 6);
const double kSquare = 0.025;  // metres, as in the reference calibration

int fail(const std::string& message, int code = 2)
{
    std::cerr << "error: " << message << "\n";
    return code;
}

// World points -> pixels of the original (distorted) image.
std::vector<Point2f> toImage(const std::vector<Point3f>& world, const PinholeCamera& camera, const Mat& dist)
{
    std::vector<Point2f> out;
    projectPoints(world, camera.rvec, camera.tvec, Mat(camera.K()), dist, out);
    return out;
}

void line3d(Mat& img, const Vec3d& a, const Vec3d& b, const PinholeCamera& camera, const Mat& dist,
            const Scalar& colour, int thickness)
{
    // Sampled so that the distorted image of a straight line is drawn as the curve it is.
    std::vector<Point3f> samples;
    for (int i = 0; i <= 20; ++i)
        samples.push_back(Point3f(Vec3f(a + (b - a) * (i / 20.0))));
    std::vector<Point2f> px = toImage(samples, camera, dist);
    std::vector<Point> poly;
    for (const Point2f& p : px)
        poly.push_back(Point(cvRound(p.x * 16), cvRound(p.y * 16)));
    polylines(img, poly, false, colour, thickness, LINE_AA, 4);
}

}  // namespace

int main(int argc, char** argv)
{
    redirectError([](int, const char*, const char*, const char*, int, void*) { return 0; });
    if (argc < 4)
        return fail("usage: sportpose_demo_calibration IMAGE INTRINSICS.yml OUTPUT.png [--json]");
    const bool json = argc > 4 && std::string(argv[4]) == "--json";
    try
    {
        Mat img = imread(argv[1]);
        if (img.empty())
            return fail(std::string(argv[1]) + ": cannot read the image");
        FileStorage fs(argv[2], FileStorage::READ);
        Mat K_ref, dist;
        if (fs.isOpened())
        {
            fs["camera_matrix"] >> K_ref;
            fs["distortion_coefficients"] >> dist;
        }
        if (K_ref.empty() || dist.empty())
            return fail(std::string(argv[2]) + ": no camera_matrix / distortion_coefficients");
        Mat gray;
        cvtColor(img, gray, COLOR_BGR2GRAY);
        std::vector<Point2f> corners;
        if (!findChessboardCorners(gray, kInnerCorners, corners))
            return fail(std::string(argv[1]) + ": no 9x6 chessboard found", 3);
        cornerSubPix(gray, corners, Size(11, 11), Size(-1, -1),
                     TermCriteria(TermCriteria::EPS + TermCriteria::COUNT, 30, 0.01));

        // The four outer inner-corners, in order around the 8 x 5 square rectangle.
        const int w = kInnerCorners.width, h = kInnerCorners.height;
        const std::vector<Point2f> marked = {corners[0], corners[w - 1], corners[w * h - 1], corners[w * (h - 1)]};
        std::vector<Point2f> undistorted;
        undistortPoints(marked, undistorted, K_ref, dist, noArray(), K_ref);

        FloorCalibrator::Params params;
        params.image_size = img.size();
        params.use_principal_point = true;
        params.principal_point = Point2d(K_ref.at<double>(0, 2), K_ref.at<double>(1, 2));
        const Size2d rect((w - 1) * kSquare, (h - 1) * kSquare);
        const FloorCalibration calib = FloorCalibrator::create(params)->calibrate(undistorted, rect);
        const PinholeCamera& cam = calib.camera;

        // Overlay: 1-square grid, rectangle, poles of 2 squares at the corners (the paper's height check).
        Mat out = img.clone();
        for (int i = 0; i < w; ++i)
            line3d(out, calib.floorToWorld(Point2d(i * kSquare, 0)), calib.floorToWorld(Point2d(i * kSquare, rect.height)),
                   cam, dist, Scalar(255, 200, 0), 1);
        for (int j = 0; j < h; ++j)
            line3d(out, calib.floorToWorld(Point2d(0, j * kSquare)), calib.floorToWorld(Point2d(rect.width, j * kSquare)),
                   cam, dist, Scalar(255, 200, 0), 1);
        const std::vector<Point2d> floor = rectangleFloorPoints(rect);
        for (int i = 0; i < 4; ++i)
        {
            const Vec3d a = calib.floorToWorld(floor[i]), b = calib.floorToWorld(floor[(i + 1) % 4]);
            line3d(out, a, b, cam, dist, Scalar(0, 255, 255), 2);
            line3d(out, a, a + Vec3d(0, 0, 2 * kSquare), cam, dist, Scalar(0, 0, 255), 2);
            circle(out, marked[i], 5, Scalar(0, 255, 0), 1, LINE_AA);
        }
        putText(out, format("f = %.1f px (+-%.1f), reference 535.9", cam.fx, calib.focal_std_px), Point(10, 24),
                FONT_HERSHEY_SIMPLEX, 0.6, Scalar(0, 255, 255), 1, LINE_AA);
        const std::string target = argv[3];
        const std::string tmp = target + ".tmp.png";
        if (!imwrite(tmp, out) || std::rename(tmp.c_str(), target.c_str()) != 0)
        {
            std::remove(tmp.c_str());
            return fail(target + ": cannot write the picture");
        }
        const Vec3d c = cam.position();
        const double ref = K_ref.at<double>(0, 0);
        if (json)
            std::printf("{\"fx\": %.4f, \"focal_std_px\": %.4f, \"reference_fx\": %.4f, \"focal_error_pct\": %.4f, "
                        "\"rms_px\": %.4f, \"camera_position\": [%.5f, %.5f, %.5f], \"picture\": \"%s\"}\n",
                        cam.fx, calib.focal_std_px, ref, 100 * (cam.fx / ref - 1), calib.rms_px, c[0], c[1], c[2],
                        target.c_str());
        else
            std::printf("focal      %.1f px +- %.1f px (reference calibration: %.1f px, error %+.2f %%)\n"
                        "camera at  (%.3f, %.3f, %.3f) m from corner c1, board plane Z = 0\n"
                        "rms        %.3f px over the 4 corners\npicture    %s\n",
                        cam.fx, calib.focal_std_px, ref, 100 * (cam.fx / ref - 1), c[0], c[1], c[2], calib.rms_px,
                        target.c_str());
        return 0;
    }
    catch (const cv::Exception& e)
    {
        return fail(e.err, isUnsolvableGeometry(e) ? 3 : 2);
    }
}
