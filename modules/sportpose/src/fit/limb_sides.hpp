// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: a fitted key-frame's limbs put on the other side of their depth ambiguity, as starts for the repair of
// a key-frame whose limbs took the wrong side (PlayerFitter::Params::choose_limb_sides).
#ifndef OPENCV_SPORTPOSE_LIMB_SIDES_HPP
#define OPENCV_SPORTPOSE_LIMB_SIDES_HPP

#include <vector>

#include <opencv2/core.hpp>

namespace cv {
namespace sportpose {
namespace detail {

/** The point of the ray eye + s @p ray (unit direction) that lies as far on the other side of the ray's point
nearest @p about as @p at lies on its side: the mirror image that a single view cannot tell from @p at when @p
about is the joint's parent. Its distance from @p about is that of @p at when @p at is on the ray. */
Vec3d mirroredOnRay(const Vec3d& eye, const Vec3d& ray, const Vec3d& at, const Vec3d& about);

/** Targets for a key-frame's limbs on the other sides of their depth ambiguity, from @p features (a fit's posing
features, PosingFeature order) seen from @p eye, with @p rays the unit directions of each feature's mark (used where
@p marked). For each limb (both legs, both arms: hip or shoulder, knee or elbow, ankle or wrist), where
its joints may turn (@p may_turn, per feature; an end turns only with a middle joint that is marked, @p marked):
 - the middle joint mirrored about its root's point of its ray, the end keeping its side of the middle joint
   (moved along its ray by the middle joint's move along it) or staying where it is when @p held (a floor contact);
 - both joints mirrored, the end about the middle joint's new place;
 - the end alone mirrored about the middle joint.
Then both legs (both arms) together, each changed the same way, where both can be: the mirror images of a runner's
legs, which swap between key-frames 0.2 s apart, are each other's. Each result is @p features with only the changed
joints moved. */
std::vector<std::vector<Vec3d> > mirroredLimbTargets(const std::vector<Vec3d>& features, const Vec3d& eye,
                                                     const std::vector<Vec3d>& rays, const std::vector<uchar>& marked,
                                                     const std::vector<uchar>& may_turn,
                                                     const std::vector<uchar>& held);

/** Whether fits @p a and @p b (posing features, PosingFeature order) put some limb joint on different sides of its
depth ambiguity: a knee, ankle, elbow or wrist that @p may_turn, along its ray (@p rays, unit directions of the
marks) nearer than its parent's point of that ray in one fit and farther in the other, by more than @p tolerance
metres in both. Two refinements that end in the same minimum differ by less. */
bool changesASide(const std::vector<Vec3d>& a, const std::vector<Vec3d>& b, const std::vector<Vec3d>& rays,
                  const std::vector<uchar>& may_turn, double tolerance);

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
