// Uses the installed module the way an outside project would, and checks one calibration.
#include <cmath>
#include <iostream>
#include <opencv2/sportpose.hpp>

int main()
{
    using namespace cv::sportpose;
    FloorCalibrator::Params params;
    params.image_size = cv::Size(1920, 1080);
    const std::vector<cv::Point2d> corners = {{312, 880}, {1610, 870}, {1350, 420}, {560, 425}};
    const FloorCalibration c = FloorCalibrator::create(params)->calibrate(corners, cv::Size2d(40, 20));
    std::cout << "fx " << c.camera.fx << " rms " << c.rms_px << "\n";
    return (std::isfinite(c.camera.fx) && c.camera.fx > 0 && c.camera.position()[2] > 0) ? 0 : 1;
}
