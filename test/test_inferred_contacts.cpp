// This file is part of sportpose. Tests of the floor contacts the fitter infers for a player marked without any
// (FitterSettings::infer_contacts) on synthetic truth: players who stand on the floor, seen from far off.
#include <gtest/gtest.h>

#include <iostream>
#include <vector>

#include <opencv2/sportpose/player_fitter.hpp>

#include "synthetic_players.hpp"
#include "test_budget.hpp"

using namespace cv;
using namespace cv::sportpose;
using namespace sportpose_test;

namespace {

struct Standing
{
    SyntheticPlayer s;
    std::vector<std::vector<Vec3d> > truth;  // the posing features of each key-frame
};

// `keyframes` key-frames of a player walking on the floor (its lowest point on it), 250 px tall, marked with 1 px
// of noise, depth hints beyond 3 cm and no contacts.
Standing standingPlayer(std::mt19937& rng, int keyframes)
{
    const JointLimits limits;
    Standing out;
    out.s.body = BodyDimensions(uniform(rng, 1.65, 1.9));
    out.s.player.id = "p";
    PinholeCamera camera;
    for (int k = 0; k < keyframes; ++k)
    {
        out.s.poses.push_back(rigidTrunkPose(out.s.body, limits, rng, 0.25, 5 * CV_PI / 180));
        // A player walking at 1.5 m/s (key-frames 0.2 s apart), not the poses' random places on the field.
        const Vec3d start = out.s.poses[0].root_position;
        out.s.poses[k].root_position = Vec3d(start[0] + 0.3 * k, start[1], 0);
        standOnFloor(out.s.body, out.s.poses[k]);
        if (k == 0)
            camera = cameraOnPlayer(out.s.poses[0].root_position, out.s.body.stature(), 250, rng);
        out.s.player.keyframes.push_back(
            markPlayer(out.s.body, out.s.poses[k], camera, 5 * k, 1.0, 0.03, -1.0, rng));
        out.truth.push_back(posingFeatures(out.s.body, out.s.poses[k]));
    }
    KeyframeCamera kc;
    kc.camera = camera;
    out.s.cameras.cameras.push_back(kc);
    return out;
}

// Mean distance of the fitted pelvis from the truth over the key-frames, metres.
double pelvisError(const PlayerFit& fit, const Standing& st)
{
    double sum = 0;
    for (size_t k = 0; k < st.truth.size(); ++k)
    {
        EXPECT_TRUE(fit.keyframes[k].ok) << fit.keyframes[k].failure;
        sum += norm(fit.keyframes[k].features[FEATURE_PELVIS] - st.truth[k][FEATURE_PELVIS]);
    }
    return sum / st.truth.size();
}

}  // namespace

TEST(Sportpose_PlayerFitter, inferredContactsPinTheDepthOfAPlayerMarkedWithoutThem)
{
    // Under a telephoto lens (20-70 m away) a player's depth is told by the apparent size alone; the ankles that
    // the first fit finds lowest, put on the floor, pin it. The depth hints are marked (the limbs' mirror images
    // are another matter); the contacts are not. An accuracy comparison: the Release suite only.
    if (!longTests())
        GTEST_SKIP() << "an accuracy comparison; set SPORTPOSE_LONG_TESTS=1 to run it";
    std::mt19937 rng(81);
    FitterSettings on;
    ASSERT_TRUE(on.infer_contacts);  // the default
    FitterSettings off = on;
    off.infer_contacts = false;
    const Ptr<PlayerFitter> with = createFitter(on), without = createFitter(off);
    double error[2] = {0, 0};
    const int trials = 3;
    for (int trial = 0; trial < trials; ++trial)
    {
        const Standing st = standingPlayer(rng, 5);
        error[0] += pelvisError(with->fit(st.s.player, st.s.cameras), st) / trials;
        error[1] += pelvisError(without->fit(st.s.player, st.s.cameras), st) / trials;
    }
    std::cout << "[ contacts] pelvis " << 1000 * error[0] << " mm off with the inferred contacts, " << 1000 * error[1]
              << " mm without" << std::endl;
    // Measured: 80 mm against 16.9 m.
    EXPECT_LT(error[0], 0.1 * error[1]);
    EXPECT_LT(error[0], 0.25);
}

TEST(Sportpose_PlayerFitter, markedContactsAreNotSecondGuessed)
{
    // A player with a contact marked on any key-frame is fitted as marked: inferring is for players with none.
    // The paper's sequence alone on the true body (no body fit, no whole-body refinement) is enough to tell, and
    // quick.
    std::mt19937 rng(82);
    Standing st = standingPlayer(rng, 3);
    st.s.player.keyframes[1].contacts[FEATURE_L_ANKLE] = 1;
    FitterSettings on, off;
    on.refine_whole_body = off.refine_whole_body = false;
    on.fit_body = off.fit_body = false;
    off.infer_contacts = false;
    const PlayerFit a = createFitter(on)->fit(st.s.player, st.s.cameras);
    const PlayerFit b = createFitter(off)->fit(st.s.player, st.s.cameras);
    ASSERT_EQ(a.keyframes.size(), b.keyframes.size());
    for (size_t k = 0; k < a.keyframes.size(); ++k)
        for (int f = 0; f < FEATURE_COUNT; ++f)
            EXPECT_EQ(a.keyframes[k].features[f], b.keyframes[k].features[f]) << "key-frame " << k << ", feature " << f;
}
