// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: what the fit guesses where the user marked nothing (floor contacts, the pose prior's hints), each pass
// guessed from the latest fit.
#ifndef OPENCV_SPORTPOSE_FIT_GUESS_PASSES_HPP
#define OPENCV_SPORTPOSE_FIT_GUESS_PASSES_HPP

#include <functional>

#include "fit/fit_context.hpp"

namespace cv {
namespace sportpose {
namespace detail {

/** A fit of a player's marks, and of the player as the user marked them where the marks carry guesses (or null);
@p first: the fit the first guesses are made from, which only has to tell which ankle is lower. */
using FitMarks = std::function<PlayerFit(const ScenePlayer& marks, const ScenePlayer* told, bool first)>;

/** A player with no floor contact marked (Params::infer_contacts) is taken to stand on the floor: after a first fit,
each key-frame's lower marked ankle, and the other within FitTuning::inferred_contact_band of its height, become
contacts (withInferredContacts()); with a pose prior (FitTuning::pose_prior_hints) the arms' joints the user left
open get the hint of the side the prior prefers (withPriorHints()). The player is fitted again with the guesses and
the user's marks, and the guesses made again from that fit, which stands on its contacts, FitTuning::guess_passes
times at most; it stops where the guesses repeat or a key-frame the kept fit solved fails. Without a contact nothing
pins a player's depth under a telephoto lens but its apparent size. Where there are guesses to make, the first fit is
made as a first one (FitMarks), without the body's second passes (FitTuning::quick_first_fit); where no guess is
kept, the marks are fitted again whole. */
PlayerFit fitWithGuesses(const FitContext& ctx, const ScenePlayer& player, const KeyframeCameras& cameras,
                         const FitMarks& fit);

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
