#pragma once
// Collision time, restitution and stable time step of the contact laws (SPEC §3).
// Classic bug source in DEM codes, so each formula here has a unit test against its
// closed form and against a simulated collision.
#include <cmath>
#include <limits>

#include "grainline/contact/contact_params.hpp"
#include "grainline/core/constants.hpp"
#include "grainline/core/error.hpp"

namespace grainline::contact {

/// Duration of a head-on linear spring-dashpot collision, paper eq. (8) written with the
/// effective mass: t_c = pi / sqrt(k_n/m_eff - gamma_n^2/4). (The paper's 2 k_n/m is
/// k_n/m_eff for two equal particles of mass m.) Infinite if overdamped.
inline double hooke_collision_time(double kn, double gamma_n, double m_eff) {
  const double w2 = kn / m_eff - 0.25 * gamma_n * gamma_n;
  if (w2 <= 0) return std::numeric_limits<double>::infinity();
  return k_pi / std::sqrt(w2);
}

/// Normal restitution of the linear law: e = exp(-gamma_n t_c / 2). It holds exactly
/// because the LAMMPS law does not clip the attractive dashpot force at separation.
inline double hooke_restitution(double kn, double gamma_n, double m_eff) {
  const double tc = hooke_collision_time(kn, gamma_n, m_eff);
  return std::isfinite(tc) ? std::exp(-0.5 * gamma_n * tc) : 0.0;
}

/// The gamma_n (per unit m_eff) that gives restitution e for a pair of effective mass m_eff:
/// inverting e = exp(-gamma t_c/2) gives gamma = 2 sqrt(k/m_eff) (-ln e)/sqrt(pi^2 + ln^2 e).
inline double hooke_gamma_for_restitution(double e, double kn, double m_eff) {
  require(e > 0 && e <= 1, "restitution coefficient ", e, " must lie in (0, 1]");
  const double l = -std::log(e);
  return 2.0 * std::sqrt(kn / m_eff) * l / std::sqrt(k_pi * k_pi + l * l);
}

/// Duration of an undamped Hertz collision (F = K delta^{3/2}, K = k_n sqrt(R_eff) in the
/// LAMMPS convention) at impact speed v: t_c = 2.9432 delta_max / v, with
/// delta_max = (5 m_eff v^2 / (4 K))^{2/5}. (2.9432 = 2 * int_0^1 dx / sqrt(1 - x^{5/2}).)
inline double hertz_collision_time(double kn, double r_eff, double m_eff, double v) {
  require(v > 0, "hertz_collision_time: impact speed must be > 0 (it sets the contact time)");
  const double K = kn * std::sqrt(r_eff);
  const double dmax = std::pow(1.25 * m_eff * v * v / K, 0.4);
  return 2.9432 * dmax / v;
}

/// Largest overlap of an undamped Hertz collision at impact speed v.
inline double hertz_max_overlap(double kn, double r_eff, double m_eff, double v) {
  return std::pow(1.25 * m_eff * v * v / (kn * std::sqrt(r_eff)), 0.4);
}

/// Stability limit of velocity Verlet (and symplectic Euler) on one undamped contact of
/// stiffness k: dt < 2 / omega with omega^2 = k_eff / m_eff. The tangential spring with
/// rotation couples as a mode of stiffness 3.5 k_t for spheres (I = 2/5 m r^2: the
/// tangential contact-point displacement has inverse inertia 1/m_eff + r_i^2/I_i +
/// r_j^2/I_j = 3.5/m_eff), which equals k_n for the usual k_t = 2/7 k_n.
/// A particle with several contacts is stiffer; that limit is caught at run time.
inline double verlet_critical_dt(double k_eff, double m_eff) {
  return 2.0 / std::sqrt(k_eff / m_eff);
}

}  // namespace grainline::contact
