// SPDX-License-Identifier: MIT
#pragma once
/// \file robust_kernel.hpp
/// Robust kernels (M-estimators) applied to the squared whitened residual s = ‖e‖².
///
/// A factor with kernel ρ contributes ½ρ(s) to the cost; ρ(s) ≈ s for small s, so inliers cost
/// what they cost without a kernel. Optimisers use iteratively re-weighted least squares: at each
/// linearisation the factor's whitened rows are scaled by √w with w = ρ'(s) (Triggs et al., "Bundle
/// adjustment — a modern synthesis", 2000, §4.3, first-order form). With k the kernel's parameter
/// (in units of σ, since the residual is whitened):
///
/// | kernel        | ρ(s)                                     | w = ρ'(s)                     |
/// |---------------|------------------------------------------|-------------------------------|
/// | None          | s                                        | 1                             |
/// | Huber         | s (√s ≤ k); 2k√s − k² (else)             | 1; k/√s                       |
/// | Cauchy        | k² ln(1 + s/k²)                          | 1/(1 + s/k²)                  |
/// | GemanMcClure  | k² s/(k² + s)                            | k⁴/(k² + s)²                  |
/// | Tukey         | k²/3 (1 − (1 − s/k²)³) (s ≤ k²); k²/3     | (1 − s/k²)²; 0                |
/// | DCS           | s (s ≤ Φ); 3Φ − 4Φ²/(Φ + s) (else)       | 1; (2Φ/(Φ + s))²              |
///
/// DCS is dynamic covariance scaling (Agarwal et al., ICRA 2013), the closed-form solution of
/// switchable constraints: the information of a factor is scaled by s_c² with
/// s_c = min(1, 2Φ/(Φ + χ²)); its parameter Φ is given as k² (so k is in σ like the others).
/// Its ρ is the integral of that weight, so cost and weights agree.

#include <charconv>
#include <cmath>
#include <string>
#include <system_error>

#include <canyon/util/error.hpp>

namespace canyon {

enum class KernelKind : unsigned char { None, Huber, Cauchy, GemanMcClure, Tukey, DCS };

inline const char* kernel_name(KernelKind k) {
  switch (k) {
    case KernelKind::None: return "none";
    case KernelKind::Huber: return "huber";
    case KernelKind::Cauchy: return "cauchy";
    case KernelKind::GemanMcClure: return "geman-mcclure";
    case KernelKind::Tukey: return "tukey";
    case KernelKind::DCS: return "dcs";
  }
  return "?";
}

/// A kernel is a small value (kind and parameter); evaluating it is a switch, not a virtual call.
class RobustKernel {
 public:
  constexpr RobustKernel() = default;
  RobustKernel(KernelKind kind, double k) : kind_(kind), k_(k) {
    if (kind != KernelKind::None && (!(k > 0.0) || !std::isfinite(k)))
      throw Error(std::string("canyon::RobustKernel: parameter of ") + kernel_name(kind) +
                  " must be positive and finite, got " + std::to_string(k));
  }
  static RobustKernel none() { return {}; }
  static RobustKernel huber(double k) { return {KernelKind::Huber, k}; }
  static RobustKernel cauchy(double k) { return {KernelKind::Cauchy, k}; }
  static RobustKernel geman_mcclure(double k) { return {KernelKind::GemanMcClure, k}; }
  static RobustKernel tukey(double k) { return {KernelKind::Tukey, k}; }
  /// Dynamic covariance scaling with Φ = k².
  static RobustKernel dcs(double k) { return {KernelKind::DCS, k}; }

  /// Parses "none", "huber:1.345", "cauchy:2", ... (default parameters when none is given). A given
  /// parameter must be a positive finite number ("C" locale); "none" takes none.
  static RobustKernel parse(const std::string& text) {
    const auto colon = text.find(':');
    const std::string name = text.substr(0, colon);
    double k = -1.0;
    if (colon != std::string::npos) {
      const char* b = text.data() + colon + 1;
      const char* e = text.data() + text.size();
      const auto r = std::from_chars(b, e, k);
      if (r.ec != std::errc() || r.ptr != e || b == e)
        throw Error("canyon::RobustKernel: bad parameter in '" + text + "' (expected a number > 0)");
      if (!(k > 0.0) || !std::isfinite(k))
        throw Error("canyon::RobustKernel: parameter in '" + text + "' must be positive and finite");
      if (name == "none") throw Error("canyon::RobustKernel: 'none' takes no parameter ('" + text + "')");
    }
    if (name == "none") return none();
    if (name == "huber") return huber(k > 0 ? k : 1.345);
    if (name == "cauchy") return cauchy(k > 0 ? k : 2.3849);
    if (name == "geman-mcclure" || name == "gm") return geman_mcclure(k > 0 ? k : 1.0);
    if (name == "tukey") return tukey(k > 0 ? k : 4.6851);
    if (name == "dcs") return dcs(k > 0 ? k : 1.0);
    throw Error("canyon::RobustKernel: unknown kernel '" + name +
                "' (none, huber, cauchy, geman-mcclure, tukey, dcs)");
  }

  KernelKind kind() const noexcept { return kind_; }
  double parameter() const noexcept { return k_; }

  /// ρ(s) for the squared whitened residual s.
  double rho(double s) const noexcept {
    const double k2 = k_ * k_;
    switch (kind_) {
      case KernelKind::None: return s;
      case KernelKind::Huber: {
        const double r = std::sqrt(s);
        return r <= k_ ? s : 2.0 * k_ * r - k2;
      }
      case KernelKind::Cauchy: return k2 * std::log1p(s / k2);
      case KernelKind::GemanMcClure: return k2 * s / (k2 + s);
      case KernelKind::Tukey: {
        if (s >= k2) return k2 / 3.0;
        const double u = 1.0 - s / k2;
        return s / 3.0 * (1.0 + u + u * u);  // = k²/3 (1 − u³), without cancellation
      }
      case KernelKind::DCS: return s <= k2 ? s : 3.0 * k2 - 4.0 * k2 * k2 / (k2 + s);
    }
    return s;
  }

  /// IRLS weight w = ρ'(s), in [0, 1].
  double weight(double s) const noexcept {
    const double k2 = k_ * k_;
    switch (kind_) {
      case KernelKind::None: return 1.0;
      case KernelKind::Huber: {
        const double r = std::sqrt(s);
        return r <= k_ ? 1.0 : k_ / r;
      }
      case KernelKind::Cauchy: return 1.0 / (1.0 + s / k2);
      case KernelKind::GemanMcClure: {
        const double d = k2 + s;
        return k2 * k2 / (d * d);
      }
      case KernelKind::Tukey: {
        if (s >= k2) return 0.0;
        const double u = 1.0 - s / k2;
        return u * u;
      }
      case KernelKind::DCS: {
        if (s <= k2) return 1.0;
        const double sc = 2.0 * k2 / (k2 + s);
        return sc * sc;
      }
    }
    return 1.0;
  }

 private:
  KernelKind kind_ = KernelKind::None;
  double k_ = 0.0;
};

}  // namespace canyon
