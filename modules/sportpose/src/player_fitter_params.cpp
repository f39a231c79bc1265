// This file is part of sportpose, a module in the style of OpenCV contrib.
// PlayerFitter::Params: their ranges, and their FileStorage form.
#include "precomp.hpp"
#include "fit/fit_tuning.hpp"

namespace cv {
namespace sportpose {

namespace detail {

void checkFitterParams(const PlayerFitter::Params& p)
{
    if (!(p.stature_prior > 0 && p.stature_prior < 3))
        CV_Error_(Error::StsBadArg, ("PlayerFitter: stature_prior must be in (0, 3) m (%g)", p.stature_prior));
    if (!(p.point_sigma_px > 0) || !std::isfinite(p.point_sigma_px))
        CV_Error_(Error::StsBadArg, ("PlayerFitter: point_sigma_px must be positive (%g)", p.point_sigma_px));
    if (!(p.upright_sigma_deg >= 0 && p.upright_sigma_deg < 90))
        CV_Error_(Error::StsBadArg, ("PlayerFitter: upright_sigma_deg must be in [0, 90) (%g)", p.upright_sigma_deg));
    if (!(p.root_acceleration_sigma >= 0) || !std::isfinite(p.root_acceleration_sigma))
        CV_Error_(Error::StsBadArg,
                  ("PlayerFitter: root_acceleration_sigma must be non-negative (%g)", p.root_acceleration_sigma));
    if (!p.pose_prior.empty() && !p.pose_prior->isTrained())
        CV_Error(Error::StsBadArg, "PlayerFitter: pose_prior is not trained");
}

}  // namespace detail

void PlayerFitter::Params::write(FileStorage& fs) const
{
    fs << "fit_body" << (int)fit_body << "stature_prior" << stature_prior << "point_sigma_px" << point_sigma_px
       << "refine_whole_body" << (int)refine_whole_body << "infer_contacts" << (int)infer_contacts
       << "upright_sigma_deg" << upright_sigma_deg << "root_acceleration_sigma" << root_acceleration_sigma
       << "use_pose_prior" << (int)use_pose_prior;
}

void PlayerFitter::Params::read(const FileNode& node)
{
    if (node.empty())
        return;
    if (!node.isMap())
        CV_Error(Error::StsParseError, "PlayerFitter::Params: expected a map");
    Params p = *this;
    auto number = [&](const char* name, double& v) {
        const FileNode n = node[name];
        if (n.empty())
            return;
        if (!n.isReal() && !n.isInt())
            CV_Error_(Error::StsParseError, ("PlayerFitter::Params: %s must be a number", name));
        v = (double)n;
    };
    auto flag = [&](const char* name, bool& v) {
        double d = v;
        number(name, d);
        v = d != 0;
    };
    flag("fit_body", p.fit_body);
    number("stature_prior", p.stature_prior);
    number("point_sigma_px", p.point_sigma_px);
    flag("refine_whole_body", p.refine_whole_body);
    flag("infer_contacts", p.infer_contacts);
    number("upright_sigma_deg", p.upright_sigma_deg);
    number("root_acceleration_sigma", p.root_acceleration_sigma);
    flag("use_pose_prior", p.use_pose_prior);
    detail::checkFitterParams(p);
    *this = p;
}

}  // namespace sportpose
}  // namespace cv
