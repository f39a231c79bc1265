// This file is part of sportpose, a module in the style of OpenCV contrib.
#ifndef OPENCV_SPORTPOSE_HPP
#define OPENCV_SPORTPOSE_HPP

#include "opencv2/sportpose/errors.hpp"
#include "opencv2/sportpose/camera.hpp"
#include "opencv2/sportpose/floor_features.hpp"
#include "opencv2/sportpose/floor_calibrator.hpp"
#include "opencv2/sportpose/body_model.hpp"
#include "opencv2/sportpose/joint_limits.hpp"
#include "opencv2/sportpose/skeleton.hpp"
#include "opencv2/sportpose/interpolation.hpp"
#include "opencv2/sportpose/keyframe_interpolator.hpp"
#include "opencv2/sportpose/bvh.hpp"
#include "opencv2/sportpose/scene.hpp"
#include "opencv2/sportpose/keyframe_cameras.hpp"
#include "opencv2/sportpose/floor_tracking.hpp"
#include "opencv2/sportpose/interlacing.hpp"
#include "opencv2/sportpose/ball.hpp"
#include "opencv2/sportpose/trunk_fitter.hpp"
#include "opencv2/sportpose/pose_prior.hpp"
#include "opencv2/sportpose/player_fitter.hpp"
#include "opencv2/sportpose/reconstruction.hpp"
#include "opencv2/sportpose/reconstruction_io.hpp"
#include "opencv2/sportpose/scene_solver.hpp"
#include "opencv2/sportpose/evaluation.hpp"
#include "opencv2/sportpose/keypoint_propagation.hpp"

/**
@defgroup sportpose 3D posing of sports players from uncalibrated monocular footage

This module recovers the 3D motion of sports players from old, uncalibrated, single-camera TV footage and
photos, following the viewpoint-dependent posing method of @cite Unzueta2014. A user marks, on a few key-frames,
the four image corners of a floor rectangle of known size and the 2D key-points of each player; from these the
module calibrates the camera, fits a constrained kinematic body model to every player and fills the frames in
between.

Conventions (the same in every class and file):
- units are metres, seconds and pixels; angles are radians;
- the world frame is right-handed with **Z up**; the floor is the plane Z = 0 and players stand at Z >= 0;
- cameras are OpenCV pinholes without distortion: \f$x_{cam} = R X_{world} + t\f$;
- quaternions are written [w, x, y, z].

The main classes:
- cv::sportpose::FloorCalibrator — camera from the image of a floor rectangle (paper section 3.2);
- cv::sportpose::ConstrainedIKSkeleton — the body model, joint limits and the sequential constrained IK driven by
  the 14 posing features (paper section 3.1);
- cv::sportpose::TrunkEPnPFitter and cv::sportpose::PlayerFitter — the multibody fit of a player over its
  key-frames, body dimensions included (paper section 3.3);
- cv::sportpose::KeyframeInterpolator — every frame between key-frames: positions linear and rotations SLERP
  (paper section 2) or C1 Catmull–Rom and squad, the kinematic constraints re-applied;
- cv::sportpose::readBvh() and cv::sportpose::bvhPosingFeatures() — motion capture in, the 14 features out;
- cv::sportpose::propagateKeypoints() — marks carried from a key-frame to other frames by optical flow, the
  proposals `sportpose propose` and the annotator offer;
- cv::sportpose::readScene() — what a user marked, validated; cv::sportpose::reconstructScene() — the whole solve
  of a scene (what `sportpose fit` runs), written and read by cv::sportpose::writeReconstruction() and
  cv::sportpose::readReconstruction().
*/

#endif
