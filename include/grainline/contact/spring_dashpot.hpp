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
#include "grainline/contact/lanes.hpp"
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
  /// Components (the engine moves them into SIMD lanes and checkpoints without naming them).
  static constexpr int k_components = D;
  double operator[](int a) const { return xi[a]; }
  double& operator[](int a) { return xi[a]; }
  bool is_zero() const { return xi.isZero(0.0); }
  /// The same contact seen from the other particle (i <-> j): xi changes sign.
  TangentialHistory mirrored() const { return {-xi}; }
};

/// State of a frictionless contact: nothing (an empty type; storage is skipped).
struct NoHistory {
  static constexpr int k_components = 0;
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

/// One contact (T = double) or a batch of contacts (T = SIMD lanes), as the kernel reads
/// and writes it. Inputs: normal n (from j to i), overlap, relative centre velocity v,
/// R_i w_i + R_j w_j (w: 1 component in 2D, 3 in 3D), the pair's coefficients and its
/// tangential history xi. Outputs: fn along n, ft, the updated xi, and v_tr (for the ledger).
template <class T, int D>
struct LaneContact {
  static constexpr int spin_dim = D == 2 ? 1 : 3;
  T n[D], overlap, v[D], w[spin_dim];
  T cn, ct, r_eff;
  T xi[D];
  T fn, ft[D], vtr[D];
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
  /// Whether the pair coefficients carry R_eff (the kernel reads it: Hertz).
  static constexpr bool needs_r_eff = Spring::needs_r_eff;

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
    frictionless_ = p_.mu == 0;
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
    LaneContact<double, D> x;
    for (int a = 0; a < D; ++a) {
      x.n[a] = k.n[a];
      x.v[a] = k.v_rel[a];
    }
    if constexpr (D == 2) x.w[0] = k.w_rel;
    else
      for (int a = 0; a < 3; ++a) x.w[a] = k.w_rel[a];
    x.overlap = k.overlap;
    x.cn = c.cn;
    x.ct = c.ct;
    if constexpr (Spring::needs_r_eff) x.r_eff = c.r_eff;
    else x.r_eff = 0;
    if constexpr (Friction::frictional)
      for (int a = 0; a < D; ++a) x.xi[a] = s.xi[a];
    [[maybe_unused]] double u_before = 0;
    if constexpr (Ledger) u_before = tangential_spring_energy<D>(x);
    kernel<double, D>(x, dt);
    ContactForce<D> out;
    out.fn = x.fn;
    for (int a = 0; a < D; ++a) out.ft[a] = x.ft[a];
    if constexpr (Friction::frictional)
      for (int a = 0; a < D; ++a) s.xi[a] = x.xi[a];
    if constexpr (Ledger) book_dissipation<D>(x, u_before, dt, *ledger);
    return out;
  }

