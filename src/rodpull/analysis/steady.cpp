#include "rodpull/analysis/steady.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/core.h>

#include "rodpull/analysis/csv.hpp"
#include "rodpull/core/error.hpp"

namespace rodpull::analysis {

ForceRecord read_force_record(const std::string& path, const RecordColumns& columns) {
  const CsvTable t = read_csv(path);
  const std::size_t ct = t.require_column(columns.time);
  const std::size_t cf = t.require_column(columns.force);
  int cz = -1;
  if (!columns.displacement.empty())
    cz = static_cast<int>(t.require_column(columns.displacement));
  else
    cz = t.column("displacement_m");
  ForceRecord r;
  r.source = path;
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    r.time_s.push_back(t.number(i, ct));
    r.force_N.push_back(t.number(i, cf));
    if (cz >= 0) r.displacement_m.push_back(t.number(i, static_cast<std::size_t>(cz)));
    if (i > 0 && !(r.time_s[i] > r.time_s[i - 1]))
      throw InputError(fmt::format("{}:{}: column '{}' = {} does not increase (previous {})", path, t.line_numbers[i],
                                   columns.time, r.time_s[i], r.time_s[i - 1]));
  }
  if (r.time_s.size() < 2)
    throw InputError(fmt::format("{}: {} samples; a record needs at least 2", path, r.time_s.size()));
  return r;
}

namespace {
struct MeanStd {
  double mean, std;
};
MeanStd mean_std(const std::vector<double>& x, std::size_t begin, std::size_t end) {
  const double n = static_cast<double>(end - begin);
  double s = 0;
  for (std::size_t i = begin; i < end; ++i) s += x[i];
  const double m = s / n;
  double ss = 0;
  for (std::size_t i = begin; i < end; ++i) ss += (x[i] - m) * (x[i] - m);
  return {m, end - begin > 1 ? std::sqrt(ss / (n - 1.0)) : 0.0};
}
}  // namespace

SteadyForce steady_force(const ForceRecord& r, double window_s) {
  if (!std::isfinite(window_s) || window_s <= 0)
    throw InputError(fmt::format("--window = {} s is out of range: it must be > 0", window_s));
  const std::size_t n = r.time_s.size();
  const double t_last = r.time_s.back();
  const double duration = t_last - r.time_s.front();
  if (!(duration > window_s))
    throw InputError(
        fmt::format("{}: --window = {} s is out of range: the record lasts only {} s", r.source, window_s, duration));
  std::size_t tail = n;
  while (tail > 0 && r.time_s[tail - 1] >= t_last - window_s) --tail;
  if (n - tail < 2)
    throw InputError(
        fmt::format("{}: only {} sample(s) in the last --window = {} s; need >= 2", r.source, n - tail, window_s));
  const MeanStd end = mean_std(r.force_N, tail, n);
  const double band = 3.0 * end.std;
  auto inside = [&](double f) {
    const double d = std::abs(f - end.mean);
    return band > 0 ? d < band : d <= 0.0;
  };
  std::size_t first = n;
  while (first > 0 && inside(r.force_N[first - 1])) --first;
  if (first == n)
    throw InputError(
        fmt::format("{}: the last sample F = {} N lies outside F_end ± 3 sigma_end = "
                    "{} ± {} N, so the record has no steady window",
                    r.source, r.force_N.back(), end.mean, band));
  const MeanStd steady = mean_std(r.force_N, first, n);
  return {steady.mean, steady.std, r.time_s[first], t_last, end.mean, end.std, first, n - first};
}

std::optional<YieldPoint> find_yield(const ForceRecord& r) {
  if (r.displacement_m.empty()) return std::nullopt;
  const double z0 = r.displacement_m.front();
  const double travel = r.displacement_m.back() - z0;
  if (!(travel > 0)) return std::nullopt;
  std::size_t i = 0;
  while (i < r.displacement_m.size() && r.displacement_m[i] - z0 <= 0.01 * travel) ++i;
  if (i >= r.displacement_m.size()) return std::nullopt;
  // The 1 % crossing detects the slip robustly but lags its onset (by 5 s for the paper's 4 mm
  // at 8 μm/s). Step back to the first sample that rises above the static regime's scatter,
  // measured on the first half of the samples before the crossing.
  const std::size_t quiet = i / 2;
  if (quiet >= 3) {
    const MeanStd base = mean_std(r.displacement_m, 0, quiet);
    const double level = base.mean + 5.0 * base.std;
    while (i > quiet && r.displacement_m[i - 1] > level) --i;
  }
  YieldPoint y;
  y.index = i;
  y.time_s = r.time_s[i];
  y.force_N = r.force_N[i];
  y.travel_m = travel;
  if (i >= 2) {  // least-squares slope of the ramp over the static regime
    const double m = static_cast<double>(i);
    double st = 0, sf = 0;
    for (std::size_t k = 0; k < i; ++k) st += r.time_s[k], sf += r.force_N[k];
    st /= m, sf /= m;
    double stt = 0, stf = 0;
    for (std::size_t k = 0; k < i; ++k) {
      stt += (r.time_s[k] - st) * (r.time_s[k] - st);
      stf += (r.time_s[k] - st) * (r.force_N[k] - sf);
    }
    y.ramp_rate_N_s = stf / stt;
  }
  return y;
}

double steady_displacement(const ForceRecord& r, const SteadyForce& s) {
  if (r.displacement_m.empty()) return 0.0;
  double sum = 0;
  for (std::size_t i = s.first_index; i < r.displacement_m.size(); ++i) sum += r.displacement_m[i];
  return sum / static_cast<double>(s.sample_count) - r.displacement_m.front();
}

std::optional<PeriodMean> period_mean(const ForceRecord& r, double t0, double t1, double period) {
  const std::vector<double>& t = r.time_s;
  const std::vector<double>& f = r.force_N;
  if (t.size() < 2 || !(period > 0.0) || t0 < t.front() || t1 > t.back() || t1 <= t0) return std::nullopt;
  const auto n = static_cast<std::size_t>(std::floor((t1 - t0) / period * (1.0 + 1e-12)));
  if (n == 0) return std::nullopt;
  const double a = t1 - static_cast<double>(n) * period;
  // F linearly interpolated at time x (t.front() <= x <= t.back()).
  const auto at = [&](double x) {
    const auto k = static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), x) - t.begin());
    if (k == 0) return f.front();
    if (k >= t.size()) return f.back();
    const double w = (x - t[k - 1]) / (t[k] - t[k - 1]);
    return f[k - 1] + w * (f[k] - f[k - 1]);
  };
  double integral = 0.0, prev_t = a, prev_f = at(a);
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (t[k] <= a) continue;
    if (t[k] > t1) break;
    integral += 0.5 * (prev_f + f[k]) * (t[k] - prev_t);
    prev_t = t[k];
    prev_f = f[k];
  }
  if (prev_t < t1) integral += 0.5 * (prev_f + at(t1)) * (t1 - prev_t);
  return PeriodMean{integral / (t1 - a), n, a};
}

}  // namespace rodpull::analysis
