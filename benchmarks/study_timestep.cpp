// Study 1 of docs/speed-accuracy.md: time step x integrator. For dt = t_c/N, N in
// {5, 10, 20, 50, 100, 200}, with velocity Verlet and symplectic Euler:
//   - head-on collision: error of restitution and contact time against the closed forms
//     (SPEC §3, linear law, paper default set);
//   - energy balance of a settling drop (grains falling from a lattice onto the rough base,
//     no insertion): |E_mech + dissipated - E_0| over the dissipated work, from the ledger;
//   - poured 2D narrow-source piles: angle of repose and the distance of the base-stress
//     profile to the ensemble at the finest dt (velocity Verlet, N = 200), with wall time.
//   study_timestep [--quick|--full] [--out DIR] [--seeds S] [--particles N]
// Writes DIR/timestep.csv (one row per N and integrator).
#include <cstdio>
#include <string>
#include <vector>

#include "../tests/support/collisions.hpp"
#include "support/study_piles.hpp"

using namespace grainline;

namespace {

const std::vector<int> k_ns{5, 10, 20, 50, 100, 200};

struct DropResult {
  bool ok = true;
  double balance_error = 0;  // |E_end + D - E_0| / D
  double dissipated = 0;
  double wall_s = 0;
};

// 2D: a lattice of n grains (spacing 1.2 d) above a rough base line, dropped and left for
// `duration` s of simulated time; the ledger must account for the lost energy.
template <class Stepper>
DropResult settling_drop(int n, int steps_per_collision, double duration) {
  DropResult r;
  const auto params = contact::ContactParams::paper_default();
  const double d = k_paper_diameter;
  const int per_row = 10;
  SimulationOptions<2> o;
  o.track_energy = true;
  // A base wide enough that no grain rolls off it: a removed grain takes its energy out of
  // the books (the balance would then be wrong by that grain's energy, not by the ledger).
  o.domain = Domain<2>::box(Vec2(-40 * d, -5 * d), Vec2(40 * d, (n / per_row + 10) * 1.2 * d + 10 * d));
  const double dt = deposition::paper_dt(params, d, o.density, steps_per_collision);
  try {
    Simulation<2, contact::HookeHistory, Stepper> sim(contact::HookeHistory(params), dt, o);
    for (const auto& x : base_line_2d(71, d, 0.0)) sim.add_particle(x, 0.5 * d, Role::base);
    Rng rng(7);
    for (int k = 0; k < n; ++k) {
      const double x = ((k % per_row) - 0.5 * (per_row - 1)) * 1.2 * d + 0.05 * d * (rng.uniform() - 0.5);
      const double y = (2 + (k / per_row) * 1.2) * d;
      sim.add_particle(Vec2(x, y), 0.5 * d * (0.9 + 0.1 * rng.uniform()));
    }
    sim.run(0);
    const double e0 = sim.energy().total_with_dissipation();
    r.wall_s = bench::time_it([&] { sim.run(static_cast<std::uint64_t>(duration / dt)); });
    const auto e = sim.energy();
    r.dissipated = e.dissipated_normal + e.dissipated_tangential;
    r.balance_error = std::abs(e.total_with_dissipation() - e0) / r.dissipated;
    if (sim.removed().total > 0) {
      r.ok = false;
      std::printf("  drop: %llu grains left the box; balance not comparable\n",
                  static_cast<unsigned long long>(sim.removed().total));
    }
  } catch (const grainline::Error& e) {
    r.ok = false;
    std::printf("  drop failed: %s\n", e.what());
  }
  return r;
}

struct Row {
  std::string stepper;
  int n = 0;
  double dt = 0;
  grainline::test::CollisionResult coll{};
  DropResult drop;
  std::vector<bench::PileRun> piles;
};

template <class Stepper>
Row run_row(int n, int particles, int seeds, double drop_time, double pile_time_limit) {
  Row row;
  row.stepper = Stepper::name;
  row.n = n;
  const auto params = contact::ContactParams::paper_default();
  const double m = sphere_mass(0.5 * k_paper_diameter, k_paper_density);
  const double tc = contact::hooke_collision_time(params.kn, params.gamma_n, 0.5 * m);
  row.dt = tc / n;
  row.coll = grainline::test::head_on<2, contact::HookeHistory, Stepper>(contact::HookeHistory(params), row.dt,
                                                                          0.5 * k_paper_diameter, 1.0, false, 3);
  row.drop = settling_drop<Stepper>(100, n, drop_time);
  for (int s = 1; s <= seeds; ++s) {
    deposition::PileConfig c;
    c.particles = static_cast<std::uint64_t>(particles);
    c.steps_per_collision = n;
    c.seed = static_cast<std::uint64_t>(s);
    row.piles.push_back(bench::pour_pile<contact::HookeHistory, Stepper>(c, pile_time_limit));
    if (!row.piles.back().ok) std::printf("  pile N=%d seed %d failed: %s\n", n, s, row.piles.back().error.c_str());
  }
  return row;
}

}  // namespace

