// A 2D silo of the paper (Supp. Note 2): grains rained into a silo of width W_s (20 or 40
// d_p) with rough, smooth frictional or smooth frictionless walls on a rough base, filled
// to about 12 widths, until at rest. Writes the packing with its contacts and forces (CSV,
// VTK) and its metrics (fill height, packing fraction, coordination, times, throughput).
//
//   silo_2d --walls rough --width 20 --out out/silo_2d
//   silo_2d --walls smooth_frictionless --fill 4      # a quicker, shallower silo
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>

#include "grainline/grainline.hpp"
#include "scene_run.hpp"

using namespace grainline;

int main(int argc, char** argv) {
  CLI::App app{"Fill a 2D silo (rough, smooth frictional or frictionless walls) and write the packing and its metrics"};
  std::uint64_t particles = 0;
  std::string walls = "rough";
  double width = 20, fill = 12;
  scene_run::CommonFlags flags;
  app.add_option("--walls", walls, "rough (fixed d_p grains), smooth_frictional or smooth_frictionless planes")
      ->check(CLI::IsMember({"rough", "smooth_frictional", "smooth_frictionless"}))
      ->capture_default_str();
  app.add_option("--width", width, "inner width W_s, d_p (the paper: 20 and 40)")->capture_default_str();
  app.add_option("--fill", fill, "fill height in widths (the paper: ~12); sets the grain count")->capture_default_str();
  app.add_option("--particles", particles, "grains poured instead of --fill (0 = from --fill)");
  flags.add_to(app, "out/silo_2d");
  CLI11_PARSE(app, argc, argv);

  try {
    std::filesystem::create_directories(flags.out);
    deposition::SiloConfig c;
    c.walls = walls == "rough"               ? deposition::SiloWalls::rough
              : walls == "smooth_frictional" ? deposition::SiloWalls::smooth_frictional
                                             : deposition::SiloWalls::smooth_frictionless;
    c.width = width;
    c.particles = particles;
    c.fill_height = fill * width;
    flags.apply(c);
    auto dep = deposition::make_silo_2d(c);
    const std::uint64_t n = dep.inserter.config().total;
    scene_run::header(dep.description, n, flags);
    scene_run::Throughput tp;
    scene_run::prepare(dep.sim, flags, tp);
    const auto r = deposition::pour_and_settle(dep.sim, dep.inserter, flags.pour());
    const auto net = dep.sim.network();

    scene_run::Metrics m;
    m.add("scene", dep.description);
    m.add("width_over_dp", width);
    m.add("sizes", flags.monodisperse ? "monodisperse" : "uniform 0.8-1.2 d_p");
    m.add("stiffness", flags.stiffness_name());
    m.add("sleep", flags.sleep ? "on" : "off");
    m.add("seed", static_cast<double>(flags.seed));
    scene_run::add_run(m, r, r.wall_seconds, *tp.particle_steps, r.steps);
    scene_run::add_silo(m, net, dep.base_top, dep.d, width * dep.d, 0, c.sizes);
    scene_run::write_outputs(flags.out, net, m);
    m.print();
    if (r.reason != deposition::StopReason::settled)
      std::fprintf(stderr, "warning: stopped on the time limit, not at rest (KE/grain %.2g J)\n", r.ke_per_particle);
    std::printf("written to %s/ (particles.csv, contacts.csv, particles.vtk, contacts.vtk, metrics.csv)\n",
                flags.out.c_str());
    return 0;
  } catch (const grainline::Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
