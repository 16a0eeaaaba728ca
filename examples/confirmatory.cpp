// The pours of the confirmatory study (docs/confirmatory.md, pre-registered): realizations
// k = first .. first + count - 1 of one protocol, each written at once as a small text
// summary (docs/data/confirmatory/README.md) that holds what the registered analysis needs
// and nothing reduced across piles:
//
//   confirmatory --protocol P1 --first 0 --count 96 --stop-at 10:50
//
// Each protocol's scene, grains and seed family are fixed by the registration: realization
// k of every protocol is seeded with realization_seed(926121701, k), poured with the
// fix-pour inserter until the kinetic energy per grain is below 1e-12 J. A summary that
// exists is not poured again (resumable), each is written through a temporary file and a
// rename, and no new pile is started after --stop-at (UTC). A failed realization (time
// limit, grains lost) is written too, with its reason: the registration counts failures
// and replaces them by the next unused index, it does not hide them.
//
// This program prints counts and progress only: no dip, no Janssen screening, no mean over
// piles (the registration forbids interim looks at a primary statistic).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "cli_args.hpp"
#include "run_checks.hpp"
#include "scene_run.hpp"

#include "grainline/deposition/ensemble.hpp"
#include "grainline/grainline.hpp"

#ifndef GRAINLINE_COMMIT
#define GRAINLINE_COMMIT "unknown"
#endif
#ifndef GRAINLINE_SOURCE_DIR
#define GRAINLINE_SOURCE_DIR ""
#endif

using namespace grainline;

namespace {

/// The registration's seed family (docs/confirmatory.md, "seed family").
constexpr std::uint64_t k_study_seed = 926121701;
/// The registration's rest criterion, J per grain.
constexpr double k_rest_ke = 1e-12;
constexpr int k_format = 1;

struct Protocol {
  const char* name;
  bool silo;
  deposition::PileSource source;  // piles
  bool monodisperse;              // piles
  deposition::SiloWalls walls;    // silos
  const char* what;
};

const std::vector<Protocol>& protocols() {
  using deposition::PileSource;
  using deposition::SiloWalls;
  static const std::vector<Protocol> p = {
      {"P1", false, PileSource::narrow_a, false, SiloWalls::rough, "narrow source (a), polydisperse [0.8, 1.2] d_p"},
      {"P2", false, PileSource::narrow_b, false, SiloWalls::rough, "narrow source (b), polydisperse"},
      {"P3", false, PileSource::rained, false, SiloWalls::rough, "rained, polydisperse"},
      {"P4", false, PileSource::narrow_a, true, SiloWalls::rough, "narrow source (a), monodisperse d_p"},
      {"S1", true, PileSource::narrow_a, false, SiloWalls::rough, "silo W_s 20 d_p, rough frictional walls"},
      {"S2", true, PileSource::narrow_a, false, SiloWalls::smooth_frictional,
       "silo W_s 20 d_p, smooth frictional walls"},
      {"S3", true, PileSource::narrow_a, false, SiloWalls::smooth_frictionless,
       "silo W_s 20 d_p, smooth frictionless walls"},
  };
  return p;
}

const Protocol& find_protocol(const std::string& name) {
  for (const auto& p : protocols())
    if (name == p.name) return p;
  program::usage_fail("--protocol: unknown protocol '", name, "'");
}

struct Args {
  std::string protocol;
  std::uint64_t first = 0, count = 1, particles = 0;
  std::string out = "docs/data/confirmatory";
  std::string stop_at;  // HH:MM UTC, empty: none
  std::string commit;   // empty: the commit recorded at configure time
};

/// Minutes since midnight UTC of "HH:MM", or -1 for a malformed text.
int parse_hhmm(const std::string& s) {
  if (s.size() != 5 || s[2] != ':') return -1;
  for (int i : {0, 1, 3, 4})
    if (s[i] < '0' || s[i] > '9') return -1;
  const int h = (s[0] - '0') * 10 + (s[1] - '0'), m = (s[3] - '0') * 10 + (s[4] - '0');
  if (h > 23 || m > 59) return -1;
  return h * 60 + m;
}

/// True once the UTC time of day has reached `minutes` (today's; no wrap past midnight).
bool past(int minutes) {
  if (minutes < 0) return false;
  const std::time_t t = std::time(nullptr);
  std::tm u{};
  gmtime_r(&t, &u);
  return u.tm_hour * 60 + u.tm_min >= minutes;
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm u{};
  gmtime_r(&t, &u);
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%SZ", &u);
  return b;
}

/// `git rev-parse HEAD` of the source tree at run time ("unknown" without git), to set
/// beside the commit the binary was configured at (a stale build shows as a difference).
std::string commit_at_run() {
  const std::string dir = GRAINLINE_SOURCE_DIR;
  if (dir.empty()) return "unknown";
  const std::string cmd = "git -C '" + dir + "' rev-parse HEAD 2>/dev/null";
  std::FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return "unknown";
  char buf[128] = {0};
  std::string s = std::fgets(buf, sizeof buf, p) ? std::string(buf) : std::string();
  ::pclose(p);
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s.empty() ? "unknown" : s;
}

/// A summary: key=value lines, then tables ("table=NAME rows=N", a CSV header, N rows).
class Summary {
 public:
  void put(const std::string& k, const std::string& v) { head_ << k << '=' << v << '\n'; }
  void put(const std::string& k, const char* v) { put(k, std::string(v)); }
  void put(const std::string& k, double v) { put(k, num(v)); }
  void put(const std::string& k, std::uint64_t v) { put(k, std::to_string(v)); }
  void put(const std::string& k, int v) { put(k, std::to_string(v)); }
  void table(const std::string& name, const std::string& header, const std::vector<std::string>& rows) {
    body_ << "table=" << name << " rows=" << rows.size() << '\n' << header << '\n';
    for (const auto& r : rows) body_ << r << '\n';
  }
  static std::string num(double v, int digits = 10) {
    if (!std::isfinite(v)) return "nan";
    char b[48];
    std::snprintf(b, sizeof b, "%.*g", digits, v);
    return b;
  }
  /// Whole or not at all (io::replace_file: a temporary of this process, flushed, renamed).
  void write(const std::string& path) const { io::replace_file(path, head_.str() + body_.str() + "end=1\n"); }

