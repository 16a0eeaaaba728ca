// A 2D pile of the paper (Supp. Note 2): poured from narrow source (a) or (b), rained, or
// discharged from a hopper, on a rough base, until at rest. Writes the packing with its
// contacts and forces (CSV, VTK) and its metrics (H_P, R_P, angle of repose, core packing,
// coordination, times, throughput).
//
//   pile_2d --source a --particles 1500 --out out/pile_2d
//   pile_2d --hopper --particles 6000 --out out/hopper
//   pile_2d --source a --stiffness soft          # 3.2x longer dt, fewer steps
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>

#include "grainline/grainline.hpp"
#include "scene_run.hpp"

using namespace grainline;

int main(int argc, char** argv) {
  CLI::App app{"Pour a 2D pile (narrow source a/b, rained or hopper discharge) and write the packing and its metrics"};
  std::uint64_t particles = 1500;
  std::string source = "a";
  bool hopper = false;
  scene_run::CommonFlags flags;
  app.add_option("--particles", particles, "grains poured (the paper's 2D piles: ~6000)")->capture_default_str();
  app.add_option("--source", source, "a: 10 x 50 d_p at 60 d_p; b: 10 x 10 at 45; rained: as wide as the heap")
      ->check(CLI::IsMember({"a", "b", "rained"}))
      ->capture_default_str();
  app.add_flag("--hopper", hopper, "hopper discharge instead (Supp. Note 2 c: fill, drain, open the gate); ignores --source");
  flags.add_to(app, "out/pile_2d");
  CLI11_PARSE(app, argc, argv);

  try {
    std::filesystem::create_directories(flags.out);
    scene_run::Metrics m;
    scene_run::Throughput tp;
    analysis::ContactNetwork<2> net;
    double base_top = 0, d = 0, wall = 0;
    std::uint64_t steps = 0;
    deposition::PourResult last;
    if (hopper) {
      deposition::HopperConfig c;
      c.particles = particles;
      flags.apply(c);
      auto h = deposition::make_hopper_2d(c);
      scene_run::header(h.dep.description, particles, flags);
      scene_run::prepare(h.dep.sim, flags, tp);
      const auto r = deposition::run_hopper(h, flags.pour());
      m.add("scene", h.dep.description);
      m.add("fill_stop_reason", deposition::to_string(r.fill.reason));
      m.add("fill_simulated_s", r.fill.sim_time);
      m.add("left_in_hopper", static_cast<double>(r.left_in_hopper));
      last = r.discharge;
      last.pour_end_time = r.fill.pour_end_time;  // the discharge itself pours nothing
      wall = r.fill.wall_seconds + r.discharge.wall_seconds;
      steps = r.fill.steps + r.discharge.steps;
      net = h.dep.sim.network();
      base_top = h.dep.base_top;
      d = h.dep.d;
    } else {
      deposition::PileConfig c;
      c.particles = particles;
      c.source = source == "a"   ? deposition::PileSource::narrow_a
                 : source == "b" ? deposition::PileSource::narrow_b
                                 : deposition::PileSource::rained;
      flags.apply(c);
      auto dep = deposition::make_pile_2d(c);
      scene_run::header(dep.description, particles, flags);
      scene_run::prepare(dep.sim, flags, tp);
      last = deposition::pour_and_settle(dep.sim, dep.inserter, flags.pour());
      m.add("scene", dep.description);
      wall = last.wall_seconds;
      steps = last.steps;
      net = dep.sim.network();
      base_top = dep.base_top;
      d = dep.d;
    }
    m.add("sizes", flags.monodisperse ? "monodisperse" : "uniform 0.8-1.2 d_p");
    m.add("stiffness", flags.stiffness_name());
    m.add("sleep", flags.sleep ? "on" : "off");
    m.add("seed", static_cast<double>(flags.seed));
    scene_run::add_run(m, last, wall, *tp.particle_steps, steps);
    scene_run::add_pile_shape(m, net, base_top, d);
    scene_run::write_outputs(flags.out, net, m);
    m.print();
    if (last.reason != deposition::StopReason::settled)
      std::fprintf(stderr, "warning: stopped on the time limit, not at rest (KE/grain %.2g J)\n", last.ke_per_particle);
    std::printf("written to %s/ (particles.csv, contacts.csv, particles.vtk, contacts.vtk, metrics.csv)\n",
                flags.out.c_str());
    return 0;
  } catch (const grainline::Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
