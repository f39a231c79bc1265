// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "precomp.hpp"
#include "refinement/body_parameters.hpp"

namespace cv {
namespace sportpose {
namespace detail {

BodyParameters::BodyParameters()
{
    const BodyDimensions unit(1.0);
    const double unit_stature = unit.stature();
    const std::vector<String> names = BodyDimensions::segmentNames();
    const std::vector<double> lengths = unit.toVector();
    for (size_t i = 0; i < names.size(); ++i)
    {
        log_share.push_back(std::log(lengths[i] / unit_stature));
        if (names[i] != "hand" && names[i] != "foot_length" && names[i] != "heel")
            free.push_back((int)i);
    }
}

std::vector<double> BodyParameters::proportionSigmas(double limb_sigma, double trunk_sigma, double width_sigma) const
{
    const std::vector<String> names = BodyDimensions::segmentNames();
    std::vector<double> sigmas;
    for (int i : free)
    {
        const bool limb = names[i] == "upper_arm" || names[i] == "forearm" || names[i] == "thigh" ||
                          names[i] == "shank" || names[i] == "ankle_height";
        const bool width = names[i] == "pelvis_width" || names[i] == "sc_width" || names[i] == "clavicle";
        sigmas.push_back(limb ? limb_sigma : width ? width_sigma : trunk_sigma);
    }
    return sigmas;
}

void BodyParameters::fromBody(const BodyDimensions& body, double* p) const
{
    const std::vector<double> lengths = body.toVector();
    for (size_t i = 0; i < free.size(); ++i)
        p[i] = std::log(lengths[free[i]]);
    p[free.size()] = std::log(body.stature());
}

BodyDimensions BodyParameters::toBody(const double* p) const
{
    const double log_stature = p[free.size()];
    std::vector<double> lengths(log_share.size());
    for (size_t i = 0; i < log_share.size(); ++i)
        lengths[i] = std::exp(log_share[i] + log_stature);
    for (size_t i = 0; i < free.size(); ++i)
        lengths[free[i]] = std::exp(p[i]);
    return BodyDimensions::fromVector(lengths);
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
