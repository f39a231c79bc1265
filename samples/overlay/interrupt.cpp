// This file is part of sportpose. Ctrl-C for sportpose_overlay.
#include "interrupt.hpp"

#include <csignal>

namespace sportpose_overlay {

namespace {

volatile std::sig_atomic_t g_interrupted = 0;

extern "C" void onInterrupt(int)
{
    g_interrupted = 1;
}

}  // namespace

void installInterruptHandler()
{
    struct sigaction action = {};
    action.sa_handler = onInterrupt;
    sigemptyset(&action.sa_mask);
    // No SA_RESTART: a blocking read returns EINTR, and libav asks interruptCallback() what to do.
    sigaction(SIGINT, &action, nullptr);
    sigaction(SIGTERM, &action, nullptr);
}

bool interrupted()
{
    return g_interrupted != 0;
}

int interruptCallback(void*)
{
    return g_interrupted ? 1 : 0;
}

}  // namespace sportpose_overlay
