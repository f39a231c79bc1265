// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: what automatic mode guesses of a player's marks from a fit of them (PlayerFitter::Params::infer_contacts,
// pose_prior_hints): the floor contacts and the arms' depth hints that the user did not give.
#ifndef OPENCV_SPORTPOSE_PLAYER_GUESSES_HPP
#define OPENCV_SPORTPOSE_PLAYER_GUESSES_HPP

#include <vector>

#include "opencv2/sportpose/camera.hpp"
#include "opencv2/sportpose/player_fitter.hpp"
#include "opencv2/sportpose/pose_prior.hpp"
#include "opencv2/sportpose/scene.hpp"

namespace cv {
namespace sportpose {
namespace detail {

//! True when any key-frame of @p player holds a joint on the floor.
bool hasFloorContact(const ScenePlayer& player);

/** @p player with floor contacts guessed from @p fit, a fit of it (Params::infer_contacts; its key-frames in the
player's order): at each solved key-frame the lower of the marked ankles, and the other where it is within @p band
of that height. The fit's depth is what the guess is for, so its heights are off, but mostly by a common shift
along the line of sight: which ankle is the lower is seen far better than how high it is. A key-frame whose
unmarked ankle is the lower by more than @p band gets none: the foot on the floor is hidden, and the one seen may
be lifted. */
ScenePlayer withInferredContacts(const ScenePlayer& player, const PlayerFit& fit, double band);

//! Whether withPriorHints() may give @p player a hint: an arm joint marked, not a contact, on a key-frame where the
//! user marked no depth.
bool opensToPriorHints(const ScenePlayer& player);

/** @p player with depth hints guessed by @p prior from @p fit, a fit of it (Params::pose_prior_hints; key-frames in
the player's order, @p cameras theirs). On a solved key-frame where the user marked no depth (no hint and no
same-depth mark on any joint: what a user who marks depths leaves open is too near level to call, and a guessed side
would push it off by the hint's margin), an arm joint is put on either side of its parent's point of its ray (each
limb's middle joint first, its end from the middle's side) and the prior judges the limb so placed; a side the prior
prefers by more than @p margin nats becomes the joint's hint. The sides are probed where the bone reaches the ray, but
at least 0.3 of its length from the ray's point nearest the parent: where the bone does not reach (a fit's bone is a
little short, the body being estimated), its two roots meet at that point, so the choice of roots sees no sides, and
the whole-body refinement slides the joint to whichever side it starts nearer; a hint holds it on its side. A
contact's joint stays where the fit has it. */
ScenePlayer withPriorHints(const ScenePlayer& player, const PlayerFit& fit, const std::vector<PinholeCamera>& cameras,
                           const PosePrior& prior, double margin);

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
