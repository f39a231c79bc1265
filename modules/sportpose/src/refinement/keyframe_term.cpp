// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "precomp.hpp"
#include "refinement/keyframe_term.hpp"

namespace cv {
namespace sportpose {
namespace detail {

KeyframeView::KeyframeView(const ScenePlayerKeyframe& m, const PinholeCamera& c)
    : marks(m), camera(c), eye(toVec(c.position()))
{
    const Matx33d R = c.R();  // PinholeCamera::R() rebuilds it from rvec: once here, not per point
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            camera_R_world(i, j) = R(i, j);
    camera_t = toVec(c.tvec);
    for (int f = 0; f < FEATURE_COUNT; ++f)
        rays[f] = m.marked[f] ? toVec(c.rayDirection(m.keypoints[f])) : Vec3::Zero();
}

KeyframeEvaluation::KeyframeEvaluation(const PosedBody& p, const BodyDimensions& b, const BodyJacobian* bj,
                                       const Eigen::VectorXd& params, bool with_derivatives,
                                       const std::vector<Vec3d>* held)
    : posed(p), body(b), body_jacobian(bj), x(params), derivatives(with_derivatives), held_trunk(held)
{
    for (int f = 0; f < FEATURE_COUNT; ++f)
    {
        features[f].position = posed.feature(f);
        if (derivatives)
            posed.featureJacobian(f, features[f].J, features[f].Jb);
    }
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
