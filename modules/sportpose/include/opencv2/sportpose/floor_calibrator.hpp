// This file is part of sportpose, a module in the style of OpenCV contrib.
#ifndef OPENCV_SPORTPOSE_FLOOR_CALIBRATOR_HPP
#define OPENCV_SPORTPOSE_FLOOR_CALIBRATOR_HPP

#include <opencv2/core.hpp>
#include "opencv2/sportpose/camera.hpp"
#include "opencv2/sportpose/floor_features.hpp"

namespace cv {
namespace sportpose {

//! @addtogroup sportpose
//! @{

/** @brief The camera of one view, solved from the floor, with its quality figures.

Floor points are given in *floor coordinates* (a, b): a along the rectangle side c1->c2, b along c1->c4, origin
at c1. The world frame is attached to the floor with X = a and Z pointing up towards the camera, so the world
point of (a, b) is (a, floor_y_sign * b, 0): `floor_y_sign` is +1 when the corners c1..c4 turn counter-clockwise
seen from above and -1 when they turn clockwise.
*/
struct CV_EXPORTS_W_SIMPLE FloorCalibration
{
    CV_PROP_RW PinholeCamera camera;        //!< the camera in the floor-attached world frame
    CV_PROP_RW int floor_y_sign = 1;        //!< +1: world Y = b; -1: world Y = -b (see above)
    CV_PROP_RW double rms_px = 0.0;         //!< RMS reprojection error of the floor points, pixels
    /** One-sigma uncertainty of fx from the LM normal equations, \f$\sigma \sqrt{[(J^TJ)^{-1}]_{ff}}\f$ with
    \f$\sigma\f$ = Params::point_noise_px; NaN when the focal was fixed. */
    CV_PROP_RW double focal_std_px = 0.0;
    CV_PROP_RW int iterations = 0;          //!< LM iterations used
    /** True when the LM stopped on its own (its step or its largest residual fell below the tolerance), false
    when it ran into Params::max_iterations; the camera is then the last iterate, usually from a view whose
    focal is barely observable. With a shared focal it is the focal's (outer) LM. */
    CV_PROP_RW bool converged = false;

    //! The world point (a, floor_y_sign * b, 0) of a floor point in floor coordinates.
    Vec3d floorToWorld(const Point2d& floor_point) const;
};

/** @brief How the cameras of a clip's key-frames are tied to one another (`camera.model` of a scene). */
enum CameraModel
{
    /** `"free"`: a centre, a rotation and a focal per key-frame (a handheld or rail camera). */
    CAMERA_MODEL_FREE = 0,
    /** `"ptz"`: one optical centre for the clip, a rotation and a focal per key-frame: a broadcast camera turning
    and zooming on a fixed head. */
    CAMERA_MODEL_PTZ = 1,
    /** `"static"`: one camera for the whole clip. */
    CAMERA_MODEL_STATIC = 2
};

/** @brief Camera calibration from the image of a floor rectangle of known size (paper section 3.2).

The method of @cite Unzueta2014 with the homography decomposition of @cite Hartley2004 :
1. normalised DLT homography floor -> image from the marked points;
2. closed-form focal length with the principal point known and square pixels, from both constraints of the
   image of the absolute conic, \f$h_1^T \omega h_2 = 0\f$ and \f$h_1^T \omega h_1 = h_2^T \omega h_2\f$,
   combined by least squares (the orthogonality constraint alone vanishes when a rectangle side is parallel to
   the image plane, as in the centred midfield view);
3. R and t from \f$K^{-1}H\f$, orthonormalised by SVD, with the sign that puts the floor in front of the camera
   and the world Z axis on the camera's side;
4. Levenberg-Marquardt on the reprojection error over the focal, R and t of every view; over
   several key-frames of one clip the focal is shared unless Params::per_view_focal is set (zoom). One view is
   refined by a fixed-size, allocation-free LM that follows cv::LMSolver's damping and stopping rules; several
   views by cv::LMSolver itself.

Throws cv::Exception with code ERROR_UNSOLVABLE_GEOMETRY for collinear or repeated points and for views in
which the focal length cannot be observed (the floor parallel to the image plane) unless it is fixed; any other
cv::Exception means malformed input.
*/
class CV_EXPORTS_W FloorCalibrator : public Algorithm
{
public:
    //! Options of the calibration; the defaults suit a broadcast view with square pixels.
    struct CV_EXPORTS_W_SIMPLE Params
    {
        CV_WRAP Params() {}
        /** Image size in pixels; with no principal point given, the principal point is its centre
        ((W - 1) / 2, (H - 1) / 2 in OpenCV's pixel convention). */
        CV_PROP_RW Size image_size = Size(1920, 1080);
        CV_PROP_RW bool use_principal_point = false;  //!< use `principal_point` instead of the image centre
        CV_PROP_RW Point2d principal_point;           //!< pixels, used when `use_principal_point`
        /** calibrateFeatures(), calibrateFeatureViews(): the principal point's standard deviation about the image
        centre (or `principal_point`), a fraction of the image width, >= 0; 0 holds it there. The lines in a
        broadcast view observe it, and a cropped or decentred frame's is seldom the centre. calibrate(),
        calibrateFloorPoints() and calibrateViews() hold it. */
        CV_PROP_RW double principal_point_sigma = 0.03;
        CV_PROP_RW double focal = 0.0;                //!< > 0: the focal (pixels) is fixed to this value
        CV_PROP_RW bool per_view_focal = false;       //!< several views: one focal each (zoom) or one shared
        CV_PROP_RW int max_iterations = 100;          //!< LM iterations at most
        CV_PROP_RW double point_noise_px = 1.0;       //!< point noise used for `focal_std_px`
        /** A view whose focal uncertainty exceeds this fraction of the focal is reported as unobservable. */
        CV_PROP_RW double max_relative_focal_std = 0.5;
        /** calibrateFeatures(): 0 takes the floor either way round; +1 or -1 only the floor of that
        FloorCalibration::floor_y_sign. The field templates' floor coordinates turn counter-clockwise seen from
        above (+1); a view symmetric about one of its lines (the halfway line, the centre circle and a touch line)
        fits the mirrored floor as well as the true one, and only this tells them apart. */
        CV_PROP_RW int floor_y_sign = 0;
    };

