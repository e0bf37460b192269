#pragma once
/// \file The particle frames of a withdrawal, for the viewers a granular physicist uses:
/// - dumps/withdrawal.dump: LAMMPS text dump (Ovito; LAMMPS read_dump) with angular velocity
///   and torque (dump.hpp);
/// - dumps/contacts/step-<N>.dump: the contact network of each frame as a LAMMPS `dump local`
///   (Ovito loads it as bonds: columns id1 id2), the force on id1 from id2 split into its normal
///   and tangential parts;
/// - dumps/frames/step-<N>.h5 + .xdmf: every particle quantity (the stress tensor of Eq. 3
///   included) as HDF5 with an XDMF description of one frame, and dumps/withdrawal.xdmf, the
///   temporal collection of all frames that ParaView opens as one time series.
/// Each frame's files are written whole (temporary, rename); a resumed run removes the frames
/// after its checkpoint and writes them again, identically.
#include <cstdint>
#include <filesystem>

#include "rodpull/engine/simulation.hpp"
#include "rodpull/measure/stress.hpp"

namespace rodpull::io {

class FrameOutput {
 public:
  /// Frame times are counted from `origin_step`, the withdrawal's first step (the time_s of
  /// timeseries.csv).
  FrameOutput(std::filesystem::path dumps_dir, double container_radius, measure::StressOptions stress,
              std::uint64_t origin_step);
  /// Remove the per-frame files of steps after `step` (a resume from the checkpoint at `step`;
  /// the text dump is cut back by its byte count elsewhere) and every frame file (a new run).
  void keep_until(std::uint64_t step);
  void remove_all();
  /// One frame of the state of `sim` (its pairs' results current) in every format.
  void write(const Simulation& sim);

 private:
  /// withdrawal.xdmf listing every frame file on disk (frames of an earlier process of a resumed
  /// run included); a withdrawal neither adds nor removes particles, so all have `particles`.
  void write_collection(double dt, std::size_t particles) const;
  std::filesystem::path dir_;
  double container_radius_;
  std::uint64_t origin_step_;
  measure::StressOptions stress_;
};

}  // namespace rodpull::io
