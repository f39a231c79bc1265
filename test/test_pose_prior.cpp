// This file is part of sportpose. Tests of the limbs' pose prior (PosePrior) on the trimmed CMU clips of
// test/data/bvh: trained on one subject, judged on another.
#include <gtest/gtest.h>

#include <cstdio>
#include <iostream>
#include <random>
#include <string>
#include <unistd.h>

#include <opencv2/sportpose/bvh.hpp>
#include <opencv2/sportpose/player_fitter.hpp>
#include <opencv2/sportpose/pose_prior.hpp>

#include "fit/player_guesses.hpp"
#include "synthetic_players.hpp"
#include "test_budget.hpp"
#include "test_paths.hpp"

using namespace cv;
using namespace cv::sportpose;
using namespace sportpose_test;

namespace {

const int kEnds[4] = {FEATURE_L_WRIST, FEATURE_R_WRIST, FEATURE_L_ANKLE, FEATURE_R_ANKLE};
const int kMids[4] = {FEATURE_L_ELBOW, FEATURE_R_ELBOW, FEATURE_L_KNEE, FEATURE_R_KNEE};
const int kRoots[4] = {FEATURE_L_SHOULDER, FEATURE_R_SHOULDER, FEATURE_L_HIP, FEATURE_R_HIP};

std::vector<std::vector<Vec3d> > clipPoses(const std::string& name)
{
    return bvhClipFeatures(readBvh(testDataDir() + "/bvh/" + name));
}

// CMU 13_32 (subject 13), every frame: 100 poses.
Ptr<PosePrior> trainedOnSubject13(int components = 4)
{
    static const std::vector<std::vector<Vec3d> > poses = clipPoses("13_32_first100.bvh");
    Ptr<PosePrior> prior = PosePrior::create(components);
    prior->train(poses);
    return prior;
}

// The other point of the ray from `eye` through `joint` at the same distance from `parent`: the mirror image a
// single view cannot tell from the joint.
Vec3d mirrorImage(const Vec3d& eye, const Vec3d& joint, const Vec3d& parent)
{
    const Vec3d d = normalize(joint - eye);
    return eye + (2 * d.dot(parent - eye) - d.dot(joint - eye)) * d;
}

}  // namespace

TEST(Sportpose_PosePrior, realLimbsCostLessThanTheirMirrorImagesOnAnotherSubject)
{
    // Trained on subject 13 (13_32), judged on the golf swing (another subject, another motion), seen from eight
    // directions 30 m off: each limb against its mirror images (the elbow or knee flipped, with the wrist or ankle
    // on either root from it; the end alone flipped), where they are more than 15 cm from the truth.
    const Ptr<PosePrior> prior = trainedOnSubject13();
    const std::vector<std::vector<Vec3d> > golf = clipPoses("cmuGolf_first40.bvh");
    int pairs = 0, truth_cheaper = 0;
    for (const std::vector<Vec3d>& f : golf)
        for (int azimuth = 0; azimuth < 360; azimuth += 45)
        {
            const double a = azimuth * CV_PI / 180;
            const Vec3d eye = f[FEATURE_PELVIS] + Vec3d(30 * std::cos(a), 30 * std::sin(a), 8);
            for (int l = 0; l < 4; ++l)
            {
                const double truth_cost = prior->limbCost(kEnds[l], f);
                EXPECT_GE(truth_cost, 0.0);
                std::vector<std::vector<Vec3d> > mirrors(2, f);
                mirrors[0][kEnds[l]] = mirrorImage(eye, f[kEnds[l]], f[kMids[l]]);
                mirrors[1][kMids[l]] = mirrorImage(eye, f[kMids[l]], f[kRoots[l]]);
                // The end at the lower's length from the flipped middle joint, on its own ray (the nearer root).
                const Vec3d d = normalize(f[kEnds[l]] - eye), m = mirrors[1][kMids[l]];
                const double lower = norm(f[kEnds[l]] - f[kMids[l]]), b = d.dot(m - eye);
                const double disc = std::max(b * b - (norm(m - eye) * norm(m - eye) - lower * lower), 0.0);
                mirrors.push_back(mirrors[1]);
                mirrors[1][kEnds[l]] = eye + (b - std::sqrt(disc)) * d;
                mirrors[2][kEnds[l]] = eye + (b + std::sqrt(disc)) * d;
                for (const std::vector<Vec3d>& m2 : mirrors)
                {
                    if (norm(m2[kMids[l]] - f[kMids[l]]) + norm(m2[kEnds[l]] - f[kEnds[l]]) < 0.15)
                        continue;
                    ++pairs;
                    truth_cheaper += truth_cost < prior->limbCost(kEnds[l], m2);
                }
            }
        }
    ASSERT_GT(pairs, 500);
    const double share = double(truth_cheaper) / pairs;
    std::cout << "truth cheaper than its mirror image in " << truth_cheaper << " of " << pairs << " pairs\n";
    // Measured 0.82 (2387 of 2921), from 100 frames of one motion; a prior that knew nothing would give about half.
    EXPECT_GT(share, 0.72);
}

