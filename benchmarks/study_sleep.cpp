// Study 4 of docs/speed-accuracy.md: skipping settled work (SleepOptions). Pours 2D
// narrow-source (b) piles with sleep off and with a few thresholds, and charts the speed-up
// against how much the final pile moves: the angle of repose, the base-stress profile
// (relative L2 to the same seed without sleep) and the contact network (Jaccard overlap of
// the contacts, by grain id). The floor is the same pile without sleep at a dt changed by
// 1e-6 (relative): how far chaos alone moves a pile. Each pile then runs 0.2 s longer at
// rest, timed apart: the quiet scene where sleeping should pay. Skipping settled work is correct by
// construction (tests/engine/test_sleep.cpp: no sleeper touches a mover); the question here
// is whether it pays.
//   study_sleep [--quick|--full] [--out DIR] [--seeds S] [--particles N]
// Writes DIR/sleep.csv.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "support/study_piles.hpp"

using namespace grainline;

namespace {

struct Variant {
  std::string name;
  SleepOptions sleep;
  double steps_per_collision = 50;
};

std::set<std::pair<std::uint64_t, std::uint64_t>> contact_ids(const analysis::ContactNetwork<2>& net) {
  std::set<std::pair<std::uint64_t, std::uint64_t>> s;
  for (const auto& c : net.contacts) {
    if (c.with_plane()) continue;
    const auto a = net.order[static_cast<std::size_t>(c.a)], b = net.order[static_cast<std::size_t>(c.b)];
    s.insert({std::min(a, b), std::max(a, b)});
  }
  return s;
}

double jaccard(const analysis::ContactNetwork<2>& x, const analysis::ContactNetwork<2>& y) {
  const auto a = contact_ids(x), b = contact_ids(y);
  std::size_t common = 0;
  for (const auto& p : a) common += b.count(p);
  const double uni = static_cast<double>(a.size() + b.size() - common);
  return uni > 0 ? static_cast<double>(common) / uni : 1.0;
}

}  // namespace

static int main_body(int argc, char** argv) {
  const auto a = bench::parse_study_args(argc, argv);
  const int particles = a.particles ? a.particles : (a.full ? 1500 : 400);
  const int seeds = a.seeds ? a.seeds : (a.full ? 4 : 2);
  const double time_limit = a.full ? 30.0 : 10.0, rest_time = 0.2;
  std::vector<Variant> variants;
  variants.push_back({"off", SleepOptions{}});
  variants.push_back({"off, dt x (1 + 1e-6)", SleepOptions{}, 50.00005});
  variants.push_back({"default (1e-4 m/s, 0.02 s, 1 %)", SleepOptions{true, 1e-4, 0.02, 0.01}});
  variants.push_back({"medium (3e-4 m/s, 0.02 s, 2 %)", SleepOptions{true, 3e-4, 0.02, 0.02}});
  variants.push_back({"loose (1e-3 m/s, 0.01 s, 5 %)", SleepOptions{true, 1e-3, 0.01, 0.05}});
  variants.push_back({"very loose (3e-3 m/s, 0.005 s, 10 %)", SleepOptions{true, 3e-3, 0.005, 0.10}});
  try {
    // runs[v][s]
    std::vector<std::vector<bench::PileRun>> runs(variants.size());
    for (int s = 1; s <= seeds; ++s)
      for (std::size_t v = 0; v < variants.size(); ++v) {
        deposition::PileConfig c;
        c.particles = static_cast<std::uint64_t>(particles);
        c.seed = static_cast<std::uint64_t>(s);
        c.sleep = variants[v].sleep;
        c.steps_per_collision = variants[v].steps_per_collision;
        runs[v].push_back(bench::pour_pile(c, time_limit, rest_time));
        const auto& r = runs[v].back();
        std::printf("  seed %d %-38s %s, %.2f s wall (+ %.2f s at rest), %zu asleep, phi_r %.2f\n", s,
                    variants[v].name.c_str(), r.ok ? (r.settled ? "settled" : "time limit") : r.error.c_str(), r.wall_s,
                    r.rest_wall_s, r.asleep, r.shape.angle_deg);
        std::fflush(stdout);
      }
    auto csv = bench::open_csv(a, "sleep.csv",
                               "study_sleep: " + std::to_string(seeds) + " narrow-source (b) piles of " +
                                   std::to_string(particles) + " grains per variant, compared seed by seed with sleep off");
    csv << "variant,enabled,speed,quiet_time,wake_force,piles_ok,wall_s_mean,speedup,rest_wall_s_mean,rest_speedup,"
           "asleep_fraction,phi_r_mean_deg,dphi_r_abs_mean_deg,profile_rel_l2_mean,contact_jaccard_mean,"
           "coordination_mean,dcoordination_abs_mean\n";
    std::printf("\n%-38s %8s %8s %8s %8s %8s %8s %9s %7s\n", "variant", "wall s", "speed-up", "rest x", "asleep",
                "|dphi|", "profile", "jaccard", "|dZ|");
    const auto coords = bench::base_coords(runs[0][0].net);
    double wall_off = 0, rest_off = 0;
    for (const auto& r : runs[0]) wall_off += r.wall_s, rest_off += r.rest_wall_s;
    for (std::size_t v = 0; v < variants.size(); ++v) {
      int ok = 0;
      double wall = 0, rest = 0, asleep = 0, phi = 0, dphi = 0, prof = 0, jac = 0, z = 0, dz = 0;
      for (int s = 0; s < seeds; ++s) {
        const auto& r = runs[v][static_cast<std::size_t>(s)];
        const auto& ref = runs[0][static_cast<std::size_t>(s)];
        if (!r.ok || !ref.ok) continue;
        ++ok;
        wall += r.wall_s;
        rest += r.rest_wall_s;
        z += r.shape.coordination;
        dz += std::abs(r.shape.coordination - ref.shape.coordination);
        asleep += static_cast<double>(r.asleep) / static_cast<double>(particles);
        phi += r.shape.angle_deg;
        dphi += std::abs(r.shape.angle_deg - ref.shape.angle_deg);
        prof += bench::profile_rel_l2(bench::base_stress(r.net, coords), bench::base_stress(ref.net, coords));
        jac += jaccard(r.net, ref.net);
      }
      const double n = ok > 0 ? ok : 1;
      const auto& so = variants[v].sleep;
      csv << '"' << variants[v].name << "\"," << so.enabled << ',' << so.speed << ',' << so.quiet_time << ','
          << so.wake_force << ',' << ok << ',' << wall / n << ',' << wall_off / wall << ',' << rest / n << ','
          << rest_off / rest << ',' << asleep / n << ',' << phi / n << ',' << dphi / n << ',' << prof / n << ','
          << jac / n << ',' << z / n << ',' << dz / n << '\n';
      std::printf("%-38s %8.2f %8.2f %8.2f %8.2f %8.2f %8.4f %9.3f %7.3f\n", variants[v].name.c_str(), wall / n,
                  wall_off / wall, rest_off / rest, asleep / n, dphi / n, prof / n, jac / n, dz / n);
    }
  } catch (const grainline::Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  std::printf("\nwrote %s/sleep.csv\n", a.out.c_str());
  return 0;
}

// Every exception (bad arguments included) as one line on stderr and exit status 1.
int main(int argc, char** argv) {
  return program::guard("study_sleep", [&] { return main_body(argc, argv); });
}
