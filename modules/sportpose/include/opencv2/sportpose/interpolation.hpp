// This file is part of sportpose, a module in the style of OpenCV contrib.
#ifndef OPENCV_SPORTPOSE_INTERPOLATION_HPP
#define OPENCV_SPORTPOSE_INTERPOLATION_HPP

#include <opencv2/core.hpp>

#include "opencv2/sportpose/body_model.hpp"
#include "opencv2/sportpose/camera.hpp"

namespace cv {
namespace sportpose {

//! @addtogroup sportpose
//! @{

/** @name Interpolation between key-frames (paper section 2)

The pieces the key-frame interpolator is built from: SLERP @cite Shoemake1985 for orientations, squad for a C1
curve through several key orientations, non-uniform Catmull–Rom for positions, and the linear/SLERP blend of two
cameras and of two body poses. Quaternions are unit [w, x, y, z]; q and -q are the same rotation and every
function here takes the shorter of the two arcs. A parameter @p t outside [0, 1] (or, for catmullRom(), a time
outside the segment) is an error, not an extrapolation: a track holds its end value beyond its key-frames, which
is the caller's decision. Every function throws cv::Exception (StsBadArg, StsOutOfRange) for a zero or non-finite
quaternion, a non-finite value, or a parameter out of range.
*/
//! @{

/** @brief The unit quaternion [w, x, y, z] of a Rodrigues rotation vector (the `rvec` of PinholeCamera).
@param rvec rotation axis times angle, radians */
CV_EXPORTS Vec4d quaternionFromRvec(const Vec3d& rvec);

/** @brief The Rodrigues rotation vector (angle in [0, pi]) of a quaternion [w, x, y, z] (normalised first).
@param q a non-zero quaternion */
CV_EXPORTS Vec3d rvecFromQuaternion(const Vec4d& q);

/** @brief The rotation angle, in [0, pi], that turns @p q0 into @p q1 (q and -q give the same angle).
@param q0 a non-zero quaternion [w, x, y, z] (normalised here)
@param q1 a non-zero quaternion [w, x, y, z] (normalised here)
*/
CV_EXPORTS double rotationAngle(const Vec4d& q0, const Vec4d& q1);

/** @brief Spherical linear interpolation of two rotations along the shorter arc @cite Shoemake1985.

The result turns at constant angular speed: rotationAngle(q0, slerp(q0, q1, t)) = t * rotationAngle(q0, q1).
It is a unit quaternion; t = 0 gives q0 and t = 1 gives q1 or -q1 (normalised), whichever is on the hemisphere of
q0. Nearly equal inputs fall back to a normalised linear blend, so the result stays finite.
@param q0 rotation at t = 0, non-zero [w, x, y, z] (normalised here)
@param q1 rotation at t = 1, non-zero [w, x, y, z] (normalised here)
@param t the parameter, in [0, 1]
*/
CV_EXPORTS Vec4d slerp(const Vec4d& q0, const Vec4d& q1, double t);

/** @brief Shoemake's inner control point of squad at the key rotation @p q, from its neighbours
@cite Shoemake1985.

\f$a = q \exp\left(-\frac{\log(q^{-1} q_{next}) + \log(q^{-1} q_{prev})}{4}\right)\f$, with the neighbours first
moved to the hemisphere of @p q. Used as squad(q_i, q_{i+1}, a_i, a_{i+1}, t) the curve is C1 in the segment
parameter at every key, which is C1 in time when the key-frames are evenly spaced; see squadControlPoints() for
uneven spacing. At the first (last) key of a track pass the key itself as @p q_prev (@p q_next).
@param q_prev the key rotation before @p q
@param q the key rotation the control point belongs to
@param q_next the key rotation after @p q
@return the control point, a unit quaternion on the hemisphere of @p q
*/
CV_EXPORTS Vec4d squadControlPoint(const Vec4d& q_prev, const Vec4d& q, const Vec4d& q_next);

/** @brief The two squad control points at the key rotation @p q for uneven key-frame spacing: C1 in time.

The angular velocity at @p q is estimated, in the tangent space of @p q, as the time-weighted blend of the
velocities towards the neighbours (the same weights as catmullRom()); @p incoming is the control point to use as
a1 of the segment that ends at @p q, @p outgoing as a0 of the segment that starts there. With dt_prev = dt_next
both equal squadControlPoint(). A missing neighbour (first or last key) is passed as @p q itself.
@param q_prev the key rotation before @p q
@param q the key rotation
@param q_next the key rotation after @p q
@param dt_prev duration of the segment q_prev -> q, seconds or frames, > 0
@param dt_next duration of the segment q -> q_next, same unit, > 0
@param incoming control point for the segment (q_prev, q)
@param outgoing control point for the segment (q, q_next)
*/
CV_EXPORTS void squadControlPoints(const Vec4d& q_prev, const Vec4d& q, const Vec4d& q_next, double dt_prev,
                                   double dt_next, Vec4d& incoming, Vec4d& outgoing);

/** @brief Spherical quadrangle interpolation between the key rotations @p q0 and @p q1 @cite Shoemake1985.

\f$squad = slerp(slerp(q_0, q_1, t), slerp(a_0, a_1, t), 2t(1-t))\f$. It passes through q0 at t = 0 and q1 at
t = 1 (up to sign); with control points from squadControlPoint() (or squadControlPoints()) consecutive segments
join with a continuous angular velocity.
@param q0 key rotation at t = 0
@param q1 key rotation at t = 1
@param a0 control point at q0 (squadControlPoint(q_{-1}, q0, q1))
@param a1 control point at q1 (squadControlPoint(q0, q1, q2))
@param t the parameter, in [0, 1]
@return a unit quaternion
*/
CV_EXPORTS Vec4d squad(const Vec4d& q0, const Vec4d& q1, const Vec4d& a0, const Vec4d& a1, double t);

/** @brief Catmull–Rom interpolation of positions on non-uniform key-frame times, segment p1 -> p2.

A cubic Hermite segment on [t1, t2] whose tangent at each key is the derivative of the parabola through that key
and its two neighbours (Barry–Goldman's non-uniform Catmull–Rom with the key times as knots). The tangent at a key
depends only on that key and its neighbours, so consecutive segments join with the same velocity: C1 in time.
It passes through p1 at t1 and p2 at t2. A missing neighbour at the start (end) of a track is passed as
@p t0 = @p t1 (@p t3 = @p t2); the tangent there is then the chord slope of the segment, and with both missing
the segment is the straight line.
@param p0 the key position before p1 (ignored when t0 = t1)
@param p1 the key position at t1
@param p2 the key position at t2
@param p3 the key position after p2 (ignored when t3 = t2)
@param t0 time of p0, t0 <= t1
@param t1 time of p1, t1 < t2
@param t2 time of p2
@param t3 time of p3, t3 >= t2
@param t the time to evaluate, in [t1, t2]
*/
CV_EXPORTS Vec3d catmullRom(const Vec3d& p0, const Vec3d& p1, const Vec3d& p2, const Vec3d& p3, double t0,
                            double t1, double t2, double t3, double t);

/** @brief The camera a fraction @p t of the way from @p a to @p b.

The camera centre (position(), not tvec) moves on the straight segment, the orientation camera_R_world turns by
slerp(), and fx, fy, cx, cy are linear; tvec is recomputed from the centre and the rotation. Interpolating tvec
directly would swing the centre off the segment whenever the camera turns (a panning broadcast camera).
@param a camera at t = 0 (finite fields, fx, fy > 0)
@param b camera at t = 1 (finite fields, fx, fy > 0)
@param t the parameter, in [0, 1]
*/
CV_EXPORTS PinholeCamera interpolateCamera(const PinholeCamera& a, const PinholeCamera& b, double t);

/** @brief The body pose a fraction @p t of the way from @p a to @p b (paper section 2).

The root position is linear; the root orientation and every local joint rotation parent_R_joint are slerp()ed.
No constraint is applied: the interpolator puts the result back into the joint limits and above the floor
(ConstrainedIKSkeleton::enforceConstraints). An empty `rotations` is the rest pose.
@param a pose at t = 0 (finite root position, JOINT_COUNT non-zero quaternions or none)
@param b pose at t = 1 (same requirements)
@param t the parameter, in [0, 1]
@return a pose with JOINT_COUNT unit quaternions
*/
CV_EXPORTS BodyPose interpolatePose(const BodyPose& a, const BodyPose& b, double t);

//! @}
//! @}

}  // namespace sportpose
}  // namespace cv

#endif