TEST(Sportpose_PosePrior, savedAndReadItGivesTheSameCosts)
{
    const Ptr<PosePrior> prior = trainedOnSubject13();
    const std::string path = "/tmp/sportpose_pose_prior_" + std::to_string(::getpid()) + ".yml.gz";
    prior->save(path);
    const Ptr<PosePrior> read = Algorithm::load<PosePrior>(path);
    std::remove(path.c_str());
    ASSERT_FALSE(read.empty());
    EXPECT_TRUE(read->isTrained());
    EXPECT_EQ(read->getComponents(), 4);
    EXPECT_EQ(read->getTrainingPoses(), 100);
    for (const std::vector<Vec3d>& f : clipPoses("cmuGolf_first40.bvh"))
        for (int end : kEnds)
            EXPECT_NEAR(read->limbCost(end, f), prior->limbCost(end, f), 1e-9);
}

TEST(Sportpose_PosePrior, trainingIsDeterministicAndLeavesTheGlobalGeneratorAlone)
{
    const uint64 state = theRNG().state;
    const Ptr<PosePrior> a = trainedOnSubject13(), b = trainedOnSubject13();
    EXPECT_EQ(theRNG().state, state);
    for (const std::vector<Vec3d>& f : clipPoses("cmuGolf_first40.bvh"))
        for (int end : kEnds)
            EXPECT_EQ(a->limbCost(end, f), b->limbCost(end, f));
}

TEST(Sportpose_PosePrior, costsAreBoundedForAnyLimb)
{
    // Limbs no body takes (random directions, a wrist behind the head) cost at most the cap, never NaN.
    const Ptr<PosePrior> prior = trainedOnSubject13();
    const std::vector<std::vector<Vec3d> > poses = clipPoses("13_32_first100.bvh");
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-1, 1);
    double largest = 0;
    for (int trial = 0; trial < 200; ++trial)
    {
        std::vector<Vec3d> f = poses[trial % poses.size()];
        const int l = trial % 4;
        f[kMids[l]] = f[kRoots[l]] + 0.3 * Vec3d(u(rng), u(rng), u(rng));
        f[kEnds[l]] = f[kMids[l]] + 0.3 * Vec3d(u(rng), u(rng), u(rng));
        const double c = prior->limbCost(kEnds[l], f);
        // This narrow training set's own tail is short of 30 nats: the cap is 30.
        ASSERT_TRUE(c >= 0 && c <= 30 + 1e-9) << c;
        largest = std::max(largest, c);
    }
    std::vector<Vec3d> f = poses[0];
    f[FEATURE_R_ELBOW] = f[FEATURE_R_SHOULDER];  // a segment of no length: nothing to judge
    EXPECT_EQ(prior->limbCost(FEATURE_R_WRIST, f), 0.0);
    f = poses[0];
    f[FEATURE_R_WRIST] = Vec3d(std::nan(""), 0, 0);
    EXPECT_EQ(prior->limbCost(FEATURE_R_WRIST, f), 0.0);
    // The cap is reached by far-off limbs.
    EXPECT_NEAR(largest, 30.0, 1e-9);
}

