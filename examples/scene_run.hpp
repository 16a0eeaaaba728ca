#pragma once
// What the scene examples (pile_2d, silo_2d, pile_3d, silo_3d) share: the flags common to
// every scene (size, seed, output directory, stiffness set, sleeping, stop criteria), a
// throughput counter, and the outputs: particles CSV, contacts CSV, VTK, metrics.
#include "cli_args.hpp"
#include "run_checks.hpp"

#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "grainline/grainline.hpp"

namespace scene_run {

using namespace grainline;

/// Flags every scene takes, and how they map onto SceneCommon and PourOptions.
struct CommonFlags {
  std::uint64_t seed = 1;
  std::string out;
  std::string stiffness = "paper";
  double kn = 0;  // overrides the set's k_n (damping scaled to keep e = 0.70)
  bool sleep = false;
  double sleep_speed = SleepOptions{}.speed;
  double sleep_force = SleepOptions{}.wake_force;
  bool monodisperse = false;
  double ke = 1e-12;
  double time_limit = 200;
  double progress_every = 30;  // wall seconds between progress lines (0 = none)
  std::string inserter = "pour";

  void add_to(CLI::App& app, const std::string& default_out) {
    out = default_out;
    app.add_option("--seed", seed, "random seed (insertion positions and sizes)")->check(program::count());
    app.add_option("--inserter", inserter,
                   "pour: LAMMPS fix pour (batch of fraction x region / largest grain every fall time through the "
                   "region); batch: fill the region to the fraction once the last batch has left it")
        ->check(CLI::IsMember({"pour", "batch"}))
        ->capture_default_str();
    app.add_option("--out", out, "output directory (created; checked before any work)")
        ->check(program::output_dir())
        ->capture_default_str();
    app.add_option("--stiffness", stiffness,
                   "contact set of SPEC 3: paper (k_n 1e5), soft (1e4: dt 3.2x longer, fewer steps) or stiff (1e6)")
        ->check(CLI::IsMember({"paper", "soft", "stiff"}))
        ->capture_default_str();
    app.add_option("--kn", kn, "k_n in N/m instead of the set's (gamma_n scaled so that the restitution stays 0.70)")
        ->check(program::positive());
    app.add_flag("--monodisperse", monodisperse, "all grains d_p (default: uniform in [0.8, 1.2] d_p)");
    app.add_flag("--sleep", sleep, "let quiet, balanced grains sleep (skips settled work; moves the result a little)");
    app.add_option("--sleep-speed", sleep_speed, "with --sleep: speed below which a grain is quiet, m/s")
        ->check(program::positive())
        ->capture_default_str();
    app.add_option("--sleep-force", sleep_force,
                   "with --sleep: net force below which a quiet grain may sleep, fraction of its weight")
        ->check(program::positive())
        ->capture_default_str();
    app.add_option("--ke", ke, "rest criterion: kinetic energy per grain, J")
        ->check(program::positive())
        ->capture_default_str();
    app.add_option("--time-limit", time_limit, "stop after this much simulated time, s")
        ->check(program::positive())
        ->capture_default_str();
    app.add_option("--progress", progress_every, "wall seconds between progress lines on stderr (0 = none)")
        ->check(program::non_negative())
        ->capture_default_str();
  }

  void apply(deposition::SceneCommon& c) const {
    c.seed = seed;
    c.inserter = deposition::parse_inserter(inserter);
    if (stiffness == "soft") c.contact = contact::ContactParams::paper_soft();
    else if (stiffness == "stiff") c.contact = contact::ContactParams::paper_stiff();
    if (kn > 0) {
      // Same restitution: gamma_n grows like sqrt(k_n) at fixed mass (t_coll ~ k_n^-1/2).
      const auto ref = contact::ContactParams::paper_default();
      c.contact = contact::ContactParams::from_kn(kn, ref.gamma_n * std::sqrt(kn / ref.kn));
    }
    if (monodisperse) c.sizes = SizeDistribution::monodisperse(c.d);
    c.sleep.enabled = sleep;
    c.sleep.speed = sleep_speed;
    c.sleep.wake_force = sleep_force;
  }

  deposition::PourOptions pour() const {
    deposition::PourOptions o;
    o.ke_per_particle = ke;
    o.time_limit = time_limit;
    return o;
  }

