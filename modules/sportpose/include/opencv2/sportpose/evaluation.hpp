// This file is part of sportpose, a module in the style of OpenCV contrib.
#ifndef OPENCV_SPORTPOSE_EVALUATION_HPP
#define OPENCV_SPORTPOSE_EVALUATION_HPP

#include <opencv2/core.hpp>

namespace cv {
namespace sportpose {

//! @addtogroup sportpose
//! @{

/** @brief A similarity transform `target ~ scale * R * source + t` (from procrustesAlign()). */
struct CV_EXPORTS_W_SIMPLE SimilarityTransform
{
    CV_PROP_RW double scale = 1.0;       //!< > 0; 1 when the alignment was rigid
    CV_PROP_RW Matx33d R = Matx33d::eye();  //!< a proper rotation (det = +1)
    CV_PROP_RW Vec3d t;                  //!< translation

    //! `scale * R * p + t`.
    Vec3d apply(const Vec3d& p) const { return scale * (R * p) + t; }
};

/** @brief The least-squares similarity (or rigid) transform that maps @p source onto @p target.

Umeyama's closed form (@cite Umeyama1991): both point sets centred, the rotation from the SVD of their
cross-covariance with the reflection removed (det R = +1 always), the scale from the singular values. This is the
"Procrustes analysis" of the PA-MPJPE (Human3.6M protocol 2 @cite Ionescu2014).
@param source N >= 1 3D points (`std::vector<Vec3d>`, Nx3 or Nx1 3-channel CV_64F/CV_32F), finite; the rotation is
       unique when at least three of them are not collinear
@param target the same number of points
@param with_scale true: similarity (scale estimated); false: rigid (scale 1)
@return the transform; for degenerate input (all source points coincident) the translation alone, scale 1.
Throws cv::Exception for anything but two equally long, non-empty sets of finite 3D points. */
CV_EXPORTS_W SimilarityTransform procrustesAlign(InputArray source, InputArray target, bool with_scale = true);

/** @brief Per-joint Euclidean distances between @p predicted and @p target (same length, 3D points).
@param predicted N 3D points
@param target N 3D points
@param errors output, N x 1 CV_64F, the distance of every pair */
CV_EXPORTS_W void jointErrors(InputArray predicted, InputArray target, OutputArray errors);

/** @brief Mean per-joint position error (MPJPE): the mean Euclidean distance over the N joints, in the units of the
points (absolute, no alignment). */
CV_EXPORTS_W double mpjpe(InputArray predicted, InputArray target);

/** @brief Root-relative MPJPE (Human3.6M protocol 1 @cite Ionescu2014, as VideoPose3D computes it
@cite Pavllo2019): both poses translated so that their @p root joints coincide, then the mean distance over all N
joints (the root included, with its zero error).
@param predicted N 3D points
@param target N 3D points
@param root index of the root joint (0 <= root < N), FEATURE_PELVIS for the posing features
@param errors optional output, N x 1 CV_64F per-joint root-relative distances */
CV_EXPORTS_W double rootRelativeMpjpe(InputArray predicted, InputArray target, int root = 0,
                                      OutputArray errors = noArray());

/** @brief Procrustes-aligned MPJPE (PA-MPJPE, Human3.6M protocol 2): @p predicted aligned onto @p target by
procrustesAlign() with scale, then the mean distance over all N joints.
@param predicted N >= 3 3D points
@param target N 3D points
@param errors optional output, N x 1 CV_64F per-joint distances after the alignment */
CV_EXPORTS_W double procrustesMpjpe(InputArray predicted, InputArray target, OutputArray errors = noArray());

//! @}

}  // namespace sportpose
}  // namespace cv

#endif
