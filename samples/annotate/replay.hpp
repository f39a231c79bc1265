// This file is part of sportpose. The replay of recorded events: mouse and key events read from a JSON file
// and fed to the same handlers as the window's, with no window (tests, screenshots).
#ifndef SPORTPOSE_ANNOTATE_REPLAY_HPP
#define SPORTPOSE_ANNOTATE_REPLAY_HPP

#include <string>

#include "session.hpp"

namespace sportpose_annotate {

/** @brief Feeds the events of @p text (JSON) to @p session, calling Session::update() after each one.

The file is `{"events": [...]}` or the list alone; each event is one object:
- `{"key": "f"}`: a key by name (see keyFromName()) or `{"key": 65363}` a raw cv::waitKeyEx() code;
- `{"text": "40 20\n"}`: every character as a key (`\n` is Return);
- `{"mouse": "down"|"up"|"move"|"click"|"drag", "x": .., "y": .., "button": "left"|"right"|"middle"}`
  in image pixels of the frame view; `"move"` with `"buttons": "left"` holds the button; `"click"` is down +
  up; `"drag"` is down at x, y, moves in `"steps"` (default 5) to `"to": [x, y]` and up there. With
  `"window": "3d"` the event goes to the 3D view (wheel: `"mouse": "wheel", "delta": 120`);
- `{"frame": 12}`: the trackbar moved to frame 12;
- `{"advance_seconds": 61}`: the autosave clock goes on (no waiting).
Throws std::runtime_error naming @p name, the event index and the problem on a malformed event.
@return the replay clock at the end, seconds
*/
double replayEvents(Session& session, const std::string& text, const std::string& name);

//! replayEvents() on the contents of @p path; throws std::runtime_error when it cannot be read.
double replayFile(Session& session, const std::string& path);

}  // namespace sportpose_annotate

#endif