  /// The contact law on one contact or a batch (SPEC §3a, LAMMPS gran/*/history):
  ///   F_n = s (k_n delta - gamma_n m_eff v_n),            s = 1 or sqrt(delta R_eff)
  ///   xi += v_tr dt, then xi -= (xi.n) n                   (projection, length not kept)
  ///   F_t = -s (k_t xi + gamma_t m_eff v_tr), capped at mu |F_n|; when capped and xi != 0
  ///   before the projection, xi = r (xi + m gamma_t v_tr / k_t) - m gamma_t v_tr / k_t,
  ///   r = mu |F_n| / |F_t|, and F_t *= r (if xi was 0, F_t = 0).
  /// Branch-free, so that every SIMD lane runs exactly the scalar arithmetic.
  template <class T, int D>
  GRAINLINE_INLINE void kernel(LaneContact<T, D>& c, double dt) const {
    T vn = c.v[0] * c.n[0];
    for (int a = 1; a < D; ++a) vn += c.v[a] * c.n[a];
    T scale = T(1.0);
    if constexpr (Spring::needs_r_eff) scale = lanes::sqrt(c.overlap * c.r_eff);
    c.fn = scale * (T(p_.kn) * c.overlap - c.cn * vn);
    if constexpr (Friction::frictional) {
      if (frictionless_) {  // a frictionless wall under a frictional law
        for (int a = 0; a < D; ++a) c.ft[a] = c.vtr[a] = T(0.0);
        return;
      }
      // Relative velocity of the contact points (paper eq. 3; spin included): v - vn n - w x n.
      T wxn[D];
      if constexpr (D == 2) {
        wxn[0] = -c.w[0] * c.n[1];
        wxn[1] = c.w[0] * c.n[0];
      } else {
        wxn[0] = c.w[1] * c.n[2] - c.w[2] * c.n[1];
        wxn[1] = c.w[2] * c.n[0] - c.w[0] * c.n[2];
        wxn[2] = c.w[0] * c.n[1] - c.w[1] * c.n[0];
      }
      T xi2 = T(0.0), xin = T(0.0);
      for (int a = 0; a < D; ++a) {
        c.vtr[a] = c.v[a] - vn * c.n[a] - wxn[a];
        c.xi[a] = c.xi[a] + c.vtr[a] * T(dt);
        xi2 += c.xi[a] * c.xi[a];
        xin += c.xi[a] * c.n[a];
      }
      T fs2 = T(0.0);
      for (int a = 0; a < D; ++a) {
        c.xi[a] = c.xi[a] - xin * c.n[a];
        c.ft[a] = -scale * (T(p_.kt) * c.xi[a] + c.ct * c.vtr[a]);
        fs2 += c.ft[a] * c.ft[a];
      }
      const T fmax = T(p_.mu) * lanes::abs(c.fn);
      const auto slide = fs2 > fmax * fmax;
      if (lanes::any(slide)) {
        const auto moved = xi2 != T(0.0);
        // Lanes that do not slide take ratio 1; a zero |F_t| cannot slide.
        const T ratio = lanes::select(slide, fmax / lanes::sqrt(lanes::select(slide, fs2, T(1.0))), T(1.0));
        const T keep = lanes::select(slide, lanes::select(moved, ratio, T(0.0)), T(1.0));  // xi was 0: F_t = 0
        const T damp = c.ct / T(p_.kt);
        for (int a = 0; a < D; ++a) {
          const T dv = damp * c.vtr[a];
          c.xi[a] = lanes::select(slide && moved, ratio * (c.xi[a] + dv) - dv, c.xi[a]);
          c.ft[a] = c.ft[a] * keep;
        }
      }
    } else {
      for (int a = 0; a < D; ++a) c.ft[a] = c.vtr[a] = T(0.0);
    }
  }

  /// Energy in the tangential spring of a contact (0 without friction), from its history.
  template <int D>
  double tangential_spring_energy(const LaneContact<double, D>& c) const {
    if constexpr (Friction::frictional) {
      double xi2 = 0;
      for (int a = 0; a < D; ++a) xi2 += c.xi[a] * c.xi[a];
      return 0.5 * Spring::scale(c.overlap, c.r_eff) * p_.kt * xi2;
    } else {
      (void)c;
      return 0.0;
    }
  }

  /// The energy ledger of one evaluated contact over a step dt: the normal dashpot's
  /// s c_n v_n^2 dt, and what the tangential dashpot and the slider took: the work -F_t.v_tr
  /// dt less what went into the tangential spring (u_before: its energy before the step).
  template <int D>
  void book_dissipation(const LaneContact<double, D>& c, double u_before, double dt, DissipationLedger& l) const {
    double vn = 0;
    for (int a = 0; a < D; ++a) vn += c.v[a] * c.n[a];
    const double scale = Spring::scale(c.overlap, c.r_eff);
    l.normal_dashpot += scale * c.cn * vn * vn * dt;
    if constexpr (Friction::frictional) {
      double pw = 0;
      for (int a = 0; a < D; ++a) pw += c.ft[a] * c.vtr[a];
      l.tangential += -pw * dt - (tangential_spring_energy<D>(c) - u_before);
    }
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
  // p_.mu == 0, tested once per batch of contacts: a flag is one compare, the double's
  // test against 0 was five instructions (0.9 % of a settled 2D pile's).
  bool frictionless_ = false;
};

using HookeHistory = SpringDashpot<LinearSpring, CoulombFriction>;
using HertzHistory = SpringDashpot<HertzSpring, CoulombFriction>;
using HookeFrictionless = SpringDashpot<LinearSpring, NoFriction>;
using HertzFrictionless = SpringDashpot<HertzSpring, NoFriction>;

}  // namespace grainline::contact
