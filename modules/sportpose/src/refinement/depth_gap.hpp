// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: a joint's depth relative to its parent along the joint's line of sight, which the depth hints and the
// same-depth marks bound.
#ifndef OPENCV_SPORTPOSE_REFINEMENT_DEPTH_GAP_HPP
#define OPENCV_SPORTPOSE_REFINEMENT_DEPTH_GAP_HPP

#include "refinement/keyframe_term.hpp"

namespace cv {
namespace sportpose {
namespace detail {

//! Metres along feature @p f's line of sight from its @p parent to it: + the joint is farther than its parent.
inline double depthGap(const KeyframeView& view, const KeyframeEvaluation& e, int f, int parent)
{
    return view.rays[f].dot(e.features[f].position - e.features[parent].position);
}

//! Row @p row of @p out's Jacobians: @p scale times the derivative of depthGap() by the key-frame's and the body's
//! parameters.
inline void depthGapRow(const KeyframeView& view, const KeyframeEvaluation& e, int f, int parent, double scale,
                        int row, TermRows& out)
{
    const Eigen::RowVector3d d = scale * view.rays[f].transpose();
    out.J.row(row).noalias() = d * (e.features[f].J - e.features[parent].J);
    if (out.Jb.cols() > 0)
        out.Jb.row(row).noalias() = d * (e.features[f].Jb - e.features[parent].Jb);
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
