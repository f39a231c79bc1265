// This file is part of sportpose. A detector's points as the 14 posing features (see detections.hpp and
// doc/formats.md, "Detector key-points").
#include "detections.hpp"

namespace sportpose_cli {

using namespace cv::sportpose;

int Detection::foundCount() const
{
    int n = 0;
    for (bool f : found)
        n += f ? 1 : 0;
    return n;
}

namespace {

struct Mapper
{
    const DetectorPoints& in;
    double min_score;
    cv::Size size;

    bool usable(int i) const
    {
        const cv::Point2d& p = in.p[i];
        // A detector may place a point it guessed outside the picture; that is no mark.
        return in.score[i] >= min_score && p.x >= -0.5 && p.y >= -0.5 && p.x <= size.width - 0.5 &&
               p.y <= size.height - 0.5;
    }
    bool both(int a, int b) const { return usable(a) && usable(b); }
    cv::Point2d mid(int a, int b) const { return 0.5 * (in.p[a] + in.p[b]); }
};

}  // namespace

void mapToFeatures(const DetectorPoints& in, double min_score, cv::Size image_size, Detection& out)
{
    using D = DetectorPoints;
    const Mapper m{in, min_score, image_size};
    out.found.fill(false);
    auto set = [&](int feature, const cv::Point2d& p) {
        out.points[feature] = p;
        out.found[feature] = true;
    };
    static const int direct[][2] = {
        {FEATURE_L_HIP, D::L_HIP},           {FEATURE_R_HIP, D::R_HIP},
        {FEATURE_L_KNEE, D::L_KNEE},         {FEATURE_R_KNEE, D::R_KNEE},
        {FEATURE_L_ANKLE, D::L_ANKLE},       {FEATURE_R_ANKLE, D::R_ANKLE},
        {FEATURE_L_SHOULDER, D::L_SHOULDER}, {FEATURE_R_SHOULDER, D::R_SHOULDER},
        {FEATURE_L_ELBOW, D::L_ELBOW},       {FEATURE_R_ELBOW, D::R_ELBOW},
        {FEATURE_L_WRIST, D::L_WRIST},       {FEATURE_R_WRIST, D::R_WRIST}};
    for (const auto& d : direct)
        if (m.usable(d[1]))
            set(d[0], in.p[d[1]]);
    // The pelvis is the midpoint of the hip joint centres: OpenPose's MidHip is that point.
    if (m.usable(D::MID_HIP))
        set(FEATURE_PELVIS, in.p[D::MID_HIP]);
    else if (m.both(D::L_HIP, D::R_HIP))
        set(FEATURE_PELVIS, m.mid(D::L_HIP, D::R_HIP));
    // The head's centre: the ear canals lie on the head's transverse axis, near its centre seen from any side;
    // the eyes and the nose are on the face, in front of it, the last resort.
    if (m.both(D::L_EAR, D::R_EAR))
        set(FEATURE_HEAD, m.mid(D::L_EAR, D::R_EAR));
    else if (m.usable(D::L_EAR) || m.usable(D::R_EAR))
        set(FEATURE_HEAD, in.p[m.usable(D::L_EAR) ? D::L_EAR : D::R_EAR]);
    else if (m.both(D::L_EYE, D::R_EYE))
        set(FEATURE_HEAD, m.mid(D::L_EYE, D::R_EYE));
    else if (m.usable(D::NOSE))
        set(FEATURE_HEAD, in.p[D::NOSE]);
}

}  // namespace sportpose_cli
