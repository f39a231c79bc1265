// This file is part of sportpose. A scene edited by a tool (`propose`, `import-keypoints`): the scene as the
// library reads it, to know what is marked, and the file's own JSON tree, which the tool changes, so that every
// field it does not touch is written back as it was.
#ifndef SPORTPOSE_CLI_SCENE_EDIT_HPP
#define SPORTPOSE_CLI_SCENE_EDIT_HPP

#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/sportpose/scene.hpp>

namespace sportpose_cli {

struct EditedScene
{
    std::string path;             //!< where it was read from
    cv::sportpose::Scene scene;   //!< as read, before the edits
    nlohmann::ordered_json tree;  //!< the file's tree (members in the file's order), edited
};

//! Reads and validates the scene @p path (JSON, or YAML by its name); errors are cv::Exception naming it.
EditedScene readEditedScene(const std::string& path);

//! The key-frame of scene player @p player (an index into Scene::players) at @p frame; -1 when there is none.
int sceneKeyframeIndex(const cv::sportpose::Scene& scene, size_t player, long long frame);

/** Writes a proposed key-frame of player @p player (an index into the tree's players) at @p frame:
`{"frame", "keypoints": {the found points, rounded to 0.01 px}, "proposed": true}`, replacing a key-frame
there (the caller has checked it is not the user's), else inserted in frame order. */
void setProposedKeyframe(EditedScene& edit, size_t player, long long frame, const std::vector<cv::Point2d>& points,
                         const std::vector<bool>& found);

//! Appends a player with id @p id and no key-frames yet; returns its index.
size_t addPlayer(EditedScene& edit, const std::string& id);

/** Throws CliError unless @p path can take a scene: a JSON name (not .yml/.yaml: the tools write JSON) in a
folder that exists and is writable. Checked before any work, so that a slow run does not fail at its end. */
void checkSceneOutput(const std::string& option, const std::string& path);

/** Writes the edited tree to @p path atomically after reading it back with the library's reader (a tool must
never write a scene that `fit` refuses); the players left without a key-frame are dropped first. */
void writeEditedScene(EditedScene& edit, const std::string& path);

}  // namespace sportpose_cli

#endif
