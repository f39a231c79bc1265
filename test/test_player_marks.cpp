// This file is part of sportpose. What PlayerFitter refuses in marks built in code (a scene file is checked by its
// reader): the solver indexes the per-feature vectors by feature, so a short one must be an error, not a read past
// its end.
#include <gtest/gtest.h>

#include <functional>
#include <limits>

#include <opencv2/sportpose/player_fitter.hpp>

#include "synthetic_players.hpp"

using namespace cv;
using namespace cv::sportpose;
using namespace sportpose_test;

namespace {

struct Marked
{
    ScenePlayer player;
    KeyframeCameras cameras;
    BodyDimensions body;
};

Marked twoKeyframes()
{
    std::mt19937 rng(5);
    Marked m;
    m.body = BodyDimensions(1.8);
    const JointLimits limits;
    m.player.id = "p";
    PinholeCamera camera;
    for (int k = 0; k < 2; ++k)
    {
        const BodyPose pose = rigidTrunkPose(m.body, limits, rng, 0.3, 5 * CV_PI / 180);
        if (k == 0)
            camera = cameraOnPlayer(pose.root_position, m.body.stature(), 250, rng);
        m.player.keyframes.push_back(markPlayer(m.body, pose, camera, 10 * k, 0.5, 0.03, 0.03, rng));
    }
    KeyframeCamera kc;
    kc.camera = camera;
    m.cameras.cameras.push_back(kc);
    return m;
}

}  // namespace

TEST(Sportpose_PlayerFitter, refusesMarksItCannotRead)
{
    const Marked good = twoKeyframes();
    FitterSettings params;
    params.refine_whole_body = false;  // what is tested is the check before any solving
    const Ptr<PlayerFitter> fitter = createFitter(params);
    const std::vector<std::pair<std::function<void(ScenePlayer&)>, std::string>> corruptions = {
        {[](ScenePlayer& p) { p.keyframes[1].keypoints.resize(3); }, "keypoints has 3 entries"},
        {[](ScenePlayer& p) { p.keyframes[1].marked.pop_back(); }, "marked has 13 entries"},
        {[](ScenePlayer& p) { p.keyframes[1].depth_hints.clear(); }, "depth_hints has 0 entries"},
        {[](ScenePlayer& p) { p.keyframes[0].contacts.resize(7); }, "contacts has 7 entries"},
        {[](ScenePlayer& p) { p.keyframes[0].same_depth.resize(20); }, "same_depth has 20 entries"},
        {[](ScenePlayer& p) {
             p.keyframes[0].marked[FEATURE_HEAD] = 1;
             p.keyframes[0].keypoints[FEATURE_HEAD].x = std::numeric_limits<double>::quiet_NaN();
         },
         "\"head\" is not finite"},
        {[](ScenePlayer& p) { p.keyframes[1].depth_hints[FEATURE_L_KNEE] = 2; }, "is +1, -1 or 0, got 2"},
        {[](ScenePlayer& p) { p.keyframes[1].depth_hints[FEATURE_HEAD] = 1; }, "\"head\" has no parent"},
        {[](ScenePlayer& p) { p.keyframes[1].frame = 0; }, "increasing frame order"},
    };
    for (const auto& c : corruptions)
    {
        ScenePlayer bad = good.player;
        c.first(bad);
        try
        {
            fitter->fit(bad, good.cameras);
            ADD_FAILURE() << "accepted marks where " << c.second;
        }
        catch (const cv::Exception& e)
        {
            EXPECT_EQ(e.code, Error::StsBadArg) << e.what();
            EXPECT_NE(e.err.find(c.second), std::string::npos) << e.err;
            EXPECT_NE(e.err.find("player \"p\""), std::string::npos) << e.err;  // names whose marks they are
        }
    }
    // The marks as made are read, and same_depth may be empty: nothing marked at its parent's depth.
    ScenePlayer no_same_depth = good.player;
    for (ScenePlayerKeyframe& kf : no_same_depth.keyframes)
        kf.same_depth.clear();
    EXPECT_NO_THROW(fitter->fit(no_same_depth, good.cameras));
    // The one-key-frame fit checks its key-frame too.
    ScenePlayerKeyframe short_contacts = good.player.keyframes[0];
    short_contacts.contacts.resize(2);
    EXPECT_THROW(fitter->fitKeyframe(short_contacts, good.cameras.cameras[0].camera, good.body), cv::Exception);
    EXPECT_NO_THROW(fitter->fitKeyframe(good.player.keyframes[0], good.cameras.cameras[0].camera, good.body));
}
