// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "precomp.hpp"

#include "opencv2/sportpose/trunk_fitter.hpp"

namespace cv {
namespace sportpose {

std::vector<int> trunkFeatures()
{
    return {FEATURE_PELVIS, FEATURE_HEAD, FEATURE_L_HIP, FEATURE_R_HIP, FEATURE_L_SHOULDER, FEATURE_R_SHOULDER};
}

namespace {

struct Candidate
{
    Vec3d rvec, tvec;  // camera_T_pelvis
    double rms = 0;
};

double rmsOf(const std::vector<Point3d>& object, const std::vector<Point2d>& image, const Matx33d& K,
             const Vec3d& rvec, const Vec3d& tvec)
{
    std::vector<Point2d> projected;
    projectPoints(object, rvec, tvec, K, noArray(), projected);
    double sq = 0;
    for (size_t i = 0; i < image.size(); ++i)
    {
        const Point2d d = projected[i] - image[i];
        sq += d.dot(d);
    }
    return std::sqrt(sq / image.size());
}

// True when the model points span more than a line: otherwise the rotation about that line is unobserved.
bool spansAPlane(const std::vector<Point3d>& points)
{
    double extent = 0;
    for (size_t i = 0; i < points.size(); ++i)
        for (size_t j = i + 1; j < points.size(); ++j)
            extent = std::max(extent, norm(points[i] - points[j]));
    for (size_t i = 0; i < points.size(); ++i)
        for (size_t j = i + 1; j < points.size(); ++j)
            for (size_t k = j + 1; k < points.size(); ++k)
                if (norm((points[j] - points[i]).cross(points[k] - points[i])) > 1e-3 * extent * extent)
                    return true;
    return false;
}

class TrunkEPnPFitterImpl CV_FINAL : public TrunkEPnPFitter
{
public:
    explicit TrunkEPnPFitterImpl(const Params& p) { setParams(p); }
    Params getParams() const CV_OVERRIDE { return params_; }
    void setParams(const Params& p) CV_OVERRIDE
    {
        CV_CheckGE(p.ambiguity_px, 0.0, "TrunkEPnPFitter: ambiguity_px must be non-negative");
        params_ = p;
    }

    TrunkFit fit(const PinholeCamera& camera, InputArray keypoints_in, InputArray marked_in,
                 const BodyDimensions& body) const CV_OVERRIDE
    {
        return fitCandidates(camera, keypoints_in, marked_in, body).front();
    }

    std::vector<TrunkFit> fitCandidates(const PinholeCamera& camera, InputArray keypoints_in, InputArray marked_in,
                                        const BodyDimensions& body) const CV_OVERRIDE
    {
        std::vector<Point3d> object;
        std::vector<Point2d> image;
        trunkCorrespondences(keypoints_in, marked_in, body, object, image);
        const Matx33d K = camera.K();
        std::vector<Candidate> candidates = propose(object, image, K);
        const Matx33d world_R_camera = camera.R().t();
        const Vec3d camera_t_world = camera.tvec;
        // In front of the camera is required. Among the candidates that explain the marks about equally well,
        // those that keep the trunk above the floor come first (with an unknown body size a telephoto view can
        // put every candidate too deep, so this is a preference, not a rule), then the most upright.
        std::vector<Candidate> valid;
        std::vector<bool> above_floor;
        for (const Candidate& c : candidates)
        {
            Matx33d camera_R_pelvis;
            Rodrigues(c.rvec, camera_R_pelvis);
            bool in_front = true, above = true;
            for (const Point3d& X : object)
            {
                const Vec3d in_camera = camera_R_pelvis * Vec3d(X) + c.tvec;
                const Vec3d in_world = world_R_camera * (in_camera - camera_t_world);
                in_front = in_front && in_camera[2] > 0;
                above = above && in_world[2] >= 0;
            }
            if (in_front)
            {
                valid.push_back(c);
                above_floor.push_back(above || !params_.use_floor);
            }
        }
        if (valid.empty())
            CV_Error(ERROR_UNSOLVABLE_GEOMETRY, "no trunk pose puts the marked trunk points in front of the camera");
        const double best_rms =
            std::min_element(valid.begin(), valid.end(), [](const Candidate& a, const Candidate& b) {
                return a.rms < b.rms;
            })->rms;
        const double tolerance = std::max(params_.ambiguity_px, best_rms);
        std::vector<TrunkFit> out;
        std::vector<double> score;
        for (int i = 0; i < (int)valid.size(); ++i)
        {
            const Candidate& c = valid[i];
            if (c.rms > best_rms + tolerance)
                continue;
            TrunkFit f;
            Matx33d camera_R_pelvis;
            Rodrigues(c.rvec, camera_R_pelvis);
            f.world_R_pelvis = world_R_camera * camera_R_pelvis;
            f.world_t_pelvis = world_R_camera * (c.tvec - camera_t_world);
            f.rms_px = c.rms;
            f.points = (int)object.size();
            f.candidates = (int)valid.size();
            f.ambiguity_px = std::numeric_limits<double>::infinity();
            for (int j = 0; j < (int)valid.size(); ++j)
                if (j != i)
                    f.ambiguity_px = std::min(f.ambiguity_px, valid[j].rms - c.rms);
            // The cosine between the trunk's Z and the world's, in [-1, 1]; above the floor outranks it.
            out.push_back(f);
            score.push_back(f.world_R_pelvis(2, 2) + (above_floor[i] ? 10.0 : 0.0));
        }
        std::vector<int> order(out.size());
        for (int i = 0; i < (int)order.size(); ++i)
            order[i] = i;
        std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return score[a] > score[b]; });
        std::vector<TrunkFit> ranked;
        for (int i : order)
            ranked.push_back(out[i]);
        return ranked;
    }

