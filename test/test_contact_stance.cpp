// This file is part of sportpose. Tests of the trunk stood on its floor contacts (contact_stance.hpp) on synthetic
// truth: a trunk placed too far along its line of sight, or too near, and the ankles marked on the floor.
#include <gtest/gtest.h>

#include <vector>

#include "fit/contact_stance.hpp"
#include "synthetic_views.hpp"

using namespace cv;
using namespace cv::sportpose;

namespace {

// An upright trunk 40 m from a camera 12 m up, its ankles on the floor right below its hips (or `spread` metres
// apart sideways), both marked as contacts where the camera sees them.
struct Stance
{
    BodyDimensions body = BodyDimensions(1.8);
    std::vector<Vec3d> rest = restPelvisFrameFeatures(body);
    PinholeCamera camera;
    TrunkFit truth;
    ScenePlayerKeyframe kf;
    std::vector<Vec3d> ankles;

    explicit Stance(double pelvis_height, double spread = 0.0, Vec2d floor_at = Vec2d(3.0, 2.0))
    {
        truth.world_R_pelvis = Matx33d::eye();
        truth.world_t_pelvis = Vec3d(floor_at[0], floor_at[1], pelvis_height);
        camera = sportpose_test::lookAtCamera(6000, Point2d(960, 540), Vec3d(-30, -25, 12), truth.world_t_pelvis);
        kf.keypoints.assign(FEATURE_COUNT, Point2d());
        kf.marked.assign(FEATURE_COUNT, 0);
        kf.depth_hints.assign(FEATURE_COUNT, 0);
        kf.contacts.assign(FEATURE_COUNT, 0);
        const int hips[2] = {FEATURE_L_HIP, FEATURE_R_HIP}, feet[2] = {FEATURE_L_ANKLE, FEATURE_R_ANKLE};
        for (int s = 0; s < 2; ++s)
        {
            const Vec3d hip = hipOf(truth, hips[s]);
            const Vec3d ankle(hip[0] + (s ? spread : -spread), hip[1], body.ankle_height);
            ankles.push_back(ankle);
            kf.keypoints[feet[s]] = camera.project(ankle);
            kf.marked[feet[s]] = kf.contacts[feet[s]] = 1;
        }
    }

    Vec3d hipOf(const TrunkFit& t, int hip) const { return t.world_R_pelvis * rest[hip] + t.world_t_pelvis; }

    // The trunk moved along its line of sight by `scale` (its position scaled about the camera centre).
    TrunkFit moved(double scale) const
    {
        TrunkFit t = truth;
        const Vec3d eye = camera.position();
        t.world_t_pelvis = eye + scale * (truth.world_t_pelvis - eye);
        return t;
    }

    // The legs' hip-to-ankle distance, the longer of the two.
    double longestLeg(const TrunkFit& t) const
    {
        return std::max(norm(hipOf(t, FEATURE_L_HIP) - ankles[0]), norm(hipOf(t, FEATURE_R_HIP) - ankles[1]));
    }
};

}  // namespace

TEST(Sportpose_ContactStance, aTrunkTooFarOrTooNearStandsBackOverItsAnkles)
{
    const Stance st(0.95);
    for (double scale : {1.3, 0.8, 1.05})
    {
        TrunkFit t = st.moved(scale);
        sportpose::detail::standOverContacts(st.kf, st.camera, st.body, st.rest, t);
        // The hips stand over the ankles by their horizontal distance from the camera, which the hips' offset
        // from the pelvis root bends a little: within a few centimetres of the truth at 40 m.
        EXPECT_LT(norm(t.world_t_pelvis - st.truth.world_t_pelvis), 0.05) << "scale " << scale;
        // It moves along the line of sight only: the trunk still projects where it did.
        const Point2d before = st.camera.project(st.moved(scale).world_t_pelvis);
        const Point2d after = st.camera.project(t.world_t_pelvis);
        EXPECT_LT(norm(before - after), 1e-6) << "scale " << scale;
        EXPECT_EQ(t.world_R_pelvis, st.truth.world_R_pelvis);
    }
}

TEST(Sportpose_ContactStance, theMoveIsBoundedAndNeedsAContact)
{
    const Stance st(0.95);
    // Four times too far, or too near: the trunk's distance from the camera changes by a factor of 2 at most.
    TrunkFit far = st.moved(4.0);
    sportpose::detail::standOverContacts(st.kf, st.camera, st.body, st.rest, far);
    const Vec3d eye = st.camera.position();
    const double distance = norm(st.truth.world_t_pelvis - eye);
    EXPECT_NEAR(norm(far.world_t_pelvis - eye), 2.0 * distance, 1e-9);
    TrunkFit near = st.moved(0.25);
    sportpose::detail::standOverContacts(st.kf, st.camera, st.body, st.rest, near);
    EXPECT_NEAR(norm(near.world_t_pelvis - eye), 0.5 * distance, 1e-9);
    // No contact: left as it is.
    Stance loose(0.95);
    loose.kf.contacts.assign(FEATURE_COUNT, 0);
    TrunkFit t = loose.moved(1.3), unchanged = t;
    sportpose::detail::standOverContacts(loose.kf, loose.camera, loose.body, loose.rest, t);
    sportpose::detail::reachContacts(loose.kf, loose.camera, loose.body, loose.rest, t);
    EXPECT_EQ(t.world_t_pelvis, unchanged.world_t_pelvis);
}

