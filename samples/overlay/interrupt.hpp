// This file is part of sportpose. Ctrl-C for sportpose_overlay: a request to stop early, never a kill.
#ifndef SPORTPOSE_OVERLAY_INTERRUPT_HPP
#define SPORTPOSE_OVERLAY_INTERRUPT_HPP

namespace sportpose_overlay {

/** @brief Makes SIGINT and SIGTERM set a flag instead of ending the process, so that the encoder is flushed and
the MP4 finished: an interrupted run leaves a valid, shorter file. */
void installInterruptHandler();
//! Whether SIGINT or SIGTERM arrived.
bool interrupted();
/** @brief For AVFormatContext::interrupt_callback: returns 1 once interrupted, which makes libav abandon a blocking
read (a pipe or a network stream that has no more data yet). */
int interruptCallback(void* unused);

}  // namespace sportpose_overlay

#endif