    TrunkFit refine(const PinholeCamera& camera, InputArray keypoints_in, InputArray marked_in,
                    const BodyDimensions& body, const TrunkFit& initial) const CV_OVERRIDE
    {
        std::vector<Point3d> object;
        std::vector<Point2d> image;
        trunkCorrespondences(keypoints_in, marked_in, body, object, image);
        const Matx33d camera_R_world = camera.R();
        Vec3d rvec;
        Rodrigues(Matx33d(camera_R_world * initial.world_R_pelvis), rvec);
        Vec3d tvec = camera_R_world * initial.world_t_pelvis + camera.tvec;
        const Matx33d K = camera.K();
        solvePnPRefineLM(object, image, K, noArray(), rvec, tvec,
                         TermCriteria(TermCriteria::EPS + TermCriteria::COUNT, 50, 1e-12));
        TrunkFit out;
        Matx33d camera_R_pelvis;
        Rodrigues(rvec, camera_R_pelvis);
        out.world_R_pelvis = camera_R_world.t() * camera_R_pelvis;
        out.world_t_pelvis = camera_R_world.t() * (tvec - camera.tvec);
        out.rms_px = rmsOf(object, image, K, rvec, tvec);
        out.points = (int)object.size();
        out.candidates = 1;
        out.ambiguity_px = std::numeric_limits<double>::infinity();
        if (!std::isfinite(out.rms_px) || !std::isfinite(norm(out.world_t_pelvis)))
            CV_Error(ERROR_UNSOLVABLE_GEOMETRY, "the trunk refinement diverged");
        return out;
    }

private:
    // The marked trunk points and their rest positions in the pelvis frame, validated.
    static void trunkCorrespondences(InputArray keypoints_in, InputArray marked_in, const BodyDimensions& body,
                                     std::vector<Point3d>& object, std::vector<Point2d>& image)
    {
        std::vector<Point2d> keypoints;
        const Mat kp = keypoints_in.getMat();
        if (kp.checkVector(2, CV_64F) == FEATURE_COUNT)
            kp.reshape(2, FEATURE_COUNT).copyTo(keypoints);
        else if (kp.checkVector(2, CV_32F) == FEATURE_COUNT)
        {
            std::vector<Point2f> f;
            kp.reshape(2, FEATURE_COUNT).copyTo(f);
            keypoints.assign(f.begin(), f.end());
        }
        else
            CV_Error_(Error::StsBadSize, ("TrunkEPnPFitter: keypoints must hold %d 2D points", (int)FEATURE_COUNT));
        const Mat marked = marked_in.getMat();
        if (marked.total() != (size_t)FEATURE_COUNT || marked.depth() != CV_8U)
            CV_Error_(Error::StsBadSize, ("TrunkEPnPFitter: marked must hold %d uchar flags", (int)FEATURE_COUNT));

        const std::vector<Vec3d> rest = restPelvisFrameFeatures(body);
        for (int f : trunkFeatures())
            if (marked.ptr<uchar>()[f])
            {
                if (!std::isfinite(keypoints[f].x) || !std::isfinite(keypoints[f].y))
                    CV_Error_(Error::StsBadArg, ("TrunkEPnPFitter: key-point %s is not finite",
                                                 posingFeatureName(f).c_str()));
                object.push_back(Point3d(rest[f]));
                image.push_back(keypoints[f]);
            }
        if (object.size() < 3)
            CV_Error_(ERROR_UNSOLVABLE_GEOMETRY,
                      ("not enough trunk points: %d of pelvis, head, hips and shoulders are marked, at least 3 are "
                       "needed", (int)object.size()));
        if (!spansAPlane(object))
            CV_Error(ERROR_UNSOLVABLE_GEOMETRY,
                     "not enough trunk points: the marked ones lie on one line (mark the head or a shoulder)");
    }

