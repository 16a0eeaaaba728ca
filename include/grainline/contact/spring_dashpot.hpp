#pragma once
// The spring-dashpot-slider contact law of the paper (Supp. Note 1, eqs. 1-6), with the
// exact semantics of LAMMPS `pair gran/hooke/history` and `gran/hertz/history` (SPEC §3a).
// A law is a small value type: parameters, a per-contact State (empty for a frictionless
// law, so it costs nothing), and one pure function evaluate() used for pairs and walls.
#include <algorithm>
#include <cmath>
#include <string>
#include <type_traits>

#include "grainline/contact/contact_params.hpp"
#include "grainline/contact/collision_time.hpp"
#include "grainline/core/vec.hpp"

namespace grainline::contact {

/// F = k delta: the linear (Hookean) spring.
struct LinearSpring {
  static constexpr const char* name = "hooke";
  static constexpr bool needs_r_eff = false;
  static double scale(double /*overlap*/, double /*r_eff*/) { return 1.0; }
  /// Elastic energy of the normal spring at this overlap.
  static double normal_energy(double kn, double overlap, double /*r_eff*/) {
    return 0.5 * kn * overlap * overlap;
  }
};

/// Hertz: every force of the linear law multiplied by sqrt(delta R_eff) (paper eqs. 9-10),
/// as LAMMPS `gran/hertz/history` does; the normal force is k_n sqrt(R_eff) delta^{3/2}.
struct HertzSpring {
  static constexpr const char* name = "hertz";
  static constexpr bool needs_r_eff = true;
  static double scale(double overlap, double r_eff) { return std::sqrt(overlap * r_eff); }
  static double normal_energy(double kn, double overlap, double r_eff) {
    return 0.4 * kn * std::sqrt(r_eff) * overlap * overlap * std::sqrt(overlap);
  }
};

/// Per-contact state of a frictional contact: the tangential spring displacement xi,
/// integrated from first touch and kept in the tangent plane.
template <int D>
struct TangentialHistory {
  Vec<D> xi = Vec<D>::Zero();
  bool is_zero() const { return xi.isZero(0.0); }
  /// The same contact seen from the other particle (i <-> j): xi changes sign.
  TangentialHistory mirrored() const { return {-xi}; }
};

/// State of a frictionless contact: nothing (an empty type; storage is skipped).
struct NoHistory {
  bool is_zero() const { return true; }
  NoHistory mirrored() const { return {}; }
};

/// Coulomb slider on a history spring (Cundall-Strack), LAMMPS `history` semantics.
struct CoulombFriction {
  static constexpr bool frictional = true;
  static constexpr const char* name = "history";
  template <int D>
  using State = TangentialHistory<D>;
};

/// No tangential force at all.
struct NoFriction {
  static constexpr bool frictional = false;
  static constexpr const char* name = "frictionless";
  template <int D>
  using State = NoHistory;
};

/// What the kernel needs to know about one contact. i is the particle the force acts on,
/// j the partner (a particle, or a wall: infinite mass and radius, at rest).
template <int D>
struct ContactKinematics {
  Vec<D> n;          // unit normal from j to i
  double overlap;    // R_i + R_j - |x_ij| > 0
  Vec<D> v_rel;      // v_i - v_j (centres)
  Spin<D> w_rel;     // R_i w_i + R_j w_j
};

/// What a pair's law needs that does not change while the pair lives: its dashpot
/// coefficients (gamma m_eff, so restitution-based damping costs nothing per step) and,
/// for Hertz, R_eff. The simulation computes them once per neighbour-list build.
template <bool WithRadius>
struct PairCoefficients {
  double cn;     // gamma_n m_eff, kg/s
  double ct;     // gamma_t m_eff, kg/s
  double r_eff;  // R_i R_j / (R_i + R_j); R_i for a wall
};
template <>
struct PairCoefficients<false> {
  double cn;
  double ct;
};

/// Force of the contact on i: fn along n (> 0 repulsive; the dashpot may make it
/// negative at the end of a contact: LAMMPS does not clip it) plus the tangential ft.
template <int D>
struct ContactForce {
  double fn;
  Vec<D> ft;
};

/// Energy bookkeeping of contacts, filled only when the simulation asks for it.
struct DissipationLedger {
  double normal_dashpot = 0;  // J dissipated by the normal dashpot
  double tangential = 0;      // J dissipated by the tangential dashpot and the slider
};

template <class Spring, class Friction>
class SpringDashpot {
 public:
  using spring_type = Spring;
  using friction_type = Friction;
  template <int D>
  using State = typename Friction::template State<D>;
  using Coefficients = PairCoefficients<Spring::needs_r_eff>;
  static constexpr bool frictional = Friction::frictional;

  SpringDashpot() : SpringDashpot(ContactParams::paper_default()) {}
  explicit SpringDashpot(const ContactParams& p) : p_(p) {
    p_.validate();
    require(!(std::is_same_v<Spring, HertzSpring> && p.restitution > 0),
            "restitution-based damping is defined for the linear spring only; give gamma_n "
            "for the Hertz law");
    if constexpr (!Friction::frictional) {
      p_.mu = 0;
      p_.kt = 0;
      p_.gamma_t = 0;
    }
  }

  const ContactParams& params() const { return p_; }
  static std::string name() { return std::string(Spring::name) + "/" + Friction::name; }

  /// Per-unit-mass normal damping of a pair with effective mass m_eff.
  double gamma_n(double m_eff) const {
    return p_.restitution > 0 ? hooke_gamma_for_restitution(p_.restitution, p_.kn, m_eff)
                              : p_.gamma_n;
  }
  double gamma_t(double m_eff) const {
    return p_.restitution > 0 ? p_.gamma_t_ratio * gamma_n(m_eff) : p_.gamma_t;
  }