TEST(Sportpose_ContactStance, theLeastMoveThatLetsEveryLegReachItsAnkle)
{
    // Hips 0.6 m to the side of the ankles: legs of thigh + shank reach them only from nearby.
    const Stance st(0.80, 0.30);
    const double reach = st.body.thigh + st.body.shank;
    ASSERT_LT(st.longestLeg(st.truth), reach);
    const double step = 0.0005 * norm(st.truth.world_t_pelvis - st.camera.position());  // the search's step
    for (double scale : {1.2, 0.85})
    {
        TrunkFit t = st.moved(scale);
        ASSERT_GT(st.longestLeg(t), reach) << "scale " << scale;
        sportpose::detail::reachContacts(st.kf, st.camera, st.body, st.rest, t);
        EXPECT_LE(st.longestLeg(t), reach + 1e-9) << "scale " << scale;
        // The least change: a step less and a leg would not reach (the hip moves at most one step's length).
        EXPECT_GT(st.longestLeg(t), reach - 1.5 * step) << "scale " << scale;
    }
    // Legs that reach already: nothing moves.
    TrunkFit t = st.truth;
    sportpose::detail::reachContacts(st.kf, st.camera, st.body, st.rest, t);
    EXPECT_EQ(t.world_t_pelvis, st.truth.world_t_pelvis);
}

// The horizontal distance of the hips from the camera, their mean.
static double hipsDistance(const Stance& st, const TrunkFit& t)
{
    const Vec3d eye = st.camera.position();
    double sum = 0;
    for (int hip : {FEATURE_L_HIP, FEATURE_R_HIP})
    {
        const Vec3d h = st.hipOf(t, hip) - eye;
        sum += 0.5 * std::hypot(h[0], h[1]);
    }
    return sum;
}

TEST(Sportpose_ContactStance, aKeyframeInTheAirStandsWhereItsNeighboursOnTheFloorDo)
{
    // A player running towards the camera, 0.8 m per key-frame; the key-frames at frames 5 and 20 have their
    // contacts, those at 0, 10, 15 and 25 are in the air (their ankles marked, not on the floor). Given out of
    // time order.
    const std::vector<int> frames = {10, 0, 25, 15, 5, 20};
    std::vector<Stance> stances;
    ScenePlayer player;
    std::vector<PinholeCamera> cameras;
    for (int frame : frames)
    {
        const double along = 0.8 * frame / 5.0;
        stances.emplace_back(0.95, 0.0, Vec2d(3.0 - 0.77 * along, 2.0 - 0.64 * along));
        ScenePlayerKeyframe kf = stances.back().kf;
        kf.frame = frame;
        if (frame != 5 && frame != 20)
            kf.contacts.assign(FEATURE_COUNT, 0);
        player.keyframes.push_back(kf);
        cameras.push_back(stances.back().camera);
    }
    const BodyDimensions& body = stances[0].body;
    const std::vector<double> stand = sportpose::detail::standDistances(player, cameras, body);
    ASSERT_EQ(stand.size(), frames.size());
    const double at5 = sportpose::detail::contactDistance(player.keyframes[4], cameras[4], body);
    const double at20 = sportpose::detail::contactDistance(player.keyframes[5], cameras[5], body);
    // The contacts' distance is the ankles' (right below the hips here).
    EXPECT_NEAR(at5, hipsDistance(stances[4], stances[4].truth), 1e-6);
    EXPECT_TRUE(std::isnan(stand[4]) && std::isnan(stand[5])) << "on its own contacts";
    EXPECT_NEAR(stand[0], at5 + (at20 - at5) / 3, 1e-9) << "between: interpolated in time";
    EXPECT_NEAR(stand[3], at5 + 2 * (at20 - at5) / 3, 1e-9) << "between: interpolated in time";
    // Beyond the first and the last contact: on the line through the contacts (the run's speed carried on).
    EXPECT_NEAR(stand[1], at5 - (at20 - at5) / 3, 1e-9) << "before the first contact";
    EXPECT_NEAR(stand[2], at20 + (at20 - at5) / 3, 1e-9) << "after the last contact";
    // The hips' true distance there: within the few centimetres the hips' offset and the camera's angle bend it.
    EXPECT_NEAR(stand[1], hipsDistance(stances[1], stances[1].truth), 0.05);
    EXPECT_NEAR(stand[2], hipsDistance(stances[2], stances[2].truth), 0.05);
    EXPECT_TRUE(std::isnan(sportpose::detail::contactDistance(player.keyframes[1], cameras[1], body)));

    // A trunk in the air placed metres off by its size stands back at that distance, moved along its line of sight.
    for (double scale : {1.15, 0.85})
    {
        const Stance& st = stances[0];
        TrunkFit t = st.moved(scale);
        const Point2d before = st.camera.project(t.world_t_pelvis);
        sportpose::detail::standAtDistance(st.camera, st.rest, stand[0], t);
        // (The pelvis is scaled about the camera, the hips keep their offset from it: within a millimetre.)
        EXPECT_NEAR(hipsDistance(st, t), stand[0], 1e-3) << "scale " << scale;
        EXPECT_LT(norm(st.camera.project(t.world_t_pelvis) - before), 1e-6) << "scale " << scale;
        EXPECT_LT(norm(t.world_t_pelvis - st.truth.world_t_pelvis), 0.05) << "scale " << scale;
    }

    // With one contact, its distance is held on both sides.
    ScenePlayer one = player;
    one.keyframes[5].contacts.assign(FEATURE_COUNT, 0);
    const std::vector<double> held = sportpose::detail::standDistances(one, cameras, body);
    EXPECT_NEAR(held[1], at5, 1e-9);
    EXPECT_NEAR(held[2], at5, 1e-9);
    EXPECT_NEAR(held[5], at5, 1e-9);

    // Without a contact anywhere, nothing to go by.
    for (ScenePlayerKeyframe& kf : player.keyframes)
        kf.contacts.assign(FEATURE_COUNT, 0);
    for (double d : sportpose::detail::standDistances(player, cameras, body))
        EXPECT_TRUE(std::isnan(d));
}
