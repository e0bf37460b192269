#include "rodpull/analysis/fit.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

#include <fmt/core.h>
#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_matrix.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <gsl/gsl_vector.h>

#include "rodpull/core/error.hpp"

namespace rodpull::analysis {
namespace {

using Residuals = std::function<void(const std::vector<double>& x, std::vector<double>& f)>;

struct Solution {
  std::vector<double> x;
  std::vector<double> cov;  // p×p, scaled by χ²/dof
  double chi2 = 0;
  std::size_t dof = 0;
  bool singular = false;
};

int gsl_residuals(const gsl_vector* x, void* data, gsl_vector* f) {
  const auto& model = *static_cast<const Residuals*>(data);
  std::vector<double> xv(x->size), fv(f->size);
  for (std::size_t i = 0; i < x->size; ++i) xv[i] = gsl_vector_get(x, i);
  model(xv, fv);
  for (std::size_t i = 0; i < f->size; ++i) {
    if (!std::isfinite(fv[i])) return GSL_EDOM;
    gsl_vector_set(f, i, fv[i]);
  }
  return GSL_SUCCESS;
}

/// Least squares by gsl_multifit_nlinear (trust region; Jacobian by GSL's finite differences).
Solution solve(const Residuals& model, std::size_t n, std::vector<double> x0, const char* what) {
  gsl_set_error_handler_off();  // report through status codes, never abort the program
  const std::size_t p = x0.size();
  gsl_multifit_nlinear_parameters params = gsl_multifit_nlinear_default_parameters();
  gsl_multifit_nlinear_workspace* w = gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &params, n, p);
  gsl_multifit_nlinear_fdf fdf{};
  fdf.f = gsl_residuals;
  fdf.df = nullptr;
  fdf.fvv = nullptr;
  fdf.n = n;
  fdf.p = p;
  fdf.params = const_cast<Residuals*>(&model);
  gsl_vector_view xv = gsl_vector_view_array(x0.data(), p);
  int info = 0;
  int status = gsl_multifit_nlinear_init(&xv.vector, &fdf, w);
  if (status == GSL_SUCCESS) status = gsl_multifit_nlinear_driver(500, 1e-12, 1e-12, 1e-12, nullptr, nullptr, &info, w);
  Solution s;
  if (status == GSL_SUCCESS) {
    const gsl_vector* x = gsl_multifit_nlinear_position(w);
    const gsl_vector* f = gsl_multifit_nlinear_residual(w);
    const double chi = gsl_blas_dnrm2(f);
    s.chi2 = chi * chi;
    s.dof = n - p;
    s.x.assign(x->data, x->data + p);
    gsl_matrix* cov = gsl_matrix_alloc(p, p);
    // Columns of J that are linearly dependent (relative 1e-10) come back as zero rows: the
    // parameter is not constrained, which is reported below rather than as a zero error.
    gsl_multifit_nlinear_covar(gsl_multifit_nlinear_jac(w), 1e-10, cov);
    const double scale = s.chi2 / static_cast<double>(s.dof);
    for (std::size_t i = 0; i < p; ++i) {
      if (!(gsl_matrix_get(cov, i, i) > 0) || !std::isfinite(gsl_matrix_get(cov, i, i))) s.singular = true;
      for (std::size_t j = 0; j < p; ++j) s.cov.push_back(gsl_matrix_get(cov, i, j) * scale);
    }
    gsl_matrix_free(cov);
  }
  gsl_multifit_nlinear_free(w);
  if (status != GSL_SUCCESS)
    throw InputError(
        fmt::format("law fit: the {} fit did not converge ({}); the data do not "
                    "constrain the law",
                    what, gsl_strerror(status)));
  if (s.singular)
    throw InputError(
        fmt::format("law fit: the data leave the {} fit's parameters unconstrained "
                    "(singular covariance)",
                    what));
  return s;
}

void require_points(std::size_t n, std::size_t p, const char* what) {
  if (n < p + 1)
    throw InputError(
        fmt::format("law fit: {} point(s) for the {} fit with {} parameters; need at "
                    "least {} (one residual degree of freedom for the standard errors)",
                    n, what, p, p + 1));
}

/// Eq. (7) with α fixed: y = ln(n (Dg/D)^α) = ln n0 − β ln(φc − φ), φc = φ_max + e^u so that
/// every point stays below φc during the iteration. Returns (n0, φc, β), their covariance,
/// χ² and dof.
struct Stage2 {
  double n0, phi_c, beta;
  double var[3][3];
  double chi2;
  std::size_t dof;
};

Stage2 fit_divergence(const std::vector<JamPoint>& pts, double alpha, const LawParameters& init, double phi_max) {
  const Residuals model = [&](const std::vector<double>& x, std::vector<double>& f) {
    const double phi_c = phi_max + std::exp(x[2]);
    for (std::size_t i = 0; i < pts.size(); ++i)
      f[i] = std::log(pts[i].n) + alpha * std::log(pts[i].size_ratio) - (x[0] - x[1] * std::log(phi_c - pts[i].phi));
  };
  const double phi_c0 = std::max(init.phi_c, phi_max + 0.005);
  const Solution s = solve(model, pts.size(), {std::log(init.n0), init.beta, std::log(phi_c0 - phi_max)}, "Eq. (7)");
  const double gap = std::exp(s.x[2]);
  if (gap < 1e-5)
    throw InputError(
        fmt::format("law fit: the fit drives phi_c onto the largest phi = {} (phi_c - "
                    "phi_max = {:.2g}); the data do not constrain the divergence",
                    phi_max, gap));
  Stage2 r{};
  r.n0 = std::exp(s.x[0]);
  r.beta = s.x[1];
  r.phi_c = phi_max + gap;
  // Delta method from (ln n0, β, u) to (n0, φc, β).
  const double jac[3][3] = {{r.n0, 0, 0}, {0, 0, gap}, {0, 1, 0}};
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      double v = 0;
      for (int k = 0; k < 3; ++k)
        for (int l = 0; l < 3; ++l) v += jac[a][k] * s.cov[static_cast<std::size_t>(k * 3 + l)] * jac[b][l];
      r.var[a][b] = v;
    }
  r.chi2 = s.chi2;
  r.dof = s.dof;
  return r;
}

