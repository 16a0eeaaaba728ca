// Frictional contacts against analytic answers: oblique impacts (stick and slide) and a
// sphere on an incline (roll or slide).
#include <doctest/doctest.h>

#include <cmath>

#include "grainline/simulation.hpp"

using namespace grainline;
using namespace grainline::contact;

namespace {
constexpr double k_r = 0.005;

struct Impact {
  Vec3 dv;          // change of centre velocity (3D embedding)
  double dw;        // change of spin about the axis normal to the impact plane
  double vc_before, vc_after;  // tangential velocity of the contact point
};

// Sphere hits the floor (plane wall) with normal speed vn and tangential speed vt, no
// gravity. Returns the changes of velocity and spin after the contact ends.
template <int D>
Impact oblique(const ContactParams& p, double vn, double vt, double dt) {
  SimulationOptions<D> o;
  o.gravity.setZero();
  o.energy_check_every = 0;
  Simulation<D> sim(HookeHistory(p), dt, o);
  sim.add_wall(PlaneWall<D>::floor(0.0, p));
  Vec<D> v = Vec<D>::Zero();
  v[0] = vt;
  v[D - 1] = -vn;
  const double gap = vn * 10.5 * dt;
  sim.add_particle((k_r + gap) * up<D>(), k_r, Role::bulk, v);
  const Vec<D> n = up<D>();
  auto contact_velocity = [&] {
    const auto& q = sim.particles();
    const Vec<D> vc = q.v[0] + DimTraits<D>::spin_cross(q.w[0], Vec<D>(-k_r * n));
    return vc[0];
  };
  const double vc0 = contact_velocity();
  const double tc = hooke_collision_time(p.kn, p.gamma_n, sim.particles().mass[0]);
  sim.run(static_cast<std::uint64_t>((10.5 * dt + 3 * tc) / dt));
  const auto& q = sim.particles();
  Impact out;
  Vec3 dv3 = Vec3::Zero();
  for (int k = 0; k < D; ++k) dv3[k] = (q.v[0] - v)[k];
  out.dv = dv3;
  if constexpr (D == 2) out.dw = q.w[0];
  else out.dw = q.w[0][1];  // tangential along x, normal along z: spin about y
  out.vc_before = vc0;
  out.vc_after = contact_velocity();
  return out;
}
}  // namespace

TEST_CASE_TEMPLATE("oblique impact: elastic sticking reverses the contact-point velocity (k_t = 2/7 k_n)",
                   Dim, std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  constexpr int D = Dim::value;
  // Undamped, k_t = 2/7 k_n: the tangential contact mode (inverse inertia 3.5/m) has the
  // same frequency as the normal one, so during the contact (half a normal period) a
  // sticking contact point makes half a tangential oscillation: v_c reverses exactly.
  // It sticks throughout if |k_t xi| <= mu k_n delta, i.e. v_t/v_n <= 3.5 mu = 1.75.
  // Tolerance 1e-3: the O(dt^2) error at dt = t_c/400.
  ContactParams p = ContactParams::paper_default();
  p.gamma_n = p.gamma_t = 0;
  const double tc = hooke_collision_time(p.kn, 0, sphere_mass(k_r, 2500));
  const auto r = oblique<D>(p, 1.0, 0.5, tc / 400);
  CHECK(r.vc_after / r.vc_before == doctest::Approx(-1.0).epsilon(1e-3));
  CHECK(r.dv[D - 1] == doctest::Approx(2.0).epsilon(1e-3));  // e = 1 normally
}

TEST_CASE_TEMPLATE("oblique impact: gross sliding takes mu times the normal impulse", Dim,
                   std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  constexpr int D = Dim::value;
  // v_t / v_n = 10, well above the 7 mu = 3.5 needed to slide through the whole contact:
  // |F_t| = mu F_n at every step, so dv_t = -mu dv_n = -2 mu v_n (elastic normal, e = 1).
  ContactParams p = ContactParams::paper_default();
  p.gamma_n = 0;
  const double tc = hooke_collision_time(p.kn, 0, sphere_mass(k_r, 2500));
  const auto r = oblique<D>(p, 1.0, 10.0, tc / 400);
  CHECK(r.dv[0] == doctest::Approx(-2 * p.mu * 1.0).epsilon(1e-3));
  CHECK(r.vc_after > 0);  // still sliding the same way
}

TEST_CASE_TEMPLATE("oblique impact: spin change balances the tangential impulse (I dw = R m dv_t)", Dim,
                   std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  constexpr int D = Dim::value;
  // Torque -R n x F_t about the centre, so I dw = (-R n) x (m dv). With I = 2/5 m R^2 this
  // is |dw| = 2.5 |dv_t| / R, whatever the regime (damped paper law here). Exact up to
  // rounding of the two sums (1e-9 relative).
  const ContactParams p = ContactParams::paper_default();
  const double tc = hooke_collision_time(p.kn, p.gamma_n, sphere_mass(k_r, 2500));
  for (double ratio : {0.3, 1.0, 3.0, 10.0}) {
    const auto r = oblique<D>(p, 1.0, ratio, tc / 200);
    const double expected = (D == 2 ? 1.0 : -1.0) * 2.5 * r.dv[0] / k_r;  // 2D: (-R e_y) x (dv e_x) = +R dv e_z
    CHECK(r.dw == doctest::Approx(expected).epsilon(1e-9));
    // With damping the sticking regime keeps 0 < beta < 1; sliding keeps the sign.
    const double beta = -r.vc_after / r.vc_before;
    if (ratio <= 1.0) {
      CHECK(beta > 0);
      CHECK(beta < 1);
    }
    if (ratio >= 10.0) CHECK(beta < 0);
  }
}