TEST(Sportpose_PosePrior, badInputIsRefusedWithAnError)
{
    EXPECT_THROW(PosePrior::create(0), cv::Exception);
    EXPECT_THROW(PosePrior::create(65), cv::Exception);
    const std::vector<std::vector<Vec3d> > poses = clipPoses("13_32_first100.bvh");
    Ptr<PosePrior> prior = PosePrior::create(8);
    EXPECT_THROW(prior->train(poses), cv::Exception);  // 100 poses for 8 components: fewer than 20 per component
    EXPECT_FALSE(prior->isTrained());
    EXPECT_THROW(prior->limbCost(FEATURE_R_WRIST, poses[0]), cv::Exception);  // untrained
    prior = PosePrior::create(2);
    std::vector<std::vector<Vec3d> > bad = poses;
    bad[7].pop_back();
    EXPECT_THROW(prior->train(bad), cv::Exception);
    bad = poses;
    bad[7][FEATURE_L_KNEE][2] = std::nan("");
    EXPECT_THROW(prior->train(bad), cv::Exception);
    bad = poses;
    bad[7][FEATURE_L_KNEE] = bad[7][FEATURE_L_HIP];
    EXPECT_THROW(prior->train(bad), cv::Exception);
    EXPECT_FALSE(prior->isTrained());
    prior->train(poses);
    EXPECT_THROW(prior->limbCost(FEATURE_HEAD, poses[0]), cv::Exception);
    EXPECT_THROW(prior->limbCost(FEATURE_R_WRIST, std::vector<Vec3d>(3)), cv::Exception);
    // A file that is not a prior reads as none.
    const std::string path = "/tmp/sportpose_not_a_prior_" + std::to_string(::getpid()) + ".yml";
    {
        FileStorage fs(path, FileStorage::WRITE);
        fs << "sportpose_PosePrior" << "{" << "components" << 3 << "}";
    }
    EXPECT_THROW(Algorithm::load<PosePrior>(path), cv::Exception);
    std::remove(path.c_str());
}