    // Every solver that applies, refined; near-duplicates merged.
    std::vector<Candidate> propose(const std::vector<Point3d>& object, const std::vector<Point2d>& image,
                                   const Matx33d& K) const
    {
        std::vector<Candidate> raw;
        auto collect = [&](int method) {
            std::vector<Mat> rvecs, tvecs;
            try
            {
                solvePnPGeneric(object, image, K, noArray(), rvecs, tvecs, false, (SolvePnPMethod)method);
            }
            catch (const cv::Exception&)
            {
                return;  // a solver that does not apply to this configuration (IPPE on three collinear points)
            }
            for (size_t i = 0; i < rvecs.size(); ++i)
            {
                Candidate c;
                Mat r, t;
                rvecs[i].reshape(1, 3).convertTo(r, CV_64F);
                tvecs[i].reshape(1, 3).convertTo(t, CV_64F);
                c.rvec = Vec3d(r.ptr<double>());
                c.tvec = Vec3d(t.ptr<double>());
                if (std::isfinite(norm(c.rvec)) && std::isfinite(norm(c.tvec)))
                    raw.push_back(c);
            }
        };
        // OpenCV 4.6 solves three points with SQPnP only (its P3P wants four).
        if (object.size() >= 4)
        {
            collect(SOLVEPNP_EPNP);
            collect(SOLVEPNP_IPPE);
        }
        collect(SOLVEPNP_SQPNP);
        std::vector<Candidate> out;
        for (Candidate c : raw)
        {
            // EPnP on nearly planar points is unstable: every candidate is refined on the reprojection error.
            if (object.size() >= 3)
                solvePnPRefineLM(object, image, K, noArray(), c.rvec, c.tvec,
                                 TermCriteria(TermCriteria::EPS + TermCriteria::COUNT, 50, 1e-12));
            c.rms = rmsOf(object, image, K, c.rvec, c.tvec);
            if (!std::isfinite(c.rms))
                continue;
            Matx33d R;
            Rodrigues(c.rvec, R);
            bool duplicate = false;
            for (const Candidate& o : out)
            {
                Matx33d Ro;
                Rodrigues(o.rvec, Ro);
                Vec3d delta;
                Rodrigues(R * Ro.t(), delta);
                duplicate = duplicate || (norm(delta) < 1e-3 && norm(c.tvec - o.tvec) < 1e-3 * (1 + norm(o.tvec)));
            }
            if (!duplicate)
                out.push_back(c);
        }
        return out;
    }

    Params params_;
};

}  // namespace

Ptr<TrunkEPnPFitter> TrunkEPnPFitter::create(const TrunkEPnPFitter::Params& params)
{
    return makePtr<TrunkEPnPFitterImpl>(params);
}

}  // namespace sportpose
}  // namespace cv
