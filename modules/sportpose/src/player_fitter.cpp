// This file is part of sportpose, a module in the style of OpenCV contrib.
// The multibody fit of one player (paper section 3.3): the list of its stages, each in its own file under fit/.
#include "precomp.hpp"
#include "fit/body_fit.hpp"
#include "fit/keyframe_parallel.hpp"
#include "fit/body_passes.hpp"
#include "fit/guess_passes.hpp"
#include "fit/keyframe_solve.hpp"
#include "fit/limb_side_choice.hpp"
#include "fit/player_marks.hpp"
#include "fit/root_choice.hpp"
#include "fit/sequence_refinement.hpp"
#include "fit/spike_repair.hpp"
#include "fit/stature_search.hpp"
#include "fit/trunk_branches.hpp"

#include <memory>

#include "opencv2/sportpose/player_fitter.hpp"

namespace cv {
namespace sportpose {

namespace {

using namespace detail;

// Iterations of the refinement of one key-frame with a known body (fitKeyframe(): the annotator's live fit, whose
// whole round trip is to stay under 100 ms): a few take most of the gain.
const int kKeyframeIterations = 15;

void noneSolved(const ScenePlayer& player, const std::vector<PlayerKeyframeFit>& fits, const char* how)
{
    const std::string why = fits.empty() ? "no key-frames" : fits[0].failure;
    CV_Error_(ERROR_UNSOLVABLE_GEOMETRY, ("player \"%s\": no key-frame could be solved%s (key-frame %d: %s)",
                                         player.id.c_str(), how, fits.empty() ? -1 : fits[0].frame, why.c_str()));
}

// Every solved key-frame solved again by the sequence with the fitted body, its trunk branch and limb roots kept.
void solveWithBody(const FitContext& ctx, const ScenePlayer& player, const std::vector<PinholeCamera>& cameras,
                   const std::vector<KeyframeChoices>& choices, PlayerFit& out)
{
    const std::vector<double> at = ctx.standDistances(player, cameras, out.body);
    forEachKeyframe(player.keyframes.size(), [&](size_t k) {
        if (out.keyframes[k].ok)
            out.keyframes[k] = solveKeyframe(ctx, player.keyframes[k], cameras[k], out.body, out.keyframes[k].pose,
                                             &choices[k], nullptr, nullptr, at[k]);
    });
    if (solvedInTimeOrder(player, out.keyframes).empty())
        noneSolved(player, out.keyframes, " with the fitted body");
}

class PlayerFitterImpl CV_FINAL : public PlayerFitter
{
public:
    PlayerFitterImpl(const Params& params, const FitTuning& tuning, const JointLimits& limits)
    {
        configure(params, tuning, limits);
    }

    Params getParams() const CV_OVERRIDE { return ctx_->params; }
    void setParams(const Params& p) CV_OVERRIDE { configure(p, ctx_->tuning, ctx_->limits); }

    void write(FileStorage& fs) const CV_OVERRIDE
    {
        writeFormat(fs);
        fs << "params" << "{";
        ctx_->params.write(fs);
        fs << "}" << "tuning" << "{";
        ctx_->tuning.write(fs);
        fs << "}";
    }

    void read(const FileNode& node) CV_OVERRIDE
    {
        Params params = ctx_->params;
        FitTuning tuning = ctx_->tuning;
        if (!node["params"].empty())
            params.read(node["params"]);
        tuning.read(node["tuning"]);
        configure(params, tuning, ctx_->limits);
    }

    String getDefaultName() const CV_OVERRIDE { return "sportpose.PlayerFitter"; }

    PlayerKeyframeFit fitKeyframe(const ScenePlayerKeyframe& keyframe, const PinholeCamera& camera,
                                  const BodyDimensions& body, const BodyPose& initial) const CV_OVERRIDE
    {
        checkKeyframeMarks(keyframe, "key-frame " + std::to_string(keyframe.frame));
        std::vector<PlayerKeyframeFit> fits = {solveKeyframe(*ctx_, keyframe, camera, body, initial, nullptr, nullptr)};
        if (ctx_->params.refine_whole_body)
        {
            BodyDimensions held = body;
            refineSequence(*ctx_, {&keyframe}, {camera}, fits, held, heldBody(body, ctx_->tuning.proportion_sigma),
                           false, 0, nullptr, kKeyframeIterations);
        }
        return fits[0];
    }

    PlayerFit fit(const ScenePlayer& player, const KeyframeCameras& cameras) const CV_OVERRIDE
    {
        checkPlayerMarks(player);
        CV_Assert(!cameras.cameras.empty());
        return fitWithGuesses(*ctx_, player, cameras,
                              [&](const ScenePlayer& marks, const ScenePlayer* told, bool first) {
                                  return fitAsMarked(marks, cameras, told, first && ctx_->tuning.quick_first_fit);
                              });
    }

private:
    void configure(const Params& params, const FitTuning& tuning, const JointLimits& limits)
    {
        checkFitterParams(params);
        tuning.check();
        ctx_ = std::make_shared<const FitContext>(params, tuning, limits);
    }