namespace {

// The limbs' error of a fit, root-relative (each limb's middle and end joints from its root), mean over the limbs.
double limbError(const std::vector<Vec3d>& fitted, const std::vector<Vec3d>& truth)
{
    double sum = 0;
    for (int l = 0; l < 4; ++l)
        for (int j : {kMids[l], kEnds[l]})
            sum += norm((fitted[j] - fitted[kRoots[l]]) - (truth[j] - truth[kRoots[l]]));
    return sum / 8;
}

// `poses` with each limb's joints swapped for their mirror images seen from `eye`: the middle joint about its
// root's point of its ray, the end on its ray at the lower segment's length from there, the root away from the truth.
std::vector<Vec3d> mirrored(const std::vector<Vec3d>& f, const Vec3d& eye)
{
    std::vector<Vec3d> m = f;
    for (int l = 0; l < 4; ++l)
    {
        m[kMids[l]] = mirrorImage(eye, f[kMids[l]], f[kRoots[l]]);
        const Vec3d d = normalize(f[kEnds[l]] - eye);
        const double lower = norm(f[kEnds[l]] - f[kMids[l]]), b = d.dot(m[kMids[l]] - eye);
        const double disc = std::max(b * b - (norm(m[kMids[l]] - eye) * norm(m[kMids[l]] - eye) - lower * lower), 0.0);
        const Vec3d near = eye + (b - std::sqrt(disc)) * d, far = eye + (b + std::sqrt(disc)) * d;
        m[kEnds[l]] = norm(near - f[kEnds[l]]) > norm(far - f[kEnds[l]]) ? near : far;
    }
    return m;
}

// Two priors, each trained on `poses` jittered by 2 cm (30 copies each): one on the poses as they are, one on their
// limbs' mirror images seen from `eye`.
void trainPriors(const std::vector<BodyPose>& poses, const BodyDimensions& body, const Vec3d& eye, int components,
                 std::mt19937& rng, Ptr<PosePrior>& knows, Ptr<PosePrior>& misleads)
{
    std::normal_distribution<double> jitter(0, 0.02);
    std::vector<std::vector<Vec3d> > as_they_are, as_mirrored;
    for (const BodyPose& pose : poses)
        for (int copy = 0; copy < 30; ++copy)
        {
            std::vector<Vec3d> f = posingFeatures(body, pose);
            for (Vec3d& x : f)
                x += Vec3d(jitter(rng), jitter(rng), jitter(rng));
            as_they_are.push_back(f);
            as_mirrored.push_back(mirrored(f, eye));
        }
    knows = PosePrior::create(components);
    misleads = PosePrior::create(components);
    knows->train(as_they_are);
    misleads->train(as_mirrored);
}

// Six key-frames 0.2 s apart of a player moving 0.3 m along x between them, marked with 0.5 px of noise and without
// hints by one camera that sees the player 250 px tall. @p one_pose: the first key-frame's pose glides over the
// floor (the fitter's priors on motion between key-frames hold, and only the limbs' sides differ between fits);
// else every key-frame has a pose of its own.
struct GlidingPlayer
{
    ScenePlayer player;
    std::vector<BodyPose> poses;
    PinholeCamera camera;
    KeyframeCameras cameras;
};

GlidingPlayer glidingPlayer(const BodyDimensions& body, bool one_pose, std::mt19937& rng)
{
    const JointLimits limits;
    GlidingPlayer g;
    g.player.id = "p";
    for (int k = 0; k < 6; ++k)
    {
        g.poses.push_back(k == 0 || !one_pose ? rigidTrunkPose(body, limits, rng, 0.4, 5 * CV_PI / 180) : g.poses[0]);
        if (k > 0)
            g.poses[k].root_position = g.poses[0].root_position + Vec3d(0.3 * k, 0, 0);
        standOnFloor(body, g.poses[k]);
        if (k == 0)
            g.camera = cameraOnPlayer(g.poses[0].root_position, body.stature(), 250, rng);
        g.player.keyframes.push_back(markPlayer(body, g.poses[k], g.camera, 5 * k, 0.5, 1e9, 0.03, rng));
    }
    KeyframeCamera kc;
    kc.camera = g.camera;
    g.cameras.cameras.push_back(kc);
    return g;
}

}  // namespace

TEST(Sportpose_PosePrior, steersTheFittersChoiceOfMirrorImages)
{
    // Key-frames without hints or contacts, each solved alone with the body known: the fitter picks each limb's
    // roots by the joint limits and, given one, the prior. A prior that knows the true poses (trained on them,
    // jittered by 2 cm) must bring the limbs nearer the truth than one trained on their mirror images does.
    std::mt19937 rng(21);
    const BodyDimensions body(1.78);
    const JointLimits limits;
    std::vector<BodyPose> poses;
    for (int k = 0; k < 8; ++k)
        poses.push_back(rigidTrunkPose(body, limits, rng, 0.6, 8 * CV_PI / 180));
    const PinholeCamera camera = cameraOnPlayer(poses[0].root_position, body.stature(), 250, rng);
    Ptr<PosePrior> knows, misleads;
    trainPriors(poses, body, camera.position(), 8, rng, knows, misleads);
    double error[3] = {0, 0, 0};  // no prior, the true poses' prior, the mirror images'
    for (int variant = 0; variant < 3; ++variant)
    {
        FitterSettings params = exactMarksParams();
        params.pose_prior = variant == 1 ? knows : variant == 2 ? misleads : Ptr<PosePrior>();
        params.use_pose_prior = !params.pose_prior.empty();
        const Ptr<PlayerFitter> fitter = createFitter(params);
        for (const BodyPose& pose : poses)
        {
            const ScenePlayerKeyframe marks = markPlayer(body, pose, camera, 0, 0.5, 1e9, -1.0, rng);
            const PlayerKeyframeFit fit = fitter->fitKeyframe(marks, camera, body, BodyPose());
            ASSERT_TRUE(fit.ok) << fit.failure;
            error[variant] += limbError(fit.features, posingFeatures(body, pose)) / poses.size();
        }
    }
    std::cout << "limb error, mm: no prior " << 1000 * error[0] << ", the true poses' prior " << 1000 * error[1]
              << ", the mirror images' " << 1000 * error[2] << "\n";
    // Measured: 127 mm without a prior, 15 with the true poses', 285 with the mirror images' (20 and 285 before the
    // prior's term in the whole-body refinement, Params::pose_prior_refinement_weight; 14 and 291 while the term
    // judged the limbs against the trunk being solved).
    EXPECT_LT(error[1], 0.5 * error[0]);
    EXPECT_LT(error[1], 0.25 * error[2]);
}

