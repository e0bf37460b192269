#pragma once
/// \file Continuing an interrupted run (`rodpull resume DIR`), killed at any moment (SIGKILL
/// included), so that its timeseries, final state and results are identical, bit for bit, to
/// those of an uninterrupted run.
///
/// A withdrawal continues from checkpoints/latest.h5: the complete simulation (particle order,
/// pair list in its order with history, positions at the last build, wall history, rod
/// motion, step counter), the withdrawal's progress (which also fixes the force-control state:
/// the command R t follows from the step, the rod's speed is in its motion) and the lengths
/// of timeseries.csv.partial and the dump at that moment. The outputs are cut back to those
/// lengths; the rows after the checkpoint are computed again and come out identical.
/// Preparation has no checkpoints: a run killed before its bed was complete prepares again from
/// the start (the preparation is deterministic, so the bed is the same).
#include <cstdint>
#include <filesystem>
#include <string>

#include "rodpull/io/state_h5.hpp"
#include "rodpull/run/experiment.hpp"

namespace rodpull::run {

/// The checkpoint record of a withdrawal `done` steps in: progress and the output lengths on
/// disk now (call after flushing the timeseries).
io::WithdrawalCheckpoint checkpoint_of(std::uint64_t start_step, std::uint64_t done,
                                       const std::filesystem::path& timeseries, const std::filesystem::path& dump);

/// Cut the timeseries and the dump back to their lengths at the checkpoint. RunError if either
/// is shorter than recorded (the directory lost data; nothing is changed then).
void resume_outputs(const std::filesystem::path& timeseries, const std::filesystem::path& dump,
                    const io::WithdrawalCheckpoint& c);

}  // namespace rodpull::run
