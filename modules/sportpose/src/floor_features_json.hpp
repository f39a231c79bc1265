// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: floor features from a JSON object ({"points": [...], "lines": [...], "circles": [...]}), as the
// `calibrate --features` file and a scene's floor key-frame hold them.
#ifndef OPENCV_SPORTPOSE_FLOOR_FEATURES_JSON_HPP
#define OPENCV_SPORTPOSE_FLOOR_FEATURES_JSON_HPP

#include "precomp.hpp"
#include "json_node.hpp"

#include "opencv2/sportpose/field_template.hpp"
#include "opencv2/sportpose/floor_features.hpp"

namespace cv {
namespace sportpose {
namespace detail {

/** Reads the `points`, `lines` and `circles` members of @p object (each optional). A point is
{"floor": [a, b], "image": [u, v]} or {"template_point": NAME, "image": [u, v]}; a line {"floor": [[a1, b1],
[a2, b2]], "image": [[u, v], ...]} or {"template_line": NAME, "image": [...]}; a circle {"centre": [a, b],
"radius": r, "image": [...]} or {"template_circle": NAME, "image": [...]}. Template names need @p field (null:
an error naming the field). Errors name the field's path. */
FloorFeatures floorFeaturesFromJson(const JsonNode& object, const FieldTemplate* field);

/** Whether @p object has any of the members floorFeaturesFromJson() reads. */
bool hasFloorFeatures(const JsonNode& object);

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
