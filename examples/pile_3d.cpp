// A small 3D pile of the paper (Supp. Note 2): spheres poured from the narrow cylindrical
// source (a) (radius 7 d_p, 60 d_p long, 50 d_p above the base) or rained from a wide one,
// onto a rough base, until at rest. Writes the packing with its contacts and forces (CSV,
// VTK) and its metrics (H_P, R_P, angle of repose, core packing, coordination, times,
// throughput). The default is a few thousand spheres (minutes); the paper's is ~350 000.
// So few spheres, dropped from 50 d_p, do not build a heap: they bounce, spread into a
// mound a few grains high (H_P ~2 d_p at 3000) and some leave the base; the angle of repose
// means something only from a few tens of thousands on (docs/deposition.md).
//
//   pile_3d --particles 3000 --out out/pile_3d
//   pile_3d --source rained --stiffness soft
#include "scene_run.hpp"

using namespace grainline;

int main(int argc, char** argv) {
  CLI::App app{"Pour a small 3D pile (narrow source a or rained) and write the packing and its metrics"};
  std::uint64_t particles = 3000;
  std::string source = "a";
  double base = 0;
  scene_run::CommonFlags flags;
  app.add_option("--particles", particles, "spheres poured (the paper's 3D pile: ~350 000)")
      ->check(program::integer(1))
      ->capture_default_str();
  app.add_option("--source", source, "a: cylinder R 7 d_p, 60 long, at 50 d_p; rained: as wide as the heap")
      ->check(CLI::IsMember({"a", "rained"}))
      ->capture_default_str();
  app.add_option("--base", base, "half width (radius in 3D) of the rough base, d_p; grains that bounce off it leave and are counted (0 = 1.25 x the expected heap radius + 10)")
      ->check(program::non_negative());
  flags.add_to(app, "out/pile_3d");

  return program::run(app, argc, argv, [&] {
    deposition::PileConfig c;
    c.particles = particles;
    c.source = scene_run::parse_source(source);
    c.base_half_width = base;
    scene_run::run_pile<3>(c, flags);
    return 0;
  });
}
