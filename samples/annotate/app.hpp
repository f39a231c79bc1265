// This file is part of sportpose. The annotator program: its options, the window loop, the replay mode and
// the live-fit measurement; sportpose_annotate.cpp only calls runAnnotator().
#ifndef SPORTPOSE_ANNOTATE_APP_HPP
#define SPORTPOSE_ANNOTATE_APP_HPP

namespace sportpose_annotate {

//! The whole program; returns the exit code (0 done, 2 bad arguments or unreadable input).
int runAnnotator(int argc, char** argv);

}  // namespace sportpose_annotate

#endif
