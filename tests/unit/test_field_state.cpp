// The field averages of a withdrawal survive a checkpoint: restored from the saved state, an
// accumulator gives the same averages as one that was never interrupted.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "rodpull/core/error.hpp"
#include "rodpull/io/fields_h5.hpp"
#include "rodpull_test/fixtures.hpp"

namespace rodpull::test {
namespace {

measure::FieldSetup small_setup() {
  measure::FieldSetup f;
  f.rod_diameter = 1.125e-3;
  f.radial_origin = "axis";
  f.grid.surface_z = 10e-3;
  f.grid.depth = measure::windows_up_to(10e-3, 1e-3, 2e-3);
  f.grid.radial = measure::windows_up_to(5e-3, 1e-3, 2.55e-3);
  f.rod_bins = {10e-3, 1e-3, 6};
  return f;
}

void expect_same(const std::vector<double>& a, const std::vector<double>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (std::isnan(a[k])) {
      EXPECT_TRUE(std::isnan(b[k])) << k;
    } else {
      EXPECT_EQ(a[k], b[k]) << k;
    }
  }
}

TEST(FieldState, ResumedAccumulatorAveragesTheSameFrames) {
  // A colliding cluster: grains in many windows, loads that change from frame to frame.
  Simulation sim = colliding_cluster(4);
  const Simulation bed = sim;
  const measure::FieldSetup setup = small_setup();
  measure::FieldAccumulator whole(setup, bed), interrupted(setup, bed);
  const double dt = sim.config().dt;
  const auto path = (std::filesystem::temp_directory_path() / "rodpull_field_state.h5").string();
  int k = 1;
  for (; k <= 300; ++k) {
    sim.run(5);
    whole.frame(k * 5 * dt, sim);
    interrupted.frame(k * 5 * dt, sim);
  }
  io::write_field_state(path, interrupted);
  measure::FieldAccumulator resumed(setup, bed);  // a new process: only the file carries the past
  io::read_field_state(path, resumed);
  for (; k <= 600; ++k) {
    sim.run(5);
    whole.frame(k * 5 * dt, sim);
    resumed.frame(k * 5 * dt, sim);
  }
  const auto a = whole.finish(1000 * dt, 3000 * dt, 5e-3);
  const auto b = resumed.finish(1000 * dt, 3000 * dt, 5e-3);
  EXPECT_GT(a.frames_averaged, 100u);
  EXPECT_EQ(a.frames_averaged, b.frames_averaged);
  expect_same(a.steady_map_mean, b.steady_map_mean);
  expect_same(a.steady_map_count, b.steady_map_count);
  expect_same(a.rod_steady_mean, b.rod_steady_mean);
  EXPECT_EQ(whole.map_blocks().blocks().size(), resumed.map_blocks().blocks().size());
  EXPECT_EQ(whole.map_blocks().frames_per_block(), resumed.map_blocks().frames_per_block());

  // A state for another window layout is refused.
  measure::FieldSetup other = setup;
  other.grid.radial = measure::windows_up_to(8e-3, 1e-3, 2.55e-3);
  measure::FieldAccumulator wrong(other, sim);
  EXPECT_THROW(io::read_field_state(path, wrong), RunError);
  std::filesystem::remove(path);
  EXPECT_THROW(io::read_field_state(path, wrong), InputError);
}

}  // namespace
}  // namespace rodpull::test