 private:
  std::ostringstream head_, body_;
};

/// The pour's figures, for every realization, failed or not.
void put_run(Summary& s, const deposition::PourResult& r, double cpu, double wall) {
  s.put("stop_reason", r.reason == deposition::StopReason::settled ? "settled" : "time_limit");
  s.put("poured", r.poured);
  s.put("resting", r.resting);
  s.put("lost", r.removed);
  s.put("ke_per_grain_J", r.ke_per_particle);
  s.put("simulated_s", r.sim_time);
  s.put("pour_end_s", r.pour_end_time);
  s.put("steps", r.steps);
  s.put("cpu_s", cpu);
  s.put("wall_s", wall);
}

/// What every realization's analysis writes: T_W, the bulk's centre of weight, and one row
/// per base particle (x, DEM load, exact-RW load); the RW's stranded weight.
template <int D>
void put_base(Summary& s, const analysis::ContactNetwork<D>& net, const analysis::RandomWalkResult& rw, double d) {
  const double tw = net.total_weight(Role::bulk);
  double cx = 0, cy = 0;
  std::uint64_t bulk = 0;
  for (std::size_t i = 0; i < net.size(); ++i)
    if (net.role[i] == Role::bulk) {
      cx += net.weight[i] * net.position[i].x();
      cy += net.weight[i] * net.position[i].y();
      ++bulk;
    }
  s.put("bulk_grains", bulk);
  s.put("T_W_N", tw);
  s.put("com_x_over_dp", tw > 0 ? cx / tw / d : 0.0);
  s.put("com_y_over_dp", tw > 0 ? cy / tw / d : 0.0);
  s.put("rw_stranded_fraction", rw.source_weight > 0 ? rw.stranded_weight() / rw.source_weight : 0.0);
  s.put("rw_dead_ends", static_cast<std::uint64_t>(rw.dead_ends));
  const auto dem = analysis::dem_boundary_load(net);
  std::vector<std::pair<double, std::size_t>> base;
  for (std::size_t i = 0; i < net.size(); ++i)
    if (net.role[i] == Role::base) base.push_back({net.position[i].x(), i});
  std::sort(base.begin(), base.end());
  std::vector<std::string> rows;
  rows.reserve(base.size());
  for (const auto& [x, i] : base)
    rows.push_back(Summary::num(x / d, 12) + ',' + Summary::num(net.radius[i] / d, 6) + ',' +
                   Summary::num(dem[i], 10) + ',' + Summary::num(rw.boundary_load[i], 10));
  s.put("base_particles", static_cast<std::uint64_t>(base.size()));
  s.table("base", "x_over_dp,radius_over_dp,dem_load_N,rw_load_N", rows);
}

template <int D>
void put_pile(Summary& s, const analysis::ContactNetwork<D>& net, double base_top, double d) {
  scene_run::pile_shape_rows(net, base_top, d, [&](const char* k, double v) { s.put(k, v); });
  // The free-surface profile (x = 0 axis, bins of d_p, both sides averaged), so the
  // ensemble-mean R_P of the registration can be taken from the mean height.
  const auto hp = analysis::height_profile<D>(net, base_top, Vec<D>(Vec<D>::Zero()), d);
  std::vector<std::string> rows;
  for (std::size_t k = 0; k < hp.height.size(); ++k)
    rows.push_back(Summary::num(hp.distance[k] / d, 8) + ',' + Summary::num(hp.height[k] / d, 8));
  s.table("height", "distance_over_dp,height_over_dp", rows);
}

template <int D>
void put_silo(Summary& s, const analysis::ContactNetwork<D>& net, const analysis::RandomWalkResult& rw,
              double base_top, double d) {
  analysis::SiloProfileOptions po;
  po.d_p = d;
  po.bin = 5.0;  // the registration's depth bins
  const auto p = analysis::silo_profile(net, std::span<const double>(rw.contact_load), po);
  s.put("free_surface_over_dp", p.free_surface / d);
  s.put("fill_height_over_dp", analysis::fill_height(net, base_top, d) / d);
  s.put("depth_bin_over_dp", po.bin);
  analysis::PileShape sh;
  analysis::coordination(net, sh);
  s.put("coordination", sh.coordination);
  s.put("coordination_non_rattlers", sh.coordination_non_rattlers);
  std::vector<std::string> rows;
  for (std::size_t j = 0; j < p.depth.size(); ++j)
    rows.push_back(Summary::num(p.depth[j] / d, 8) + ',' + std::to_string(p.contacts[j]) + ',' +
                   Summary::num(p.mean_fn[j], 10) + ',' + Summary::num(p.mean_rw[j], 10) + ',' +
                   Summary::num(p.wall_load_dem[j], 10) + ',' + Summary::num(p.wall_load_rw[j], 10));
  s.table("depth",
          "depth_over_dp,contacts,mean_fn_over_TW,mean_rw_over_TW,wall_load_dem_over_TW,wall_load_rw_over_TW", rows);
}

/// Pours realization k of the protocol and returns its summary (failed or not).
template <class Dep>
Summary pour_one(Dep& dep, const Protocol& pr, bool silo, std::uint64_t k, std::uint64_t seed,
                 const std::string& commit, const std::string& run_commit, std::uint64_t particles, bool& ok,
                 double& cpu_out) {
  Summary s;
  s.put("format", k_format);
  s.put("study", "docs/confirmatory.md");
  s.put("protocol", pr.name);
  s.put("protocol_description", pr.what);
  s.put("k", k);
  s.put("ensemble_seed", k_study_seed);
  s.put("seed", seed);
  s.put("grainline_commit", commit);
  s.put("source_commit_at_run", run_commit);
  s.put("scene", dep.description);
  s.put("inserter", "pour");
  s.put("particles_requested", particles);
  s.put("d_p_m", dep.d);
  s.put("base_top_over_dp", dep.base_top / dep.d);
  s.put("dt_s", dep.sim.dt());
  s.put("rest_ke_per_grain_J", k_rest_ke);
  deposition::PourOptions po;
  po.ke_per_particle = k_rest_ke;
  s.put("time_limit_s", po.time_limit);
  s.put("started_utc", utc_now());
  const std::clock_t c0 = std::clock();
  const auto t0 = std::chrono::steady_clock::now();
  std::string failure;
  deposition::PourResult r;
  try {
    r = deposition::pour_and_settle(dep.sim, dep.inserter, po);
    if (r.reason != deposition::StopReason::settled) failure = "time_limit: not at rest after the time limit";
    else scene_run::check_kept(silo ? scene_run::Holds::silo : scene_run::Holds::pile, r.poured, r.removed, r.resting);
  } catch (const Error& e) {
    failure = std::string("lost_grains_or_error: ") + e.what();
  }
  const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (auto& c : failure)
    if (c == '\n') c = ' ';
  s.put("status", failure.empty() ? "ok" : "failed");
  s.put("failure_reason", failure.empty() ? "none" : failure);
  put_run(s, r, cpu, wall);
  s.put("finished_utc", utc_now());
  ok = failure.empty();
  cpu_out = cpu;
  if (!failure.empty()) return s;  // no analysis of a failed realization
  const auto net = dep.sim.network();
  const auto rw = analysis::random_walk_exact(net);
  put_base(s, net, rw, dep.d);
  if (silo) put_silo(s, net, rw, dep.base_top, dep.d);
  else put_pile(s, net, dep.base_top, dep.d);
  return s;
}

void add_options(CLI::App& app, Args& a) {
  std::vector<std::string> names;
  for (const auto& p : protocols()) names.push_back(p.name);
  app.add_option("--protocol", a.protocol, "P1 narrow (a), P2 narrow (b), P3 rained, P4 monodisperse (a); silos S1 "
                                           "rough, S2 smooth frictional, S3 smooth frictionless walls")
      ->required()
      ->check(CLI::IsMember(names));
  app.add_option("--first", a.first, "first realization index k")->check(program::count());
  app.add_option("--count", a.count, "realizations k = first .. first + count - 1")
      ->check(program::integer(1, 1000000))
      ->capture_default_str();
  app.add_option("--particles", a.particles,
                 "grains per realization; 0 = the registration's (piles 6000, silos as a fill of 12 W_s needs); any "
                 "other value is for tests and goes to its own folder")
      ->check(program::integer(0, 100000000));
  app.add_option("--out", a.out, "root of the summaries (<out>/<protocol>-n<grains>/k<k>.txt)")
      ->check(program::output_dir())
      ->capture_default_str();
  app.add_option("--stop-at", a.stop_at, "HH:MM UTC: start no new realization at or after this time (today)");
  app.add_option("--commit", a.commit, "grainline commit to record (default: the one at configure time)");
}

/// The registration's scene of a protocol (pile or silo), checked and its grain count fixed.
struct Scene {
  deposition::PileConfig pile;
  deposition::SiloConfig silo;
  std::uint64_t grains = 0;
};

Scene registered_scene(const Protocol& pr, std::uint64_t particles) {
  Scene sc;
  if (!pr.silo) {
    sc.pile.particles = particles ? particles : 6000;
    sc.pile.source = pr.source;
    if (pr.monodisperse) sc.pile.sizes = SizeDistribution::monodisperse(sc.pile.d);
    (void)deposition::make_pile_2d(sc.pile);
    sc.grains = sc.pile.particles;
  } else {
    auto& silo = sc.silo;
    silo.walls = pr.walls;
    silo.width = 20;
    silo.fill_height = 12 * silo.width;
    silo.particles = particles;  // 0: from the fill height
    sc.grains = silo.particles ? silo.particles
                               : deposition::silo_particles_for_height(2, silo.width, silo.depth, silo.fill_height,
                                                                       silo.sizes, silo.d);
    (void)deposition::make_silo_2d(silo);
  }
  return sc;
}

/// Pours realization k of the scene (its seed from the study's family) and summarises it.
Summary pour_realization(const Protocol& pr, const Scene& sc, std::uint64_t k, const std::string& commit,
                         const std::string& run_commit, bool& ok, double& cpu) {
  const std::uint64_t seed = deposition::realization_seed(k_study_seed, k);
  if (!pr.silo) {
    deposition::PileConfig c = sc.pile;
    c.seed = seed;
    auto dep = deposition::make_pile_2d(c);
    return pour_one(dep, pr, false, k, seed, commit, run_commit, sc.grains, ok, cpu);
  }
  deposition::SiloConfig c = sc.silo;
  c.seed = seed;
  auto dep = deposition::make_silo_2d(c);
  return pour_one(dep, pr, true, k, seed, commit, run_commit, sc.grains, ok, cpu);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Pour realizations of the pre-registered confirmatory study (docs/confirmatory.md), one summary each"};
  app.name("confirmatory");
  Args a;
  add_options(app, a);
  return program::run(app, argc, argv, [&] {
    const Protocol& pr = find_protocol(a.protocol);
    const int stop = a.stop_at.empty() ? -1 : parse_hhmm(a.stop_at);
    if (!a.stop_at.empty() && stop < 0) program::usage_fail("--stop-at: '", a.stop_at, "' is not HH:MM (UTC)");
    if (a.first > std::numeric_limits<std::uint64_t>::max() - a.count)
      program::usage_fail("--first ", a.first, " + --count ", a.count, " overflows");
    const std::string commit = a.commit.empty() ? std::string(GRAINLINE_COMMIT) : a.commit;
    const std::string run_commit = commit_at_run();

    const Scene sc = registered_scene(pr, a.particles);  // before any folder is made
    const std::string dir = a.out + "/" + pr.name + "-n" + std::to_string(sc.grains);
    program::prepare_output_dir("--out", dir);
    if (run_commit != "unknown" && commit != "unknown" && run_commit != commit)
      std::fprintf(stderr, "warning: the binary was configured at %s, the source tree is at %s (reconfigure)\n",
                   commit.c_str(), run_commit.c_str());

    std::uint64_t poured = 0, skipped = 0, failed = 0;
    double cpu = 0;
    bool stopped = false;
    for (std::uint64_t k = a.first; k < a.first + a.count; ++k) {
      char name[32];
      std::snprintf(name, sizeof name, "k%06llu.txt", static_cast<unsigned long long>(k));
      const std::string path = dir + "/" + name;
      if (std::filesystem::exists(path)) {
        ++skipped;
        continue;
      }
      if (past(stop)) {
        stopped = true;
        break;
      }
      bool ok = false;
      double c_s = 0;
      pour_realization(pr, sc, k, commit, run_commit, ok, c_s).write(path);
      ++poured;
      // Counts and costs only (no statistic of the study).
      if (!ok) ++failed;
      cpu += c_s;
      std::printf("%s %s k=%llu: %s, %.1f CPU s -> %s\n", utc_now().c_str(), pr.name,
                  static_cast<unsigned long long>(k), ok ? "ok" : "failed", c_s, path.c_str());
      std::fflush(stdout);
    }
    std::printf("%s: %llu poured (%llu failed), %llu already there, %.0f CPU s%s\n", pr.name,
                static_cast<unsigned long long>(poured), static_cast<unsigned long long>(failed),
                static_cast<unsigned long long>(skipped), cpu, stopped ? "; stopped at --stop-at" : "");
    return 0;
  });
}