/// α stage: ln n = −α ln(Dg/D) + a polynomial in φ common to all size ratios. The polynomial
/// stands for the unknown φ dependence without assuming Eq. (7), so α comes from the size-ratio
/// scaling alone, as in paper §4.2.
struct AlphaStage {
  double alpha, var;
  int degree;
};

AlphaStage fit_alpha(const std::vector<JamPoint>& pts) {
  std::vector<double> phis;
  for (const auto& q : pts) phis.push_back(q.phi);
  std::sort(phis.begin(), phis.end());
  const auto distinct = static_cast<int>(
      std::unique(phis.begin(), phis.end(), [](double a, double b) { return std::abs(a - b) < 1e-9; }) - phis.begin());
  const int degree = std::clamp(distinct - 1, 0, 3);
  double mean = 0, sd = 0;
  for (const auto& q : pts) mean += q.phi;
  mean /= static_cast<double>(pts.size());
  for (const auto& q : pts) sd += (q.phi - mean) * (q.phi - mean);
  sd = std::sqrt(sd / static_cast<double>(pts.size()));
  if (sd == 0) sd = 1;  // a single φ: the polynomial is a constant anyway
  const std::size_t p = static_cast<std::size_t>(degree) + 2;
  require_points(pts.size(), p, "alpha (size-ratio power law)");
  const Residuals model = [&](const std::vector<double>& x, std::vector<double>& f) {
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const double u = (pts[i].phi - mean) / sd;
      double poly = 0, power = 1;
      for (std::size_t k = 1; k < p; ++k, power *= u) poly += x[k] * power;
      f[i] = std::log(pts[i].n) - (poly - x[0] * std::log(pts[i].size_ratio));
    }
  };
  std::vector<double> x0(p, 0.0);
  x0[0] = 0.5;
  const Solution s = solve(model, pts.size(), x0, "alpha (size-ratio power law)");
  return {s.x[0], s.cov[0], degree};
}

}  // namespace

std::size_t count_size_ratios(const std::vector<JamPoint>& points) {
  std::vector<double> r;
  for (const auto& q : points) r.push_back(q.size_ratio);
  std::sort(r.begin(), r.end());
  return static_cast<std::size_t>(
      std::unique(r.begin(), r.end(), [](double a, double b) { return std::abs(a - b) <= 1e-6 * b; }) - r.begin());
}

