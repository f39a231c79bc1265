// This file is part of sportpose. Detections gathered into tracks (one person over frames) and tracks given to
// the scene's players by how near they come to the player's marks.
#ifndef SPORTPOSE_CLI_DETECTION_TRACKS_HPP
#define SPORTPOSE_CLI_DETECTION_TRACKS_HPP

#include <map>
#include <string>
#include <vector>

#include <opencv2/sportpose/scene.hpp>

#include "detections.hpp"

namespace sportpose_cli {

//! One person over frames: at most one detection per frame, in frame order.
struct DetectionTrack
{
    std::string id;                          //!< the detector's track id; "" for a track linked here
    std::vector<const Detection*> detections;
};

/** Tracks of @p detections: those with a track id by their id (two detections of one id on one frame are a
CliError naming both), the others linked frame to frame, each to the nearest detection of the frame before (up
to kMaxGap frames back) whose points lie within half the person's size. */
std::vector<DetectionTrack> detectionTracks(const std::vector<Detection>& detections);

/** The tracks each player gets (indices into @p tracks, per index of @p players): a track goes to the player
whose marks it comes nearest, measured on the frames where both are (else on the nearest frames up to kMaxGap
apart), as the median distance of their common points over the size of the player's marks, if that is below a
half; the nearest pairs first, and a player takes no two tracks that share a frame.
@param players the players that may take tracks (indices into scene.players; an index past the end stands for a
new player without marks, which takes the only track when there is one) */
std::map<size_t, std::vector<size_t>> assignTracks(const std::vector<DetectionTrack>& tracks,
                                                   const cv::sportpose::Scene& scene,
                                                   const std::vector<size_t>& players);

//! Frames a track may skip and still be one track or be compared with a mark.
const long long kMaxGap = 5;

}  // namespace sportpose_cli

#endif
