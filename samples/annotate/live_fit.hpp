// This file is part of sportpose. The live-fit driver: after each change of the scene the library solves it
// again, so that the annotator draws the fit while the user marks.
#ifndef SPORTPOSE_ANNOTATE_LIVE_FIT_HPP
#define SPORTPOSE_ANNOTATE_LIVE_FIT_HPP

#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/sportpose/player_fitter.hpp>
#include <opencv2/sportpose/reconstruction.hpp>
#include <opencv2/sportpose/scene.hpp>

namespace sportpose_annotate {

//! A solve of the scene: of the current frame only (quick) or of the whole scene (full).
struct FitResult
{
    bool ok = false;        //!< `reconstruction` holds a solve of the current scene
    bool complete = false;  //!< the full solve (every frame, body dimensions fitted); else the current frame only
    cv::sportpose::Reconstruction reconstruction;
    std::string message;                 //!< why there is no fit (a scene error, nothing solvable yet)
    std::vector<std::string> warnings;   //!< failed key-frames, parts of the scene left out
    double milliseconds = 0;             //!< wall time of this solve
    int solves = 0;                      //!< results so far (quick and full): a new one means "redraw"
    bool pending = false;                //!< a quick result while the full solve of this scene runs
};

/** @brief Solves the scene again when it changed, in two stages.

The full solve (parseScene() then reconstructScene(): every camera, the body dimensions of every player over
all its key-frames, the interpolation of every frame) is what a save writes, but it takes seconds on a scene of
20 key-frames since the body-dimension fit re-solves every key-frame for each of its numeric derivatives. So
after every change the current frame is solved first, synchronously: the cameras, then each player marked at
this frame with PlayerFitter::fitKeyframe() — with the body dimensions of the last full solve when there is one,
else the stature (or the prior) — and each ball. When this key-frame was solved before, that solve is the warm
start: its pose starts the IK, and its ray–sphere root choices are passed as depth hints for the joints the user
gave none, so that the fitter solves one candidate per limb instead of trying up to four (a drag rarely flips a
joint to the other side of its parent; the full solve, which chooses afresh, puts it right if it did). That is the quick result,
drawn at once. The full solve runs lazily: in a background thread (the window), synchronously (`FULL_SYNC`) or
only when saving (`FULL_ON_SAVE`, the replay's default so that tests stay fast); when it comes back for the
scene as it still is, result() is the full one.

Both stages work on the scene JSON a save would write, parsed back with parseScene(), so they validate and
solve exactly what `sportpose fit` gets from the saved file; the text is also the cache key (a selection, an
undo back to a solved state do not solve again).
*/
class LiveFit
{
public:
    enum FullFit
    {
        FULL_BACKGROUND = 0,  //!< in a worker thread
        FULL_SYNC,            //!< within update()
        FULL_ON_SAVE          //!< only in full()
    };
    explicit LiveFit(FullFit mode = FULL_BACKGROUND);
    ~LiveFit();
    LiveFit(const LiveFit&) = delete;
    LiveFit& operator=(const LiveFit&) = delete;

    //! Brings the result up to date with @p scene at @p frame (and picks up a finished background solve).
    const FitResult& update(const cv::sportpose::Scene& scene, int frame);
    //! What to draw: the full solve when it is of the current scene, else the quick one.
    const FitResult& result() const { return full_current_ ? full_ : quick_; }
    //! The full solve of @p scene, solved now unless the last one is of this very scene (what a save writes).
    const FitResult& full(const cv::sportpose::Scene& scene);
    //! A background solve is running.
    bool busy() const;
    const FitResult& quick() const { return quick_; }
    //! Wall time of the last quick (current frame) solve, ms.
    double lastQuickMilliseconds() const { return quick_ms_; }
    //! Wall time of the last full solve, ms (0 before the first).
    double lastFullMilliseconds() const { return full_.milliseconds; }
    FullFit mode() const { return mode_; }

private:
    FitResult solveQuick(const std::string& text, int frame);
    FitResult solveFull(const std::string& text) const;
    void worker();

    FullFit mode_;
    cv::Ptr<cv::sportpose::PlayerFitter> fitter_;
    std::string quick_text_;
    int quick_frame_ = -1;
    FitResult quick_;
    double quick_ms_ = 0;
    // The last solved pose of each (player id, frame), from either stage: the warm start of the next quick solve.
    struct Solved
    {
        cv::sportpose::BodyPose pose;
        std::vector<cv::Vec3d> features;
    };
    std::map<std::pair<std::string, int>, Solved> solved_;
    void remember(const cv::sportpose::Reconstruction& r, bool keyframes_only);
    std::string full_text_;  // the scene text `full_` belongs to
    FitResult full_;
    bool full_current_ = false;
    std::string current_text_;
    int solves_ = 0;

    // Background solve: the latest text asked for, and the result handed back.
    mutable std::mutex mutex_;
    std::condition_variable wake_;
    std::thread thread_;
    bool stop_ = false, running_ = false;
    std::string requested_, running_text_;
    std::unique_ptr<std::pair<std::string, FitResult>> finished_;
};

}  // namespace sportpose_annotate

#endif