FitResult fit_law(const std::vector<JamPoint>& pts, const FitOptions& opt) {
  if (opt.joint && opt.alpha) throw InputError("law fit: --joint fits alpha; it cannot be combined with --alpha");
  for (const auto& q : pts) {
    if (!(q.n > 0) || !std::isfinite(q.n))
      throw InputError(
          fmt::format("{}: n = {} is out of range: the fit needs n > 0 (a positive force)", q.source, q.n));
    if (!(q.size_ratio > 0) || !(q.phi > 0 && q.phi < 1))
      throw InputError(fmt::format("{}: phi = {}, Dg/D = {} are out of range", q.source, q.phi, q.size_ratio));
  }
  const bool alpha_free = !opt.alpha.has_value();
  const std::size_t ratios = count_size_ratios(pts);
  if (alpha_free && ratios < 2)
    throw InputError(
        fmt::format("law fit: {} size ratio Dg/D in the data; alpha needs at least 2 "
                    "(or fix it with --alpha)",
                    ratios));
  require_points(pts.size(), opt.joint ? 4 : 3, "Eq. (7)");
  double phi_min = 1, phi_max = 0;
  for (const auto& q : pts) phi_min = std::min(phi_min, q.phi), phi_max = std::max(phi_max, q.phi);
  if (phi_min >= opt.initial.phi_c)
    throw InputError(
        fmt::format("law fit: every phi ({} to {}) is at or above the initial phi_c = {}; "
                    "Eq. (7) holds only for phi < phi_c (pass --phi-c above the largest "
                    "phi to start the fit there)",
                    phi_min, phi_max, opt.initial.phi_c));

  FitResult res;
  res.points = pts.size();
  res.size_ratios = ratios;
  res.law = opt.initial;
  res.stderr_ = LawParameters{0, 0, 0, 0, 0};
  if (opt.joint) {
    // All four at once: ln n = ln n0 − α ln(Dg/D) − β ln(φc − φ), φc = φ_max + e^u.
    const Residuals model = [&](const std::vector<double>& x, std::vector<double>& f) {
      const double phi_c = phi_max + std::exp(x[3]);
      for (std::size_t i = 0; i < pts.size(); ++i)
        f[i] = std::log(pts[i].n) - (x[0] - x[1] * std::log(pts[i].size_ratio) - x[2] * std::log(phi_c - pts[i].phi));
    };
    const double phi_c0 = std::max(opt.initial.phi_c, phi_max + 0.005);
    const Solution s = solve(
        model, pts.size(), {std::log(opt.initial.n0), opt.initial.alpha, opt.initial.beta, std::log(phi_c0 - phi_max)},
        "joint Eq. (7)");
    const double gap = std::exp(s.x[3]);
    if (gap < 1e-5)
      throw InputError(
          fmt::format("law fit: the fit drives phi_c onto the largest phi = {}; the data "
                      "do not constrain the divergence",
                      phi_max));
    res.law.n0 = std::exp(s.x[0]);
    res.law.alpha = s.x[1];
    res.law.beta = s.x[2];
    res.law.phi_c = phi_max + gap;
    res.stderr_.n0 = res.law.n0 * std::sqrt(s.cov[0]);
    res.stderr_.alpha = std::sqrt(s.cov[5]);
    res.stderr_.beta = std::sqrt(s.cov[10]);
    res.stderr_.phi_c = gap * std::sqrt(s.cov[15]);
    res.method = "joint";
    res.dof = s.dof;
    res.rms_log_residual = std::sqrt(s.chi2 / static_cast<double>(s.dof));
    return res;
  }

  double alpha = 0, var_alpha = 0;
  if (alpha_free) {
    const AlphaStage a = fit_alpha(pts);
    alpha = a.alpha, var_alpha = a.var;
    res.alpha_stage_phi_degree = a.degree;
    res.method = "two-stage";
  } else {
    alpha = *opt.alpha;
    res.method = "alpha-fixed";
  }
  const Stage2 s = fit_divergence(pts, alpha, opt.initial, phi_max);
  double var[3] = {s.var[0][0], s.var[1][1], s.var[2][2]};
  if (alpha_free) {
    // Propagate var α: the stage-2 estimates move with the α they were given.
    const double h = std::max(1e-4, 0.1 * std::sqrt(var_alpha));
    const Stage2 up = fit_divergence(pts, alpha + h, opt.initial, phi_max);
    const Stage2 dn = fit_divergence(pts, alpha - h, opt.initial, phi_max);
    const double d[3] = {(up.n0 - dn.n0) / (2 * h), (up.phi_c - dn.phi_c) / (2 * h), (up.beta - dn.beta) / (2 * h)};
    for (int k = 0; k < 3; ++k) var[k] += d[k] * d[k] * var_alpha;
  }
  res.law.alpha = alpha;
  res.law.n0 = s.n0;
  res.law.phi_c = s.phi_c;
  res.law.beta = s.beta;
  res.stderr_.alpha = std::sqrt(var_alpha);
  res.stderr_.n0 = std::sqrt(var[0]);
  res.stderr_.phi_c = std::sqrt(var[1]);
  res.stderr_.beta = std::sqrt(var[2]);
  res.dof = s.dof;
  res.rms_log_residual = std::sqrt(s.chi2 / static_cast<double>(s.dof));
  return res;
}

}  // namespace rodpull::analysis