namespace {
// A particle resting on an incline of angle theta (a plane wall), gravity straight down.
// Returns the acceleration along the slope from a least-squares parabola fit of the
// travelled distance over [0.05, 0.25] s.
template <int D, class Law = HookeHistory>
double incline_acceleration(double theta, const ContactParams& p, Shape2D shape = Shape2D::sphere) {
  SimulationOptions<D> o;
  o.shape2d = shape;
  o.check_insertion_overlap = false;  // it starts at its resting overlap on purpose
  const double g = o.gravity.norm();
  Vec<D> n = Vec<D>::Zero(), s = Vec<D>::Zero();
  n[0] = std::sin(theta);
  n[D - 1] = std::cos(theta);
  s[0] = std::cos(theta);
  s[D - 1] = -std::sin(theta);  // downhill
  const double m = D == 2 && shape == Shape2D::disc ? 2500 * k_pi * k_r * k_r * 2 * k_r : sphere_mass(k_r, 2500);
  const double tc = hooke_collision_time(p.kn, p.gamma_n, m);
  Simulation<D, Law> sim(Law(p), tc / 50, o);
  PlaneWall<D> w;
  w.point.setZero();
  w.normal = n;
  w.params = p;
  sim.add_wall(w);
  const double delta0 = m * g * std::cos(theta) / p.kn;  // resting overlap: no bounce
  sim.add_particle((k_r - delta0) * n, k_r);
  double sx = 0, st = 0, st2 = 0, st3 = 0, st4 = 0, sxt = 0, sxt2 = 0;
  int cnt = 0;
  while (sim.time() < 0.25) {
    sim.run(10);
    if (sim.time() < 0.05) continue;
    const double t = sim.time(), x = sim.particles().x[0].dot(s);
    sx += x; st += t; st2 += t * t; st3 += t * t * t; st4 += t * t * t * t;
    sxt += x * t; sxt2 += x * t * t;
    ++cnt;
  }
  // Normal equations for x = c0 + c1 t + c2 t^2.
  Eigen::Matrix3d A;
  A << cnt, st, st2, st, st2, st3, st2, st3, st4;
  const Eigen::Vector3d c = A.ldlt().solve(Eigen::Vector3d(sx, sxt, sxt2));
  return 2 * c[2];
}
}  // namespace

TEST_CASE_TEMPLATE("incline: a sphere rolls with a = 5/7 g sin(theta) when tan(theta) < 7/2 mu", Dim,
                   std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  constexpr int D = Dim::value;
  // theta = 30 deg: tan = 0.577 < 1.75. The tangential spring's start-up transient is
  // damped within ~1e-3 s; the fit from 0.05 s on gives a to ~1e-4. Tolerance 0.3 %.
  const double th = 30 * k_pi / 180;
  const double a = incline_acceleration<D>(th, ContactParams::paper_default());
  CHECK(a == doctest::Approx(5.0 / 7.0 * 9.81 * std::sin(th)).epsilon(3e-3));
}

TEST_CASE_TEMPLATE("incline: it slides with a = g (sin(theta) - mu cos(theta)) when tan(theta) > 7/2 mu", Dim,
                   std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  constexpr int D = Dim::value;
  const double th = 70 * k_pi / 180;  // tan = 2.75 > 1.75
  const double a = incline_acceleration<D>(th, ContactParams::paper_default());
  CHECK(a == doctest::Approx(9.81 * (std::sin(th) - 0.5 * std::cos(th))).epsilon(3e-3));
}

TEST_CASE("incline: the 2D disc convention (I = 1/2 m r^2) rolls with a = 2/3 g sin(theta)") {
  const double th = 30 * k_pi / 180;
  const double a = incline_acceleration<2>(th, ContactParams::paper_default(), Shape2D::disc);
  CHECK(a == doctest::Approx(2.0 / 3.0 * 9.81 * std::sin(th)).epsilon(3e-3));
}

TEST_CASE("incline: a frictionless law slides with a = g sin(theta) and stores no history") {
  static_assert(std::is_empty_v<HookeFrictionless::State<2>>);
  const double th = 20 * k_pi / 180;
  const double a = incline_acceleration<2, HookeFrictionless>(th, ContactParams::paper_default().frictionless());
  CHECK(a == doctest::Approx(9.81 * std::sin(th)).epsilon(3e-3));
}

TEST_CASE("incline: a frictionless wall under a frictional law lets a sphere slide freely") {
  const double th = 20 * k_pi / 180;
  const double a = incline_acceleration<3>(th, ContactParams::paper_default().frictionless());
  CHECK(a == doctest::Approx(9.81 * std::sin(th)).epsilon(3e-3));
}