    /** @brief Creates a calibrator.
    @param params the options; see Params. */
    CV_WRAP static Ptr<FloorCalibrator> create(const FloorCalibrator::Params& params = FloorCalibrator::Params());

    //! @brief The current options.
    CV_WRAP virtual FloorCalibrator::Params getParams() const = 0;
    //! @brief Replaces the options; throws cv::Exception when one is out of range.
    CV_WRAP virtual void setParams(const FloorCalibrator::Params& params) = 0;

    /** @brief Calibrates one view from the four image corners of a floor rectangle.
    @param image_corners the corners c1, c2, c3, c4 in order around the rectangle, pixels (4 x Point2f/Point2d)
    @param rect_size |c1c2| (width) and |c1c4| (height), metres
    @return the camera in the floor-attached world frame (see FloorCalibration) */
    CV_WRAP virtual FloorCalibration calibrate(InputArray image_corners, Size2d rect_size) const = 0;

    /** @brief Calibrates one view from four or more floor points.
    @param image_points the marked points, pixels (N x Point2f/Point2d, N >= 4)
    @param floor_points the same points in floor coordinates (a, b), metres (N x Point2f/Point2d), no three of
           the first four collinear */
    CV_WRAP virtual FloorCalibration calibrateFloorPoints(InputArray image_points, InputArray floor_points) const = 0;

    /** @brief Calibrates several views of the same floor jointly.
    With Params::per_view_focal false (no zoom) the views share one focal, estimated from all of them; otherwise
    each has its own. All views must see the same floor from the same side: a view whose corners turn the other
    way is reported as bad input.
    @param image_points one N_k x Point2f/Point2d array per view
    @param floor_points one array per view, the floor coordinates of those points
    @return one result per view; every `rms_px` is that view's own, `focal_std_px` the shared focal's */
    CV_WRAP virtual std::vector<FloorCalibration> calibrateViews(InputArrayOfArrays image_points,
                                                                 InputArrayOfArrays floor_points) const = 0;

    /** @brief Calibrates one view from whatever floor features are in view: points of known floor coordinates,
    points along known straight floor lines, points along known floor circles (see FloorFeatures).

    The start is a normalised DLT of the floor homography in which a point gives two equations and a point along
    a line one (a circle with five or more points adds the pole-polar correspondences and the intersections with
    every line); then the closed-form focal, the extrinsics, and Levenberg-Marquardt over the focal, rotation,
    centre and principal point (with Params::principal_point_sigma > 0, under its prior) on the image residuals: a
    point's reprojection error, a line point's distance to the projected line, a circle point's distance to the
    projected circle. `rms_px` is the root of the summed squared residuals over
    the number of marked image points.
    Throws cv::Exception StsBadArg for malformed or too few features (checkFloorFeatures()), and
    ERROR_UNSOLVABLE_GEOMETRY when they do not fix the floor (parallel lines only) or the focal is not observable.
    @param features the marks of one view */
    CV_WRAP virtual FloorCalibration calibrateFeatures(const FloorFeatures& features) const = 0;

    /** @brief Calibrates several views of one floor from their features, tied by a camera model.

    Each view is first calibrated alone (calibrateFeatures(); a view whose focal is not observable alone starts
    from the others' median focal when the focal is shared), then all are refined together: with
    CAMERA_MODEL_PTZ the views share one optical centre, with CAMERA_MODEL_STATIC one camera, with
    CAMERA_MODEL_FREE only the focal unless Params::per_view_focal; all share one principal point (one lens). All
    views must see the floor from the same
    side (the same floor_y_sign); a view that does not is bad input.
    @param views the features of every view
    @param model a CameraModel
    @return one result per view; `rms_px` is that view's own under the joint model */
    CV_WRAP virtual std::vector<FloorCalibration> calibrateFeatureViews(const std::vector<FloorFeatures>& views,
                                                                        int model = CAMERA_MODEL_PTZ) const = 0;
};

/** @brief The floor coordinates (a, b) of a rectangle's corners c1..c4: (0,0), (A,0), (A,B), (0,B). */
CV_EXPORTS_W std::vector<Point2d> rectangleFloorPoints(Size2d rect_size);

/** @brief The image of a vertical pole standing on the floor: the paper's height check (its Fig. 7).
@param camera the camera
@param world_foot the world point of the pole's foot (its Z is ignored: the pole stands on Z = 0)
@param height the pole's height, metres
@param foot output: the image of the foot
@param top output: the image of the top
*/
CV_EXPORTS_W void verticalPoleImage(const PinholeCamera& camera, const Vec3d& world_foot, double height,
                                    CV_OUT Point2d& foot, CV_OUT Point2d& top);

/** @brief The horizon: the image line \f$l = K^{-T} R e_z\f$ of the floor's points at infinity.
@return (a, b, c) with a u + b v + c = 0 and a^2 + b^2 = 1, oriented so that the image of a floor point in front
of the camera has a u + b v + c > 0. */
CV_EXPORTS_W Vec3d horizonLine(const PinholeCamera& camera);

//! @}

}  // namespace sportpose
}  // namespace cv

#endif