  std::string stiffness_name() const {
    return kn > 0 ? "k_n " + std::to_string(kn) + " N/m" : stiffness;
  }
};

/// Mobile particle-steps actually integrated (the particle count grows while pouring, so
/// steps x final N would overstate the work): an observer adds the mobile count every
/// `every` steps. Also the process CPU time since attach: on a machine shared with other
/// jobs it varies less than the wall time (a descheduled process uses none).
struct Throughput {
  std::shared_ptr<double> particle_steps = std::make_shared<double>(0);
  std::clock_t cpu0 = std::clock();
  template <class Sim>
  void attach(Sim& sim, std::uint64_t every = 100) {
    cpu0 = std::clock();
    auto ps = particle_steps;
    sim.add_observer(every, [ps, every](const Sim& s) {
      *ps += static_cast<double>(s.mobile_count()) * static_cast<double>(every);
    });
  }
  double cpu_seconds() const { return static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC; }
};

/// Ordered key = value lines: printed, and written as metrics.csv (quantity,value).
class Metrics {
 public:
  void add(const std::string& key, double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    rows_.emplace_back(key, buf);
  }
  void add(const std::string& key, const std::string& v) { rows_.emplace_back(key, v); }
  void write(const std::string& path) const {
    std::ofstream os(path);
    require(static_cast<bool>(os), "cannot write '", path, "'");
    os << "quantity,value\n";
    for (const auto& [k, v] : rows_) {
      // A text value with a comma ("2D pile, rained") is quoted, as CSV readers expect.
      if (v.find(',') == std::string::npos) os << k << ',' << v << '\n';
      else os << k << ",\"" << v << "\"\n";
    }
  }
  void print() const {
    for (const auto& [k, v] : rows_) std::printf("%s = %s\n", k.c_str(), v.c_str());
  }