  /// Head-on collision time of a pair (linear spring: exact; Hertz: undamped, at speed v).
  double collision_time(double m_eff, double r_eff = 0, double impact_speed = 0) const {
    if constexpr (std::is_same_v<Spring, LinearSpring>) {
      (void)r_eff;
      (void)impact_speed;
      return hooke_collision_time(p_.kn, gamma_n(m_eff), m_eff);
    } else {
      return hertz_collision_time(p_.kn, r_eff, m_eff, impact_speed);
    }
  }

  /// Effective stiffness that sets the fastest mode of one contact: max(k_n, 3.5 k_t) for
  /// the linear spring; for Hertz the tangent stiffness 1.5 k_n sqrt(R_eff delta_max) at
  /// the largest overlap of an impact at impact_speed (and the same factor on k_t).
  double stiffness(double m_eff, double r_eff, double impact_speed) const {
    double s = 1.0;
    if constexpr (std::is_same_v<Spring, HertzSpring>)
      s = 1.5 * std::sqrt(r_eff * hertz_max_overlap(p_.kn, r_eff, m_eff, impact_speed));
    return s * std::max(p_.kn, 3.5 * p_.kt);
  }

  /// Constants of a pair with effective mass m_eff (m_i m_j/(m_i + m_j); the mobile
  /// particle's mass against a fixed particle or a wall) and effective radius r_eff.
  Coefficients coefficients(double m_eff, double r_eff) const {
    Coefficients c;
    c.cn = gamma_n(m_eff) * m_eff;
    c.ct = gamma_t(m_eff) * m_eff;
    if constexpr (Spring::needs_r_eff) c.r_eff = r_eff;
    else (void)r_eff;
    return c;
  }

  /// The contact force on i, updating the tangential history the way LAMMPS does
  /// (SPEC §3a): xi += v_tr dt, then projected on the tangent plane; F_t = -(k_t xi +
  /// m_eff gamma_t v_tr), capped at mu |F_n| with xi rescaled to match the capped force.
  template <int D, bool Ledger = false>
  ContactForce<D> evaluate(const ContactKinematics<D>& k, const Coefficients& c, State<D>& s, double dt,
                           DissipationLedger* ledger = nullptr) const {
    const double vn = k.v_rel.dot(k.n);
    double scale = 1.0;
    if constexpr (Spring::needs_r_eff) scale = Spring::scale(k.overlap, c.r_eff);
    ContactForce<D> out;
    out.fn = scale * (p_.kn * k.overlap - c.cn * vn);
    if constexpr (Ledger) ledger->normal_dashpot += scale * c.cn * vn * vn * dt;

    if constexpr (Friction::frictional) {
      if (p_.mu == 0) {  // a frictionless wall with a frictional law type
        out.ft.setZero();
        return out;
      }
      // Relative velocity of the contact points (paper eq. 3; spin included).
      const Vec<D> vtr = k.v_rel - vn * k.n - DimTraits<D>::spin_cross(k.w_rel, k.n);
      [[maybe_unused]] double u_before = 0;
      if constexpr (Ledger) u_before = 0.5 * scale * p_.kt * s.xi.squaredNorm();
      s.xi += vtr * dt;
      // LAMMPS tests |xi| != 0 after the increment, before the projection.
      const bool nonzero = s.xi.squaredNorm() != 0.0;
      s.xi -= s.xi.dot(k.n) * k.n;
      out.ft = -scale * (p_.kt * s.xi + c.ct * vtr);
      const double fs2 = out.ft.squaredNorm();
      const double fmax = p_.mu * std::abs(out.fn);
      if (fs2 > fmax * fmax) {
        if (nonzero) {
          const double ratio = fmax / std::sqrt(fs2);
          const Vec<D> damp = (c.ct / p_.kt) * vtr;
          s.xi = ratio * (s.xi + damp) - damp;
          out.ft *= ratio;
        } else {
          out.ft.setZero();
        }
      }
      if constexpr (Ledger) {
        const double u_after = 0.5 * scale * p_.kt * s.xi.squaredNorm();
        ledger->tangential += -out.ft.dot(vtr) * dt - (u_after - u_before);
      }
    } else {
      out.ft.setZero();
    }
    return out;
  }

  /// Elastic energy stored in a contact (normal spring + tangential spring).
  template <int D>
  double elastic_energy(double overlap, double r_eff, const State<D>& s) const {
    double u = Spring::normal_energy(p_.kn, overlap, r_eff);
    if constexpr (Friction::frictional)
      u += 0.5 * Spring::scale(overlap, r_eff) * p_.kt * s.xi.squaredNorm();
    return u;
  }

  /// Energy that vanishes when a contact opens with a loaded tangential spring (the
  /// history is reset, as in LAMMPS): counted as dissipated by the ledger.
  template <int D>
  double released_energy(const State<D>& s) const {
    if constexpr (Friction::frictional && std::is_same_v<Spring, LinearSpring>)
      return 0.5 * p_.kt * s.xi.squaredNorm();
    else {
      (void)s;
      return 0.0;  // Hertz: the scale sqrt(delta R) -> 0 at separation
    }
  }

 private:
  ContactParams p_;
};

using HookeHistory = SpringDashpot<LinearSpring, CoulombFriction>;
using HertzHistory = SpringDashpot<HertzSpring, CoulombFriction>;
using HookeFrictionless = SpringDashpot<LinearSpring, NoFriction>;
using HertzFrictionless = SpringDashpot<HertzSpring, NoFriction>;

}  // namespace grainline::contact
