// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "precomp.hpp"

#include "floor_motion_camera.hpp"

namespace cv {
namespace sportpose {

Matx33d imageHWorldFloor(const PinholeCamera& camera)
{
    const Matx33d R = camera.R();
    const Matx33d Rt(R(0, 0), R(0, 1), camera.tvec[0], R(1, 0), R(1, 1), camera.tvec[1], R(2, 0), R(2, 1),
                     camera.tvec[2]);
    return camera.K() * Rt;
}

namespace {

/* Parameters: the Rodrigues vector, the log of fx, and for a free camera the centre. The focal in log scale makes
a zoom's step the same size at every focal; numerical derivatives keep the callback short (at most 7 parameters
over a few dozen points). */
class FloorPointsCameraCallback CV_FINAL : public LMSolver::Callback
{
public:
    FloorPointsCameraCallback(const std::vector<Vec3d>& world, const std::vector<Point2d>& image,
                             const PinholeCamera& start, bool free_centre)
        : world_(world), image_(image), start_(start), free_centre_(free_centre)
    {
    }

    int paramCount() const { return free_centre_ ? 7 : 4; }

    PinholeCamera camera(const double* p) const
    {
        PinholeCamera c = start_;
        const Vec3d rvec(p[0], p[1], p[2]);
        const Vec3d centre = free_centre_ ? Vec3d(p[4], p[5], p[6]) : start_.position();
        c.fx = std::exp(p[3]);
        c.fy = c.fx * (start_.fy / start_.fx);
        c.rvec = rvec;
        Matx33d R;
        Rodrigues(rvec, R);
        c.tvec = -(R * centre);
        return c;
    }

    void start(double* p) const
    {
        for (int k = 0; k < 3; ++k)
            p[k] = start_.rvec[k];
        p[3] = std::log(start_.fx);
        if (free_centre_)
        {
            const Vec3d C = start_.position();
            for (int k = 0; k < 3; ++k)
                p[4 + k] = C[k];
        }
    }

    void residuals(const double* p, double* r) const
    {
        const PinholeCamera c = camera(p);
        for (size_t i = 0; i < world_.size(); ++i)
        {
            const Vec3d x = c.toCamera(world_[i]);
            // Behind the camera a projection is meaningless: a large residual turns the step back.
            const double z = x[2] > 1e-9 ? x[2] : 1e-9;
            r[2 * i] = c.fx * x[0] / z + c.cx - image_[i].x;
            r[2 * i + 1] = c.fy * x[1] / z + c.cy - image_[i].y;
        }
    }

    bool compute(InputArray param_in, OutputArray err_out, OutputArray J_out) const CV_OVERRIDE
    {
        const Mat param = param_in.getMat();
        const int n = paramCount(), m = 2 * (int)world_.size();
        Mat p = param.clone().reshape(1, n);
        err_out.create(m, 1, CV_64F);
        residuals(p.ptr<double>(), err_out.getMat().ptr<double>());
        if (J_out.needed())
        {
            J_out.create(m, n, CV_64F);
            Mat J = J_out.getMat();
            std::vector<double> plus(m), minus(m);
            for (int k = 0; k < n; ++k)
            {
                const double h = k >= 4 ? 1e-5 * std::max(1.0, std::abs(p.at<double>(k))) : 1e-7;
                const double keep = p.at<double>(k);
                p.at<double>(k) = keep + h;
                residuals(p.ptr<double>(), plus.data());
                p.at<double>(k) = keep - h;
                residuals(p.ptr<double>(), minus.data());
                p.at<double>(k) = keep;
                for (int i = 0; i < m; ++i)
                    J.at<double>(i, k) = (plus[i] - minus[i]) / (2 * h);
            }
        }
        return true;
    }

private:
    std::vector<Vec3d> world_;
    std::vector<Point2d> image_;
    PinholeCamera start_;
    bool free_centre_;
};

}  // namespace

PinholeCamera fitCameraToFloorPoints(const std::vector<Vec3d>& world, const std::vector<Point2d>& image,
                                     const PinholeCamera& start, int model, double* rms_px)
{
    CV_Assert(world.size() == image.size());
    if (model == CAMERA_MODEL_STATIC)
    {
        if (rms_px)
            *rms_px = 0;
        return start;
    }
    const bool free_centre = model != CAMERA_MODEL_PTZ;
    const Ptr<FloorPointsCameraCallback> cb = makePtr<FloorPointsCameraCallback>(world, image, start, free_centre);
    if ((int)image.size() * 2 < cb->paramCount() + 2)
        CV_Error(ERROR_UNSOLVABLE_GEOMETRY, "floor tracking: too few floor points in view");
    Mat p(cb->paramCount(), 1, CV_64F);
    cb->start(p.ptr<double>());
    LMSolver::create(cb, 30, 1e-10)->run(p);
    if (rms_px)
    {
        std::vector<double> r(2 * image.size());
        cb->residuals(p.ptr<double>(), r.data());
        double sum = 0;
        for (double v : r)
            sum += v * v;
        *rms_px = std::sqrt(sum / image.size());
    }
    return cb->camera(p.ptr<double>());
}

}  // namespace sportpose
}  // namespace cv
