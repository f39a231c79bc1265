// This file is part of sportpose. Tests of what automatic mode guesses of a player's marks from a fit
// (player_guesses.hpp): which key-frames get floor contacts, on which ankles.
#include <gtest/gtest.h>

#include <vector>

#include "fit/player_guesses.hpp"

using namespace cv;
using namespace cv::sportpose;

namespace {

// A key-frame with every feature marked and nothing told of depth or contacts.
ScenePlayerKeyframe markedKeyframe(int frame)
{
    ScenePlayerKeyframe kf;
    kf.frame = frame;
    kf.keypoints.assign(FEATURE_COUNT, Point2d(960, 540));
    kf.marked.assign(FEATURE_COUNT, 1);
    kf.depth_hints.assign(FEATURE_COUNT, 0);
    kf.contacts.assign(FEATURE_COUNT, 0);
    return kf;
}

// A solved key-frame whose ankles stand at the given heights (the rest of the body well above them).
PlayerKeyframeFit fittedKeyframe(int frame, double left_ankle_z, double right_ankle_z)
{
    PlayerKeyframeFit f;
    f.frame = frame;
    f.ok = true;
    f.features.assign(FEATURE_COUNT, Vec3d(0, 0, 1.0));
    f.features[FEATURE_L_ANKLE] = Vec3d(-0.1, 0, left_ankle_z);
    f.features[FEATURE_R_ANKLE] = Vec3d(0.1, 0, right_ankle_z);
    return f;
}

struct Guess
{
    ScenePlayer player;
    PlayerFit fit;
    void add(double left_ankle_z, double right_ankle_z)
    {
        const int frame = 5 * static_cast<int>(player.keyframes.size());
        player.keyframes.push_back(markedKeyframe(frame));
        fit.keyframes.push_back(fittedKeyframe(frame, left_ankle_z, right_ankle_z));
    }
};

bool contact(const ScenePlayer& p, size_t k, int feature)
{
    return p.keyframes[k].contacts[feature] != 0;
}

}  // namespace

TEST(Sportpose_PlayerGuesses, theLowerAnkleAndAnotherWithinTheBandTouchTheFloor)
{
    Guess g;
    g.add(0.30, 0.10);  // the right ankle far below the left: the right alone
    g.add(0.58, 0.50);  // within 0.10 m of each other, both high: both (the fit's depth is what is wrong)
    g.add(0.20, 0.31);  // 0.11 m apart: the left alone
    const ScenePlayer out = sportpose::detail::withInferredContacts(g.player, g.fit, 0.10);
    ASSERT_EQ(out.keyframes.size(), 3u);
    EXPECT_FALSE(contact(out, 0, FEATURE_L_ANKLE));
    EXPECT_TRUE(contact(out, 0, FEATURE_R_ANKLE));
    EXPECT_TRUE(contact(out, 1, FEATURE_L_ANKLE));
    EXPECT_TRUE(contact(out, 1, FEATURE_R_ANKLE));
    EXPECT_TRUE(contact(out, 2, FEATURE_L_ANKLE));
    EXPECT_FALSE(contact(out, 2, FEATURE_R_ANKLE));
    for (size_t k = 0; k < out.keyframes.size(); ++k)
        for (int f = 0; f < FEATURE_COUNT; ++f)
        {
            if (f != FEATURE_L_ANKLE && f != FEATURE_R_ANKLE)
            {
                EXPECT_FALSE(contact(out, k, f)) << "key-frame " << k << ", " << posingFeatureName(f);
            }
        }
    // Nothing else of the marks is touched.
    for (size_t k = 0; k < out.keyframes.size(); ++k)
    {
        EXPECT_EQ(out.keyframes[k].marked, g.player.keyframes[k].marked);
        EXPECT_EQ(out.keyframes[k].depth_hints, g.player.keyframes[k].depth_hints);
        EXPECT_EQ(out.keyframes[k].frame, g.player.keyframes[k].frame);
    }
}

TEST(Sportpose_PlayerGuesses, noContactWhereTheLowerAnkleIsHiddenOrTheKeyframeUnsolved)
{
    Guess g;
    g.add(0.40, 0.10);
    g.player.keyframes[0].marked[FEATURE_R_ANKLE] = 0;  // the foot on the floor is hidden: the seen one may be lifted
    g.add(0.40, 0.35);
    g.player.keyframes[1].marked[FEATURE_R_ANKLE] = 0;  // hidden, but the seen ankle is within the band: it stands
    g.add(0.10, 0.10);
    g.fit.keyframes[2].ok = false;                      // not solved: nothing to guess from
    g.fit.keyframes[2].features.clear();
    g.add(0.10, 0.10);
    g.player.keyframes[3].marked[FEATURE_L_ANKLE] = g.player.keyframes[3].marked[FEATURE_R_ANKLE] = 0;
    const ScenePlayer out = sportpose::detail::withInferredContacts(g.player, g.fit, 0.10);
    EXPECT_FALSE(contact(out, 0, FEATURE_L_ANKLE));
    EXPECT_FALSE(contact(out, 0, FEATURE_R_ANKLE));
    EXPECT_TRUE(contact(out, 1, FEATURE_L_ANKLE));
    EXPECT_FALSE(contact(out, 1, FEATURE_R_ANKLE));  // an unmarked ankle is never held on the floor
    for (size_t k : {2u, 3u})
    {
        EXPECT_FALSE(contact(out, k, FEATURE_L_ANKLE)) << "key-frame " << k;
        EXPECT_FALSE(contact(out, k, FEATURE_R_ANKLE)) << "key-frame " << k;
    }
}

TEST(Sportpose_PlayerGuesses, aPlayerHasAFloorContactWhenAnyKeyframeHoldsOne)
{
    Guess g;
    g.add(0.1, 0.1);
    g.add(0.1, 0.1);
    EXPECT_FALSE(sportpose::detail::hasFloorContact(g.player));
    g.player.keyframes[1].contacts[FEATURE_R_WRIST] = 1;  // a hand on the floor counts too
    EXPECT_TRUE(sportpose::detail::hasFloorContact(g.player));
    EXPECT_FALSE(sportpose::detail::hasFloorContact(ScenePlayer()));
}

TEST(Sportpose_PlayerGuesses, aFitThatDoesNotMatchThePlayerIsRefused)
{
    Guess g;
    g.add(0.1, 0.1);
    g.fit.keyframes.clear();
    EXPECT_THROW(sportpose::detail::withInferredContacts(g.player, g.fit, 0.10), cv::Exception);
}
