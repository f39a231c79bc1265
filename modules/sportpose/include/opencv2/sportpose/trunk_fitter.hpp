// This file is part of sportpose, a module in the style of OpenCV contrib.
#ifndef OPENCV_SPORTPOSE_TRUNK_FITTER_HPP
#define OPENCV_SPORTPOSE_TRUNK_FITTER_HPP

#include <opencv2/core.hpp>

#include "opencv2/sportpose/body_model.hpp"
#include "opencv2/sportpose/camera.hpp"

namespace cv {
namespace sportpose {

//! @addtogroup sportpose
//! @{

//! @brief The rigid trunk's pose in the world, as TrunkEPnPFitter found it.
struct CV_EXPORTS_W_SIMPLE TrunkFit
{
    CV_PROP_RW Matx33d world_R_pelvis;  //!< orientation of the pelvis frame (X right, Y forwards, Z up)
    CV_PROP_RW Vec3d world_t_pelvis;    //!< position of the pelvis root, metres
    CV_PROP_RW double rms_px = 0;       //!< RMS reprojection error of the marked trunk points, pixels
    CV_PROP_RW int points = 0;          //!< how many trunk points were marked and used
    CV_PROP_RW int candidates = 0;      //!< distinct poses that explained the points (2 for the planar ambiguity)
    /** RMS of the best candidate that was not chosen minus `rms_px`, pixels (infinite without one): a small value
    means the image alone could not tell the two planar solutions apart and plausibility decided. */
    CV_PROP_RW double ambiguity_px = 0;
};

/** @brief Fits the trunk (pelvis, hips, shoulders, head) of a body as a rigid body to its marked image points
(paper section 3.3, @cite Unzueta2014).

The trunk points of the rest pose (restPelvisFrameFeatures()) are coplanar — the frontal plane of the body — so
a single view has two nearly equivalent poses, mirror images about the line of sight. Candidates come from
cv::solvePnP's EPnP @cite Lepetit2009 and IPPE (both planar solutions) with four or more points, and from SQPnP
(which also takes three); each is refined with cv::solvePnPRefineLM. Among those that explain the marks about
equally well (within Params::ambiguity_px of the best), the most plausible is chosen: the trunk above the floor
(preferred, not required: with an unknown body size a telephoto view can put every candidate too deep) and the
most upright. Every candidate has the trunk in front of the camera. The marked labels fix left and right: every
candidate is a proper rotation of the labelled model.
*/
class CV_EXPORTS_W TrunkEPnPFitter : public Algorithm
{
public:
    //! Options of the fit.
    struct CV_EXPORTS_W_SIMPLE Params
    {
        CV_WRAP Params() {}
        /** Candidates whose RMS is within this many pixels (or within the best RMS itself, if larger) of the best
        one count as equally good, and plausibility chooses among them. */
        CV_PROP_RW double ambiguity_px = 1.0;
        CV_PROP_RW bool use_floor = true;  //!< prefer candidates that keep every trunk point above the floor
    };

    /** @brief Creates a fitter.
    @param params the options */
    CV_WRAP static Ptr<TrunkEPnPFitter> create(const TrunkEPnPFitter::Params& params = TrunkEPnPFitter::Params());

    //! @brief The options.
    CV_WRAP virtual TrunkEPnPFitter::Params getParams() const = 0;
    //! @brief Sets the options.
    CV_WRAP virtual void setParams(const TrunkEPnPFitter::Params& params) = 0;

    /** @brief Fits the trunk.
    @param camera the camera of the frame
    @param keypoints FEATURE_COUNT image points (Point2d/Point2f), PosingFeature order
    @param marked FEATURE_COUNT flags (uchar), non-zero where the key-point was marked
    @param body the body dimensions, which fix the trunk's shape
    @return the trunk pose. Throws cv::Exception (ERROR_UNSOLVABLE_GEOMETRY) when fewer than three trunk points
    are marked, when they are collinear in the model (the pelvis and the two hips alone), or when no candidate
    lies in front of the camera. */
    CV_WRAP virtual TrunkFit fit(const PinholeCamera& camera, InputArray keypoints, InputArray marked,
                                 const BodyDimensions& body) const = 0;

    /** @brief Every pose that explains the marks about equally well (within Params::ambiguity_px of the best), most
    plausible first: the first is fit()'s. Where the image cannot tell the planar solutions apart, a caller that
    sees several frames can choose among them by continuity (PlayerFitter does, over its key-frames).
    @param camera the camera of the frame
    @param keypoints FEATURE_COUNT image points (Point2d/Point2f), PosingFeature order
    @param marked FEATURE_COUNT flags (uchar), non-zero where the key-point was marked
    @param body the body dimensions, which fix the trunk's shape
    @return one to a few poses; TrunkFit::ambiguity_px of each is against the others. Throws as fit() does. */
    virtual std::vector<TrunkFit> fitCandidates(const PinholeCamera& camera, InputArray keypoints, InputArray marked,
                                                const BodyDimensions& body) const = 0;

    /** @brief Refines a trunk pose on the reprojection error, starting from @p initial and keeping its branch
    of the planar ambiguity: the smooth inner step when the body dimensions change a little (the body fit).
    @param camera the camera of the frame
    @param keypoints FEATURE_COUNT image points, PosingFeature order
    @param marked FEATURE_COUNT flags, non-zero where marked
    @param body the body dimensions
    @param initial the pose to start from (e.g. a result of fit())
    @return the refined pose; TrunkFit::candidates is 1 and TrunkFit::ambiguity_px infinite */
    CV_WRAP virtual TrunkFit refine(const PinholeCamera& camera, InputArray keypoints, InputArray marked,
                                    const BodyDimensions& body, const TrunkFit& initial) const = 0;
};

//! @brief The posing features of the rigid trunk: pelvis, head, hips and shoulders.
CV_EXPORTS std::vector<int> trunkFeatures();

//! @}

}  // namespace sportpose
}  // namespace cv

#endif