 private:
  std::vector<std::pair<std::string, std::string>> rows_;
};

/// Run-time figures common to every scene: stop reason, times, throughput, mass balance.
inline void add_run(Metrics& m, const deposition::PourResult& r, double wall, const Throughput& tp,
                    std::uint64_t steps) {
  const double cpu = tp.cpu_seconds();
  m.add("stop_reason", deposition::to_string(r.reason));
  m.add("poured", static_cast<double>(r.poured));
  m.add("resting", static_cast<double>(r.resting));
  m.add("left_domain", static_cast<double>(r.removed));
  m.add("ke_per_particle_J", r.ke_per_particle);
  m.add("simulated_s", r.sim_time);
  m.add("pour_end_s", r.pour_end_time);
  m.add("steps", static_cast<double>(steps));
  m.add("wall_s", wall);
  m.add("cpu_s", cpu);
  m.add("particle_steps_per_s", wall > 0 ? *tp.particle_steps / wall : 0.0);
  m.add("particle_steps_per_cpu_s", cpu > 0 ? *tp.particle_steps / cpu : 0.0);
  // The pour and the settling apart (split at the last insertion), as LAMMPS's two runs of
  // benchmarks/lammps/in.pile2d_pour_a with -var split 1.
  m.add("pour_steps", static_cast<double>(r.pour_steps));
  m.add("pour_wall_s", r.pour_wall_seconds);
  m.add("pour_cpu_s", r.pour_cpu_seconds);
  m.add("settle_steps", static_cast<double>(r.steps - r.pour_steps));
  m.add("settle_wall_s", r.wall_seconds - r.pour_wall_seconds);
  m.add("settle_cpu_s", r.cpu_seconds - r.pour_cpu_seconds);
  m.add("pour_particle_steps", r.pour_particle_steps);
  m.add("settle_particle_steps", r.particle_steps - r.pour_particle_steps);
}

/// Pile metrics (Supp. Table 1) in units of d_p, each handed to put(key, value).
template <int D, class Put>
void pile_shape_rows(const analysis::ContactNetwork<D>& net, double base_top, double d, Put&& put) {
  const auto s = analysis::pile_shape(net, base_top, d);
  put("H_P_over_dp", s.height / d);
  put("R_P_over_dp", s.radius / d);
  put("angle_of_repose_deg", s.angle_deg);
  put("core_packing", s.core_packing);
  put("coordination", s.coordination);
  put("coordination_non_rattlers", s.coordination_non_rattlers);
}

template <int D>
void add_pile_shape(Metrics& m, const analysis::ContactNetwork<D>& net, double base_top, double d) {
  pile_shape_rows(net, base_top, d, [&](const char* k, double v) { m.add(k, v); });
}

/// Silo metrics in units of d_p: fill height (free surface minus base top), the height the
/// scene builder expected for this N (packing fraction 0.82 in 2D, 0.60 in 3D), the bulk
/// packing fraction below the fill height (grain area or volume / W x H or W x L x H), and
/// the coordination. depth = 0 in 2D.
template <int D>
void add_silo(Metrics& m, const analysis::ContactNetwork<D>& net, double base_top, double d, double width,
              double depth, const SizeDistribution& sizes) {
  const double h = analysis::fill_height(net, base_top, d);
  double filled = 0;
  std::uint64_t n = 0;
  for (std::size_t i = 0; i < net.size(); ++i) {
    if (net.role[i] != Role::bulk) continue;
    const double r = net.radius[i];
    filled += D == 2 ? k_pi * r * r : 4.0 / 3.0 * k_pi * r * r * r;
    ++n;
  }
  const double space = D == 2 ? width * h : width * depth * h;
  analysis::PileShape s;
  analysis::coordination(net, s);
  m.add("fill_height_over_dp", h / d);
  m.add("fill_height_expected_over_dp",
        deposition::silo_height_for_particles(D, width / d, depth / d, n, sizes, d));
  m.add("fill_height_over_width", h / width);
  m.add("packing_fraction", space > 0 ? filled / space : 0.0);
  m.add("coordination", s.coordination);
  m.add("coordination_non_rattlers", s.coordination_non_rattlers);
}

/// Writes particles.csv, contacts.csv, particles.vtk, contacts.vtk and metrics.csv.
template <int D>
void write_outputs(const std::string& out, const analysis::ContactNetwork<D>& net, const Metrics& m) {
  io::write_particles_csv(out + "/particles.csv", net);
  io::write_contacts_csv(out + "/contacts.csv", net);
  io::write_particles_vtk(out + "/particles.vtk", net);
  io::write_contacts_vtk(out + "/contacts.vtk", net);
  m.write(out + "/metrics.csv");
}

/// Attaches the throughput counter and, if asked, progress lines to a scene's simulation.
template <class Sim>
void prepare(Sim& sim, const CommonFlags& f, Throughput& tp) {
  tp.attach(sim);
  if (f.progress_every > 0) sim.add_observer(1000, progress_reporter<Sim>(stderr, f.progress_every));
}

/// The scene and its settings, the first rows of every metrics file.
inline void add_settings(Metrics& m, const std::string& description, const CommonFlags& f) {
  m.add("scene", description);
  m.add("sizes", f.monodisperse ? "monodisperse" : "uniform 0.8-1.2 d_p");
  m.add("stiffness", f.stiffness_name());
  m.add("sleep", f.sleep ? "on" : "off");
  m.add("seed", static_cast<double>(f.seed));
  m.add("inserter", f.inserter);
}

/// Fails (nothing written: a packing that lost its grains must not pass for a result) if
/// the domain lost its grains; else writes every output, prints the metrics, warns if the
/// run did not come to rest.
template <int D>
void finish(const std::string& out, const analysis::ContactNetwork<D>& net, const Metrics& m,
            const deposition::PourResult& r, Holds holds, std::uint64_t poured, std::uint64_t lost) {
  check_kept(holds, poured, lost, r.resting);
  write_outputs(out, net, m);
  m.print();
  if (r.reason != deposition::StopReason::settled)
    std::fprintf(stderr, "warning: stopped on the time limit, not at rest (KE/grain %.2g J)\n", r.ke_per_particle);
  std::printf("written to %s/ (particles.csv, contacts.csv, particles.vtk, contacts.vtk, metrics.csv)\n", out.c_str());
}
template <int D>
void finish(const std::string& out, const analysis::ContactNetwork<D>& net, const Metrics& m,
            const deposition::PourResult& r, Holds holds) {
  finish(out, net, m, r, holds, r.poured, r.removed);
}

inline const std::vector<std::string>& wall_names() {
  static const std::vector<std::string> names = {"rough", "smooth_frictional", "smooth_frictionless"};
  return names;
}

inline deposition::SiloWalls parse_walls(const std::string& w) {
  if (w == "rough") return deposition::SiloWalls::rough;
  if (w == "smooth_frictional") return deposition::SiloWalls::smooth_frictional;
  require(w == "smooth_frictionless", "unknown silo walls '", w, "'");
  return deposition::SiloWalls::smooth_frictionless;
}

inline void header(const std::string& description, std::uint64_t n, const CommonFlags& f) {
  std::fprintf(stderr, "%s: %llu grains, %s stiffness, seed %llu, %s inserter%s\n", description.c_str(),
               static_cast<unsigned long long>(n), f.stiffness_name().c_str(),
               static_cast<unsigned long long>(f.seed), f.inserter.c_str(), f.sleep ? ", sleeping on" : "");
}

/// Pours and settles a Deposit (scenes.hpp) with progress lines and the throughput counter;
/// adds the settings and run rows to m; returns the result and the packing.
template <class Dep>
auto pour_scene(Dep& dep, const CommonFlags& flags, Metrics& m) {
  header(dep.description, dep.inserter.total(), flags);
  Throughput tp;
  prepare(dep.sim, flags, tp);
  const auto r = deposition::pour_and_settle(dep.sim, dep.inserter, flags.pour());
  add_settings(m, dep.description, flags);
  add_run(m, r, r.wall_seconds, tp, r.steps);
  m.add("neighbor_rebuilds", static_cast<double>(dep.sim.rebuild_count()));
  if (flags.sleep) m.add("asleep_at_end", static_cast<double>(dep.sim.asleep_count()));
  if (dep.inserter.kind() == deposition::InserterKind::pour) {
    // The fix-pour mapping this run used (LAMMPS prints "Particle insertion: nper every
    // nfreq steps"), so a LAMMPS twin deck can be checked against it.
    const auto& p = dep.inserter.pour();
    m.add("pour_nper", static_cast<double>(p.batch_size()));
    m.add("pour_nfreq", static_cast<double>(p.period(dep.sim.dt(), dep.sim.options().gravity.norm())));
    m.add("pour_batches", static_cast<double>(p.batches()));
    m.add("pour_short_batches", static_cast<double>(p.short_batches()));
    m.add("pour_missing", static_cast<double>(p.missing()));
  }
  return std::pair{r, dep.sim.network()};
}

inline deposition::PileSource parse_source(const std::string& s) {
  if (s == "a") return deposition::PileSource::narrow_a;
  if (s == "b") return deposition::PileSource::narrow_b;
  require(s == "rained", "unknown pile source '", s, "'");
  return deposition::PileSource::rained;
}

/// A pile, 2D or 3D: build, pour and settle, write the packing and its metrics.
template <int D>
void run_pile(deposition::PileConfig c, const CommonFlags& flags) {
  flags.apply(c);
  auto dep = deposition::make_pile<D>(c);
  program::prepare_output_dir("--out", flags.out);  // the scene is sound: now the folder
  Metrics m;
  const auto [r, net] = pour_scene(dep, flags, m);
  add_pile_shape(m, net, dep.base_top, dep.d);
  finish(flags.out, net, m, r, Holds::pile);
}

/// The whole silo program, 2D or 3D: flags, scene, pour, outputs. Defaults differ (the 3D
/// default is small enough to run in minutes).
struct SiloDefaults {
  double width = 20, depth = 25, fill = 12;
  const char* out = "out/silo";
  const char* title = "";
};

template <int D>
int silo_program(int argc, char** argv, const SiloDefaults& def) {
  CLI::App app{def.title};
  std::uint64_t particles = 0;
  std::string walls = "rough";
  double width = def.width, depth = def.depth, fill = def.fill;
  CommonFlags flags;
  app.add_option("--walls", walls, "rough (fixed d_p grains), smooth_frictional or smooth_frictionless planes")
      ->check(CLI::IsMember(wall_names()))
      ->capture_default_str();
  app.add_option("--width", width, "inner width W_s along x, d_p (the paper: 20, and 40 in 2D)")
      ->check(program::real(2, std::numeric_limits<double>::max(), true))
      ->capture_default_str();
  if constexpr (D == 3)
    app.add_option("--depth", depth, "inner size along y, d_p (the paper, as read in SPEC 5: 25)")
        ->check(program::positive())
        ->capture_default_str();
  app.add_option("--fill", fill, "fill height in widths (the paper: ~12); sets the grain count")
      ->check(program::positive())
      ->capture_default_str();
  app.add_option("--particles", particles, "grains poured instead of --fill (0 = from --fill)")
      ->check(program::count());
  flags.add_to(app, def.out);

  return program::run(app, argc, argv, [&] {
    deposition::SiloConfig c;
    c.walls = parse_walls(walls);
    c.width = width;
    c.depth = depth;
    c.particles = particles;
    c.fill_height = fill * width;
    flags.apply(c);
    auto dep = deposition::make_silo<D>(c);
    program::prepare_output_dir("--out", flags.out);
    Metrics m;
    const auto [r, net] = pour_scene(dep, flags, m);
    m.add("width_over_dp", width);
    if constexpr (D == 3) m.add("depth_over_dp", depth);
    add_silo(m, net, dep.base_top, dep.d, width * dep.d, D == 3 ? depth * dep.d : 0.0, c.sizes);
    finish(flags.out, net, m, r, Holds::silo);
    return 0;
  });
}

}  // namespace scene_run