TEST(Sportpose_PosePrior, theShippedOneIsTrainedAndEachCallGivesItsOwn)
{
    const Ptr<PosePrior> a = PosePrior::createDefault(), b = PosePrior::createDefault();
    ASSERT_FALSE(a.empty());
    EXPECT_NE(a.get(), b.get());  // training one leaves the other (and the fitters' own) as shipped
    EXPECT_TRUE(a->isTrained());
    EXPECT_EQ(a->getComponents(), 12);
    EXPECT_EQ(a->getTrainingPoses(), 1668);
    for (const std::vector<Vec3d>& f : clipPoses("cmuGolf_first40.bvh"))
        for (int end : kEnds)
        {
            const double cost = a->limbCost(end, f);
            EXPECT_EQ(cost, b->limbCost(end, f));
            EXPECT_TRUE(cost >= 0 && cost <= 30) << cost;
        }
}

TEST(Sportpose_PlayerFitter, weighsTheShippedPosePriorUnlessToldNot)
{
    // Eight poses marked without hints: the fitter's default is the shipped prior (the same fits as with that prior
    // given), and use_pose_prior = false weighs none (some limb lands on another side).
    std::mt19937 rng(29);
    const BodyDimensions body(1.78);
    const JointLimits limits;
    PlayerFitter::Params shipped;
    EXPECT_TRUE(shipped.use_pose_prior);
    shipped.upright_sigma_deg = 0;
    shipped.infer_contacts = false;
    PlayerFitter::Params given = shipped, none = shipped;
    given.pose_prior = PosePrior::createDefault();
    none.use_pose_prior = false;
    const Ptr<PlayerFitter> fitters[3] = {PlayerFitter::create(shipped), PlayerFitter::create(given),
                                          PlayerFitter::create(none)};
    double most_apart_given = 0, most_apart_none = 0;
    for (int k = 0; k < 8; ++k)
    {
        const BodyPose pose = rigidTrunkPose(body, limits, rng, 0.6, 8 * CV_PI / 180);
        const PinholeCamera camera = cameraOnPlayer(pose.root_position, body.stature(), 250, rng);
        const ScenePlayerKeyframe marks = markPlayer(body, pose, camera, 0, 0.5, 1e9, -1.0, rng);
        PlayerKeyframeFit fits[3];
        for (int i = 0; i < 3; ++i)
        {
            fits[i] = fitters[i]->fitKeyframe(marks, camera, body, BodyPose());
            ASSERT_TRUE(fits[i].ok) << fits[i].failure;
        }
        for (int f = 0; f < FEATURE_COUNT; ++f)
        {
            most_apart_given = std::max(most_apart_given, norm(fits[0].features[f] - fits[1].features[f]));
            most_apart_none = std::max(most_apart_none, norm(fits[0].features[f] - fits[2].features[f]));
        }
    }
    EXPECT_EQ(most_apart_given, 0.0);
    EXPECT_GT(most_apart_none, 0.1);
    // The switch is an option like the others: written, read, and given back by the fitter.
    FileStorage out(".yml", FileStorage::WRITE | FileStorage::MEMORY);
    out << "params" << "{";
    none.write(out);
    out << "}";
    FileStorage in(out.releaseAndGetString(), FileStorage::READ | FileStorage::MEMORY);
    PlayerFitter::Params read;
    read.read(in["params"]);
    EXPECT_FALSE(read.use_pose_prior);
    EXPECT_FALSE(fitters[2]->getParams().use_pose_prior);
}

