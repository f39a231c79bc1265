// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: the body dimensions as least-squares parameters, shared by the body fits of PlayerFitter.
#ifndef OPENCV_SPORTPOSE_BODY_PARAMETERS_HPP
#define OPENCV_SPORTPOSE_BODY_PARAMETERS_HPP

#include <vector>

#include "opencv2/sportpose/body_model.hpp"

namespace cv {
namespace sportpose {
namespace detail {

/** The body as LM parameters: the log-lengths of the segments the posing features see ("free"), then the
log-stature. The hand and foot segments, which no feature sees, follow the stature by their anthropometric share.
Logs keep every length positive and make the proportion prior a plain difference. */
struct BodyParameters
{
    BodyParameters();

    std::vector<double> log_share;  //!< per segment (segmentNames() order): log(length / stature) of the table
    std::vector<int> free;          //!< the segments that are parameters, in parameter order

    int count() const { return (int)free.size() + 1; }  //!< parameters: free log-lengths, then the log-stature
    //! Writes the count() parameters of @p body into @p p.
    void fromBody(const BodyDimensions& body, double* p) const;
    //! The body of the parameters @p p (count() values); throws for lengths that are not finite and > 0.
    BodyDimensions toBody(const double* p) const;
    /** The spread of each free segment's proportion (parameter order): @p limb_sigma for the limbs' long bones
    and the ankle height, @p width_sigma for the widths (pelvis width, sternoclavicular width, clavicles),
    @p trunk_sigma for the trunk's other segments (spine, neck, head, sternum). */
    std::vector<double> proportionSigmas(double limb_sigma, double trunk_sigma, double width_sigma) const;
    //! The proportion residual of free segment @p i: its log-length against its share of the stature.
    double proportion(const double* p, int i) const { return p[i] - log_share[free[i]] - p[free.size()]; }
};

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
