// Packing-fraction control end to end (slow: about 15 small-bed preparations and a tap scan, 2-4
// minutes on one core; built and registered with -DRODPULL_SLOW_TESTS=ON, label "slow"). Beds
// prepared with preparation.target_phi_core reach phi_core within +-0.003 of the target,
// measured on the prepared bed (preparation.json) with the exact sphere-region volumes of spec
// §4.2: 0.59-0.61 by the deposition friction, 0.63 by tapping.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "rodpull_test/cli.hpp"

namespace rodpull {
namespace {

namespace fs = std::filesystem;

TEST(PackingTargets, SmallContainerReachesEachTargetWithin0003) {
  const fs::path base = fs::temp_directory_path() / "rodpull_packing_targets";
  fs::remove_all(base);
  // A fresh cache: every calibration bed is prepared here.
  ::setenv("RODPULL_CACHE_DIR", (base / "cache").string().c_str(), 1);
  for (double target : {0.59, 0.60, 0.61, 0.63}) {
    const fs::path out = base / fmt::format("bed_{}", target);
    const auto o = test::run_cli(fmt::format(
        "prepare --out {} --set container.diameter_m=0.012 --set container.fill_height_m=0.02 --set "
        "rod.depth_m=0.008 --set preparation.relax_block_steps=5000 --set preparation.final_steps=5000 --set "
        "preparation.target_phi_core={}",
        out.string(), target));
    ASSERT_EQ(o.rc, 0) << o.output;
    const auto prep = nlohmann::json::parse(std::ifstream(out / "preparation.json"));
    const double phi = prep["phi_core"].get<double>();
    RecordProperty(fmt::format("phi_core_{}", target), fmt::format("{:.4f}", phi));
    const auto& cal = prep["calibration"];
    fmt::print("target {:.3f}: phi_core {:.4f}, knob {}, mu_prep {:.5g}, taps {}\n", target, phi,
               cal["knob"].get<std::string>(), cal["mu_prep"].get<double>(), prep["taps"].get<int>());
    EXPECT_NEAR(phi, target, 0.003) << o.output;
    // Above what friction reaches, the bed was tapped; below, not (the default protocol).
    EXPECT_EQ(prep["taps"].get<int>() > 0, target > 0.615) << o.output;
  }
  fs::remove_all(base);
}

}  // namespace
}  // namespace rodpull