TEST(Sportpose_PlayerFitter, aPriorWithNothingToJudgeFitsAsNoPrior)
{
    // Every joint's depth marked (a hint, or the parent's depth) and the contacts given: the prior has no joint left
    // open to judge and nothing to guess, so the fit is the one without it, whole (not the quick first fit that
    // guesses would start from).
    std::mt19937 rng(37);
    const BodyDimensions body(1.8);
    GlidingPlayer g = glidingPlayer(body, false, rng);
    for (size_t k = 0; k < g.poses.size(); ++k)
    {
        g.player.keyframes[k] = markPlayer(body, g.poses[k], g.camera, 5 * (int)k, 0.5, 0.03, 0.15, rng);
        markSameDepth(g.player.keyframes[k]);
    }
    const ScenePlayer& player = g.player;
    const KeyframeCameras& cameras = g.cameras;
    PlayerFitter::Params with, without;
    without.use_pose_prior = false;
    const PlayerFit a = PlayerFitter::create(with)->fit(player, cameras);
    const PlayerFit b = PlayerFitter::create(without)->fit(player, cameras);
    ASSERT_EQ(a.keyframes.size(), b.keyframes.size());
    EXPECT_EQ(a.body.stature(), b.body.stature());
    for (size_t k = 0; k < a.keyframes.size(); ++k)
        for (int f = 0; f < FEATURE_COUNT; ++f)
            EXPECT_EQ(a.keyframes[k].features[f], b.keyframes[k].features[f]) << k << " " << posingFeatureName(f);
}

TEST(Sportpose_PosePrior, itsHintsLeaveAKeyframeWhoseDepthsTheUserMarkedAlone)
{
    // The prior's hints go to key-frames marked without depths (automatic mode). On one where the user marked a
    // depth anywhere, what was left open is the user's call (too near level to mark), and stays open.
    std::mt19937 rng(31);
    const BodyDimensions body(1.78);
    const JointLimits limits;
    const Ptr<PosePrior> prior = PosePrior::createDefault();
    int hinted_open = 0, hinted_marked = 0;
    for (int trial = 0; trial < 6; ++trial)
    {
        const BodyPose pose = rigidTrunkPose(body, limits, rng, 0.6, 8 * CV_PI / 180);
        const PinholeCamera camera = cameraOnPlayer(pose.root_position, body.stature(), 250, rng);
        ScenePlayer player;
        player.keyframes.push_back(markPlayer(body, pose, camera, 0, 0.5, 1e9, -1.0, rng));
        PlayerFit fit;
        fit.body = body;
        fit.keyframes.resize(1);
        fit.keyframes[0].ok = true;
        fit.keyframes[0].features = posingFeatures(body, pose);
        const std::vector<PinholeCamera> cameras = {camera};
        auto hintsAdded = [&](const ScenePlayer& marked) {
            const ScenePlayer out = cv::sportpose::detail::withPriorHints(marked, fit, cameras, *prior, 0.0);
            int added = 0;
            for (int f = 0; f < FEATURE_COUNT; ++f)
                added += out.keyframes[0].depth_hints[f] != marked.keyframes[0].depth_hints[f];
            return added;
        };
        hinted_open += hintsAdded(player);
        player.keyframes[0].depth_hints[FEATURE_L_KNEE] = 1;  // one depth the user marked, on a leg
        hinted_marked += hintsAdded(player);
    }
    EXPECT_GT(hinted_open, 0);
    EXPECT_EQ(hinted_marked, 0);
}

