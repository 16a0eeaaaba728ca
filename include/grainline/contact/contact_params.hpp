#pragma once
// Parameters of the spring-dashpot-slider contact (paper Supp. Note 1, SPEC §3).
#include <cmath>

#include "grainline/core/error.hpp"

namespace grainline::contact {

/// Parameters of one contact law, in the conventions of LAMMPS `pair gran/*/history`:
/// damping coefficients are per unit effective mass (1/s), so the dashpot force is
/// gamma * m_eff * v. For the Hertz spring, k_n and k_t are in N/m^(3/2) and every force
/// is multiplied by sqrt(overlap * R_eff).
struct ContactParams {
  double kn = 1e5;          // normal stiffness
  double kt = 2.0 / 7.0 * 1e5;  // tangential stiffness
  double gamma_n = 2750;    // normal damping, 1/s
  double gamma_t = 1375;    // tangential damping, 1/s
  double mu = 0.5;          // Coulomb friction coefficient
  /// If > 0, gamma_n is not used: each pair gets the damping that gives this normal
  /// restitution coefficient for its own effective mass (linear spring only), and
  /// gamma_t = gamma_t_ratio * that gamma_n. Answers the polydisperse-damping pitfall
  /// (constant gamma gives a restitution that depends on the pair's masses).
  double restitution = 0;
  double gamma_t_ratio = 0.5;

  bool frictional() const { return mu > 0 && kt > 0; }

  /// The paper's sets (SPEC §3): default (linear, k_n = 1e5), soft (1e4), stiff (1e6).
  static ContactParams paper_default() { return from_kn(1e5, 2750); }
  static ContactParams paper_soft() { return from_kn(1e4, 864); }
  static ContactParams paper_stiff() { return from_kn(1e6, 8698); }
  /// k_t = 2/7 k_n, gamma_t = gamma_n / 2, mu = 0.5, as in the paper.
  static ContactParams from_kn(double kn, double gamma_n, double mu = 0.5) {
    ContactParams p;
    p.kn = kn;
    p.kt = 2.0 / 7.0 * kn;
    p.gamma_n = gamma_n;
    p.gamma_t = 0.5 * gamma_n;
    p.mu = mu;
    return p;
  }
  /// Same stiffness and damping, no friction: a smooth frictionless wall (SPEC §3).
  ContactParams frictionless() const {
    ContactParams p = *this;
    p.mu = 0;
    p.kt = 0;
    p.gamma_t = 0;
    return p;
  }
  ContactParams with_mu(double m) const {
    ContactParams p = *this;
    p.mu = m;
    return p;
  }

  void validate(const char* what = "contact law") const {
    auto ok = [](double x) { return std::isfinite(x) && x >= 0; };
    require(std::isfinite(kn) && kn > 0, what, ": k_n = ", kn, " must be finite and > 0");
    require(ok(kt), what, ": k_t = ", kt, " must be finite and >= 0");
    require(ok(gamma_n), what, ": gamma_n = ", gamma_n, " must be finite and >= 0");
    require(ok(gamma_t), what, ": gamma_t = ", gamma_t, " must be finite and >= 0");
    require(ok(mu), what, ": mu = ", mu, " must be finite and >= 0");
    require(std::isfinite(restitution) && restitution >= 0 && restitution <= 1, what,
            ": restitution = ", restitution, " must lie in [0, 1] (0 = use gamma_n)");
    require(!(mu > 0 && kt == 0), what, ": mu = ", mu,
            " > 0 needs a tangential spring (k_t > 0); set mu = 0 for a frictionless contact");
  }
};

}  // namespace grainline::contact