    // The player as marked (with what fitWithGuesses() guessed, @p told the player as the user marked it, or null);
    // @p quick: without the body's second passes (a fit that only tells which ankle is lower).
    PlayerFit fitAsMarked(const ScenePlayer& player, const KeyframeCameras& cameras, const ScenePlayer* told,
                          bool quick = false) const;

    std::shared_ptr<const FitContext> ctx_;
};

PlayerFit PlayerFitterImpl::fitAsMarked(const ScenePlayer& player, const KeyframeCameras& cameras,
                                        const ScenePlayer* told, bool quick) const
{
    const FitContext& ctx = *ctx_;
    const bool refine = ctx.params.refine_whole_body, fit_body = ctx.params.fit_body;
    const StaturePrior prior = ctx.staturePrior(player);
    const std::vector<PinholeCamera> kf_cameras = keyframeCamerasOf(player, cameras);
    PlayerFit out;
    out.id = player.id;

    // 1. Where the body starts: a given stature is held by the priors, but the table's proportions at it can
    //    misplace the trunk; the stature at which the table explains the marks is the start.
    out.body = BodyDimensions(fit_body ? searchStature(ctx, player, kf_cameras, prior.stature) : prior.stature);

    // 2. Every key-frame by the paper's sequence, each starting where the last solved one ended: trunk branch,
    //    limb roots, and the key-frames that cannot be solved at all.
    std::vector<KeyframeChoices> choices(player.keyframes.size());
    const std::vector<double> stand = ctx.standDistances(player, kf_cameras, out.body);
    BodyPose previous;
    for (size_t k = 0; k < player.keyframes.size(); ++k)
    {
        out.keyframes.push_back(solveKeyframe(ctx, player.keyframes[k], kf_cameras[k], out.body, previous,
                                              nullptr, &choices[k], nullptr, stand[k]));
        if (out.keyframes.back().ok)
            previous = out.keyframes.back().pose;
    }
    if (solvedInTimeOrder(player, out.keyframes).empty())
        noneSolved(player, out.keyframes, "");

    // 3. The choices the image leaves open, made over the whole body and over time.
    chooseTrunkBranches(ctx, player, kf_cameras, out.body, prior, out.keyframes, choices);
    chooseRootsOverTime(ctx, player, kf_cameras, out.body, out.keyframes, choices);

    // 4. The body and every pose together (or, the paper's path, the body by LM around the sequence).
    const std::vector<const ScenePlayerKeyframe*> kfs = keyframesOf(player);
    if (refine && fit_body && prior.given)
    {
        // A given stature holds the body's size within 1 %, so only its proportions are left to fit: the paper's LM
        // finds them for the sequence's solve itself, and the refinement starts on poses solved with them.
        out.body = fitBodyAroundSequence(ctx, player, kf_cameras, out.keyframes, choices, out.body,
                                         ctx.tuning.body_iterations);
        solveWithBody(ctx, player, kf_cameras, choices, out);
        refineSequence(ctx, kfs, kf_cameras, out.keyframes, out.body, prior, true, cameras.fps, told);
    }
    else if (refine)
    {
        const bool again =
            fit_body && ctx.tuning.body_passes > 0 && solvedInTimeOrder(player, out.keyframes).size() > 1;
        refineSequence(ctx, kfs, kf_cameras, out.keyframes, out.body, prior, fit_body, cameras.fps, told, 0,
                       again || quick);
        if (!quick)
            solveAgainWithBody(ctx, player, kf_cameras, choices, out, prior, cameras.fps, told);
    }
    else if (fit_body)
    {
        out.body = fitBodyAroundSequence(ctx, player, kf_cameras, out.keyframes, choices, out.body,
                                         ctx.tuning.body_iterations);
        solveWithBody(ctx, player, kf_cameras, choices, out);
    }

    // 5. Repairs of single key-frames the sequence's refinement leaves on the wrong side of an ambiguity.
    if (refine)
    {
        repairTrunkSpikes(ctx, player, kf_cameras, out, prior);
        chooseLimbSides(ctx, player, kf_cameras, out, prior, told);
    }
    for (const PlayerKeyframeFit& f : out.keyframes)
        if (!f.ok)
            out.failed_keyframes.push_back(f.frame);
    return out;
}

}  // namespace

Ptr<PlayerFitter> PlayerFitter::create(const PlayerFitter::Params& params, const JointLimits& limits)
{
    return makePtr<PlayerFitterImpl>(params, FitTuning(), limits);
}

namespace detail {

Ptr<PlayerFitter> createPlayerFitter(const PlayerFitter::Params& params, const FitTuning& tuning,
                                     const JointLimits& limits)
{
    return makePtr<PlayerFitterImpl>(params, tuning, limits);
}

}  // namespace detail

}  // namespace sportpose
}  // namespace cv