TEST(Sportpose_PosePrior, itsHintsHoldTheLimbsOfAWholeFitOnTheSidesItKnows)
{
    // fit() over six key-frames of a player gliding, marked without hints: the prior's hints (pose_prior_hints)
    // hold each limb on the side the prior prefers through the whole-body refinement. A prior of the true poses
    // must not move the limbs off, and one of their mirror images must take them there. The Release suite only.
    if (!longTests())
        GTEST_SKIP() << "an accuracy comparison; set SPORTPOSE_LONG_TESTS=1 to run it";
    std::mt19937 rng(33);
    const BodyDimensions body(1.8);
    GlidingPlayer g = glidingPlayer(body, true, rng);
    g.player.stature = body.stature();  // the limbs' sides are what is tested, not the body's scale
    Ptr<PosePrior> knows, misleads;
    trainPriors(g.poses, body, g.camera.position(), 6, rng, knows, misleads);
    double error[4] = {0, 0, 0, 0};  // no prior; the true poses' prior, with and without its hints; the mirrors'
    for (int variant = 0; variant < 4; ++variant)
    {
        FitterSettings params;
        params.infer_contacts = false;
        params.pose_prior = variant == 0 ? Ptr<PosePrior>() : variant == 3 ? misleads : knows;
        params.use_pose_prior = !params.pose_prior.empty();
        params.pose_prior_hints = variant != 2;
        params.choose_limb_sides = false;  // the hints are what is tested (theChoiceOfLimbSides... tests that)
        const PlayerFit fit = createFitter(params)->fit(g.player, g.cameras);
        for (size_t k = 0; k < g.poses.size(); ++k)
        {
            ASSERT_TRUE(fit.keyframes[k].ok) << fit.keyframes[k].failure;
            error[variant] += limbError(fit.keyframes[k].features, posingFeatures(body, g.poses[k])) / g.poses.size();
        }
    }
    std::cout << "limb error, mm: no prior " << 1000 * error[0] << ", the true poses' prior " << 1000 * error[1]
              << " (without its hints " << 1000 * error[2] << "), the mirror images' " << 1000 * error[3] << "\n";
    // Measured: 34 mm without a prior, 12 with the true poses' (with or without its hints: the limits and the
    // smoothness already choose well here; 34 before the prior's term in the whole-body refinement, 15 while it
    // judged the limbs against the trunk being solved), about 450 with the mirror images': the prior decides where it
    // disagrees.
    EXPECT_LT(error[1], error[0] + 0.005);
    EXPECT_LT(error[2], error[0] + 0.005);
    EXPECT_GT(error[3], 5 * error[1]);
}

TEST(Sportpose_PosePrior, inTheRefinementItDrawsLongBonesTowardsLikelyPoses)
{
    // fit() of a player whose stature is not given, marked without hints: a fitted bone a little longer than the
    // subject's lets its far joint off its parent's depth at no cost in the image; the prior's term in the
    // whole-body refinement (Params::pose_prior_refinement_weight) draws the limb to a pose it knows, and the
    // body fit explains that by a shorter bone. A prior of the true poses must bring the limbs nearer the truth
    // with its term than without, and one of their mirror images must not. The Release suite only.
    if (!longTests())
        GTEST_SKIP() << "an accuracy comparison; set SPORTPOSE_LONG_TESTS=1 to run it";
    std::mt19937 rng(47);
    BodyDimensions body(1.75);
    body.thigh *= 0.94;  // limbs shorter than the table's for the stature: the fit starts them too long
    body.upper_arm *= 0.92;
    const GlidingPlayer g = glidingPlayer(body, false, rng);
    Ptr<PosePrior> knows, misleads;
    trainPriors(g.poses, body, g.camera.position(), 6, rng, knows, misleads);
    double error[3] = {0, 0, 0};  // the true poses' prior without its term, with it; the mirror images' with it
    for (int variant = 0; variant < 3; ++variant)
    {
        FitterSettings params;
        params.pose_prior = variant == 2 ? misleads : knows;
        params.use_pose_prior = !params.pose_prior.empty();
        params.pose_prior_refinement_weight = variant == 0 ? 0.0 : 0.5;
        params.choose_limb_sides = false;  // the term is what is tested
        // And without the root's motion prior, and with it the start of key-frames in the air that shares its
        // assumption: with them the term's gain is 65.2 -> 64.2 mm, the start having taken the limbs most of the
        // way already; without them 99.3 -> 69.1.
        params.root_acceleration_sigma = 0;
        const PlayerFit fit = createFitter(params)->fit(g.player, g.cameras);
        for (size_t k = 0; k < g.poses.size(); ++k)
        {
            ASSERT_TRUE(fit.keyframes[k].ok) << fit.keyframes[k].failure;
            error[variant] += limbError(fit.keyframes[k].features, posingFeatures(body, g.poses[k])) / g.poses.size();
        }
    }
    std::cout << "limb error, mm: the true poses' prior without its refinement term " << 1000 * error[0]
              << ", with it " << 1000 * error[1] << ", the mirror images' prior with it " << 1000 * error[2] << "\n";
    // Measured: 80 mm without the term, 61 with it, 340 with the mirror images' prior (with the choice of limb
    // sides, choose_limb_sides, 24 and 316 with the term).
    EXPECT_LT(error[1], 0.9 * error[0]);
    EXPECT_GT(error[2], 2 * error[1]);
}

