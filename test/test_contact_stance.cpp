// This file is part of sportpose. Tests of the trunk stood on its floor contacts (contact_stance.hpp) on synthetic
// truth: a trunk placed too far along its line of sight, or too near, and the ankles marked on the floor.
#include <gtest/gtest.h>

#include <vector>

#include "contact_stance.hpp"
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

    explicit Stance(double pelvis_height, double spread = 0.0)
    {
        truth.world_R_pelvis = Matx33d::eye();
        truth.world_t_pelvis = Vec3d(3.0, 2.0, pelvis_height);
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
