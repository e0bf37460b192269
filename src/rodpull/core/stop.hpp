#pragma once
/// \file A stop asked by a signal (SIGINT, SIGTERM), seen by every long phase between chunks of
/// steps: the withdrawal checkpoints and ends, a preparation or a calibration ends at once
/// (nothing of it is kept: it is prepared again from the start).
#include <atomic>
#include <string>

#include "rodpull/core/error.hpp"

namespace rodpull {

/// The signal that asked to stop, 0 while none did.
inline std::atomic<int>& stop_signal() {
  static std::atomic<int> s{0};
  return s;
}

/// RunError (exit 2) when a stop was asked; `phase` names what was interrupted.
inline void throw_if_stopped(const char* phase) {
  if (const int sig = stop_signal().load(); sig != 0)
    throw RunError(std::string("interrupted by signal ") + std::to_string(sig) + " during the " + phase +
                   " (nothing of it is kept; run the command again, or `rodpull resume DIR` for a run directory)");
}

}  // namespace rodpull