TEST(Sportpose_PosePrior, theChoiceOfLimbSidesFreesLimbsTheChoiceOfRootsLeftOnTheWrongSide)
{
    // fit() of a player marked without hints or contacts, every key-frame in a pose of its own. A prior of the
    // limbs' mirror images makes the choice of roots take the mirror sides, and the whole-body refinement cannot
    // leave them: a side is a separate minimum. After it, each key-frame's limbs are tried on their other sides and
    // refined alone with every term (Params::choose_limb_sides); where the marks and the joint limits, weighed in
    // full, cost less on the true side than the prior gains on the mirror's, the limb turns back. With the true
    // poses' prior the limbs must stay within a centimetre of where they were. The Release suite only.
    if (!longTests())
        GTEST_SKIP() << "an accuracy comparison; set SPORTPOSE_LONG_TESTS=1 to run it";
    std::mt19937 rng(33);
    const BodyDimensions body(1.8);
    GlidingPlayer g = glidingPlayer(body, false, rng);
    g.player.stature = body.stature();
    Ptr<PosePrior> knows, misleads;
    trainPriors(g.poses, body, g.camera.position(), 6, rng, knows, misleads);
    double error[4] = {0, 0, 0, 0};  // [the true poses' prior, the mirror images'][without the choice, with it]
    for (int variant = 0; variant < 4; ++variant)
    {
        FitterSettings params;
        params.infer_contacts = false;
        params.pose_prior_hints = false;  // the sides are left to the choice of roots and to this choice
        params.pose_prior = variant < 2 ? knows : misleads;
        params.use_pose_prior = !params.pose_prior.empty();
        params.choose_limb_sides = variant % 2 == 1;
        const PlayerFit fit = createFitter(params)->fit(g.player, g.cameras);
        for (size_t k = 0; k < g.poses.size(); ++k)
        {
            ASSERT_TRUE(fit.keyframes[k].ok) << fit.keyframes[k].failure;
            error[variant] += limbError(fit.keyframes[k].features, posingFeatures(body, g.poses[k])) / g.poses.size();
        }
    }
    std::cout << "limb error, mm: the true poses' prior without the choice " << 1000 * error[0] << ", with it "
              << 1000 * error[1] << "; the mirror images' prior without it " << 1000 * error[2] << ", with it "
              << 1000 * error[3] << "\n";
    // Measured: 30 mm with the true poses' prior without the choice and 36 with it (a few limbs turn to sides that
    // cost as little, refined: the least cost wins, without a margin; 34 while a winner that turned no joint could
    // replace the pose too); 415 without it and 258 with it with the mirror images' prior.
    EXPECT_LT(error[1], error[0] + 0.01);
    EXPECT_LT(error[3], error[2] - 0.08);
}