static int main_body(int argc, char** argv) {
  auto a = bench::parse_study_args(argc, argv);
  const int particles = a.particles ? a.particles : (a.full ? 1000 : 300);
  const int seeds = a.seeds ? a.seeds : (a.full ? 8 : 3);
  const double drop_time = a.full ? 0.5 : 0.15, pile_time = a.full ? 20.0 : 6.0;
  try {
    const auto params = contact::ContactParams::paper_default();
    const double m = sphere_mass(0.5 * k_paper_diameter, k_paper_density);
    const double e_exact = contact::hooke_restitution(params.kn, params.gamma_n, 0.5 * m);
    const double tc = contact::hooke_collision_time(params.kn, params.gamma_n, 0.5 * m);
    std::vector<Row> rows;
    for (int n : k_ns) {
      rows.push_back(run_row<integrate::VelocityVerlet>(n, particles, seeds, drop_time, pile_time));
      rows.push_back(run_row<integrate::SymplecticEuler>(n, particles, seeds, drop_time, pile_time));
      std::printf("N = %d done\n", n);
      std::fflush(stdout);
    }
    // The reference: the velocity Verlet ensemble at the finest dt.
    const Row* ref = nullptr;
    for (const auto& r : rows)
      if (r.n == k_ns.back() && r.stepper == std::string(integrate::VelocityVerlet::name)) ref = &r;
    const auto coords = bench::base_coords(ref->piles.front().net);
    std::vector<std::vector<double>> ref_profiles;
    for (const auto& p : ref->piles)
      if (p.ok) ref_profiles.push_back(bench::base_stress(p.net, coords));
    const auto ref_mean = bench::mean_profile(ref_profiles);
    // Noise floor: how far an ensemble mean of `seeds` piles lies from another one by chance.
    const double floor = bench::noise_floor(ref_profiles, ref_mean);

    auto csv = bench::open_csv(a, "timestep.csv",
                               "study_timestep: dt = t_c/N x integrator; head-on collision (paper default set, 2D), "
                               "settling drop of 100 grains, " + std::to_string(seeds) + " narrow-source (b) piles of " +
                                   std::to_string(particles) + " grains per row");
    csv << "integrator,N,dt_s,restitution,restitution_rel_error,contact_time_rel_error,drop_balance_error,"
           "drop_wall_s,piles_ok,pile_wall_s_mean,pile_steps_mean,piles_settled,phi_r_mean_deg,phi_r_sd_deg,"
           "profile_rel_l2_to_ref,profile_noise_floor\n";
    std::printf("\n%-17s %4s %10s %10s %10s %10s %8s %9s %10s\n", "integrator", "N", "e err", "t_c err",
                "E balance", "pile s", "phi_r", "profile", "(floor)");
    for (const auto& r : rows) {
      const auto m = bench::summarize(r.piles);
      std::vector<std::vector<double>> profs;
      for (const auto& p : r.piles)
        if (p.ok) profs.push_back(bench::base_stress(p.net, coords));
      const int ok = m.ok;
      const double dist = ok > 0 ? bench::profile_rel_l2(bench::mean_profile(profs), ref_mean) : std::nan("");
      const double e_err = (r.coll.restitution - e_exact) / e_exact, t_err = (r.coll.contact_time - tc) / tc;
      csv << r.stepper << ',' << r.n << ',' << r.dt << ',' << r.coll.restitution << ',' << e_err << ',' << t_err << ','
          << (r.drop.ok ? r.drop.balance_error : std::nan("")) << ',' << r.drop.wall_s << ',' << ok << ','
          << m.wall_s << ',' << m.steps << ',' << m.settled << ',' << m.phi_mean << ',' << m.phi_sd << ',' << dist << ','
          << floor << '\n';
      std::printf("%-17s %4d %10.2e %10.2e %10.2e %10.2f %8.2f %9.4f %10.4f\n", r.stepper.c_str(), r.n, e_err, t_err,
                  r.drop.balance_error, m.wall_s, m.phi_mean, dist, floor);
    }
    std::printf("\nwrote %s/timestep.csv\n", a.out.c_str());
  } catch (const grainline::Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}

// Every exception (bad arguments included) as one line on stderr and exit status 1.
int main(int argc, char** argv) {
  return program::guard("study_timestep", [&] { return main_body(argc, argv); });
}
