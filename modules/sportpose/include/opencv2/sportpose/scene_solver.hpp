// This file is part of sportpose, a module in the style of OpenCV contrib.
#ifndef OPENCV_SPORTPOSE_SCENE_SOLVER_HPP
#define OPENCV_SPORTPOSE_SCENE_SOLVER_HPP

#include <opencv2/core.hpp>

#include "opencv2/sportpose/keyframe_cameras.hpp"
#include "opencv2/sportpose/player_fitter.hpp"
#include "opencv2/sportpose/reconstruction.hpp"
#include "opencv2/sportpose/scene.hpp"

namespace cv {
namespace sportpose {

//! @addtogroup sportpose
//! @{

/** @brief Solves a whole scene: the key-frame cameras, every player and every ball (what `sportpose fit` does).

The cameras come from solveKeyframeCameras(); floor key-frames that cannot be calibrated are listed in
Reconstruction::failed_camera_keyframes and the others kept. Every player is fitted on its own with PlayerFitter
(@cite Unzueta2014, section 3.3); a player none of whose key-frames can be solved is kept, with no frames, every
key-frame listed in ReconstructionPlayer::failed_keyframes and the reason of each in `failures`. A ball key-frame
is placed with ballPosition() and the camera nearest in time; one whose ray misses the floor is left out and
listed in ReconstructionBall::failed_keyframes. `world_corners` are set when the scene has a floor rectangle.

Every list then holds one entry per frame of Scene::frame_range, in frame order (doc/formats.md), filled from the
key-frames of its own track by KeyframeInterpolator (Scene::interpolation: linear by default, @cite Unzueta2014
section 2, or smooth): key-frames are marked
`keyframe`, frames between them are interpolated and, before the first or after the last key-frame of a track,
hold its end value. A player with no solved key-frame has no frames. Key-frames outside Scene::frame_range take
part in the solve (a camera, the body dimensions, the interpolation) but are not listed, nor are their failures.

@param scene a validated scene (readScene())
@param params the options of the player fit
@return the reconstruction. Throws cv::Exception with code ERROR_UNSOLVABLE_GEOMETRY when no camera can be had
or when not a single player key-frame nor ball key-frame can be solved; other codes for malformed input.
*/
CV_EXPORTS_W Reconstruction reconstructScene(const Scene& scene,
                                             const PlayerFitter::Params& params = PlayerFitter::Params());

/** @overload
@param scene a validated scene (readScene())
@param fitter the player fitter, with every setting (PlayerFitter's Algorithm::read()) */
CV_EXPORTS_W Reconstruction reconstructScene(const Scene& scene, const Ptr<PlayerFitter>& fitter);

/** @brief Solves a scene with cameras already had: reconstructScene() with @p cameras instead of
solveKeyframeCameras(), e.g. the cameras trackFloor() tracked from the scene's video. Every frame's camera is
`cameras.at(frame)`, and the reconstruction says per frame how it was had (CameraSource) and, for a tracked
camera, the tracking's residual.
@param scene a validated scene (readScene())
@param cameras the cameras of the scene (solveKeyframeCameras(), possibly with `tracked` cameras)
@param params the options of the player fit */
CV_EXPORTS_AS(reconstructSceneWithCameras) Reconstruction reconstructScene(
    const Scene& scene, const KeyframeCameras& cameras, const PlayerFitter::Params& params = PlayerFitter::Params());

/** @overload
@param scene a validated scene (readScene())
@param cameras the cameras of the scene (solveKeyframeCameras(), possibly with `tracked` cameras)
@param fitter the player fitter, with every setting (PlayerFitter's Algorithm::read()) */
CV_EXPORTS_AS(reconstructSceneWithCamerasAndFitter) Reconstruction reconstructScene(
    const Scene& scene, const KeyframeCameras& cameras, const Ptr<PlayerFitter>& fitter);

//! @}

}  // namespace sportpose
}  // namespace cv

#endif
