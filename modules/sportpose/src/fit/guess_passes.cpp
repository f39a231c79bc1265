// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "precomp.hpp"
#include "fit/guess_passes.hpp"
#include "fit/player_guesses.hpp"

namespace cv {
namespace sportpose {
namespace detail {

namespace {

bool sameGuesses(const ScenePlayer& a, const ScenePlayer& b)
{
    for (size_t k = 0; k < a.keyframes.size(); ++k)
        if (a.keyframes[k].contacts != b.keyframes[k].contacts ||
            a.keyframes[k].depth_hints != b.keyframes[k].depth_hints)
            return false;
    return true;
}

// Whether every key-frame that failed in @p next failed in @p kept too.
bool failsNoMore(const PlayerFit& kept, const PlayerFit& next)
{
    std::vector<int> failed_kept = kept.failed_keyframes, failed_next = next.failed_keyframes;
    std::sort(failed_kept.begin(), failed_kept.end());
    std::sort(failed_next.begin(), failed_next.end());
    return std::includes(failed_kept.begin(), failed_kept.end(), failed_next.begin(), failed_next.end());
}

}  // namespace

PlayerFit fitWithGuesses(const FitContext& ctx, const ScenePlayer& player, const KeyframeCameras& cameras,
                         const FitMarks& fit)
{
    const bool guess_contacts = ctx.params.infer_contacts && !hasFloorContact(player);
    const bool guess_hints = !ctx.pose_prior.empty() && ctx.tuning.pose_prior_hints && opensToPriorHints(player);
    if (!guess_contacts && !guess_hints)
        return fit(player, nullptr, false);
    const std::vector<PinholeCamera> kf_cameras = keyframeCamerasOf(player, cameras);
    auto guessedFrom = [&](const PlayerFit& f) {
        ScenePlayer guessed = player;
        if (guess_contacts)
            guessed = withInferredContacts(guessed, f, ctx.tuning.inferred_contact_band);
        if (guess_hints)
            guessed = withPriorHints(guessed, f, kf_cameras, *ctx.pose_prior, ctx.tuning.pose_prior_hint_margin);
        return guessed;
    };
    const bool first = ctx.tuning.guess_passes > 0;
    PlayerFit kept = fit(player, nullptr, first);
    bool kept_first = first && ctx.tuning.quick_first_fit;  // the kept fit is the quick first one
    ScenePlayer last = player;  // the marks the kept fit was made with
    for (int pass = 0; pass < ctx.tuning.guess_passes; ++pass)
    {
        ScenePlayer guessed = guessedFrom(kept);
        if (sameGuesses(guessed, last))
            break;  // the same marks would give the same fit
        PlayerFit next;
        try
        {
            next = fit(guessed, &player, false);
        }
        catch (const cv::Exception&)
        {
            break;  // marks the user never made must not fail a scene that solves without them
        }
        // A guess that fails a key-frame the kept fit solved is not kept. It is kept however much worse it explains
        // the marks: a player 0.3 m in the air, marked exactly, fits a fraction of a pixel off without contacts and
        // a pixel with them on the floor, but its depth without them is tens of metres off and with them about one.
        if (!failsNoMore(kept, next))
            break;
        kept = std::move(next);
        kept_first = false;
        last = std::move(guessed);
    }
    // No guess was kept (none made, or one that failed a key-frame): the marks as they are, fitted whole.
    if (kept_first)
        kept = fit(player, nullptr, false);
    return kept;
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
