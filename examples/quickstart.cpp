// The main example: pour 2D piles from a narrow source, analyse their contact networks,
// and write what the paper's Figs 2 and 4 draw (contact lines over the packing, base
// stress from DEM and from the random walk) as CSV, for scripts/plot_quickstart.py.
//
//   quickstart --particles 1500 --realizations 4 --out out/quickstart
//
// It reads like the paper's methods: scene (Supp. Note 2), run until at rest, analyse
// (contact vectors R, ensemble fields, streamlines, random walk, base stress).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>

#include "grainline/grainline.hpp"
#include "scene_run.hpp"  // the shared argument checks, main wrapper and lost-grain rule

using namespace grainline;

int main(int argc, char** argv) {
  CLI::App app{"Pour 2D narrow-source piles, analyse their contact networks, write CSV for the plots"};
  std::uint64_t particles = 1500, seed = 1;
  std::size_t realizations = 4;
  unsigned threads = 0;
  std::string out = "out/quickstart", source = "a";
  app.add_option("--particles", particles, "grains poured per pile (the paper's piles: ~6000)")
      ->check(program::integer(1));
  // The dips and error bars are over realizations: one is refused before pouring, not
  // after it (and zero used to dereference an empty profile).
  app.add_option("--realizations", realizations, "independent piles, at least 2 (the paper: 1000)")
      ->check(program::integer(2, 1000000000));
  app.add_option("--threads", threads, "piles poured at once (0 = all cores)")->check(program::integer(0, 4096));
  app.add_option("--seed", seed, "ensemble seed (realization k gets its own seed from it)")
      ->check(program::count());
  app.add_option("--source", source, "narrow source a (10 x 50 d_p at 60 d_p) or b (10 x 10 at 45)")
      ->check(CLI::IsMember({"a", "b"}));
  app.add_option("--out", out, "output directory (created; checked before any work)")->check(program::output_dir());

  return program::run(app, argc, argv, [&] {
    deposition::PileConfig scene;
    scene.particles = particles;
    scene.source = source == "a" ? deposition::PileSource::narrow_a : deposition::PileSource::narrow_b;
    const double d = scene.d;
    const double R = deposition::expected_heap_radius(2, scene.source, particles);
    (void)deposition::make_pile_2d(scene);  // the scene's sizes are checked before any pouring
    program::prepare_output_dir("--out", out);

    analysis::PileEnsembleConfig<2> ec;
    ec.half_width = (1.25 * R + 10) * d;
    ec.height = 0.6 * R * d;
    std::mutex m;
    analysis::PileEnsemble<2> ensemble(ec);
    analysis::ContactNetwork<2> first;
    deposition::EnsembleOptions eo;
    eo.seed = seed;
    eo.threads = threads;
    eo.progress = [](std::size_t k, std::size_t n, double s) { deposition::print_progress("piles poured", k, n, s); };
    // Each realization pours and analyses one pile; results merge in realization order so
    // the ensemble does not depend on the thread count.
    auto piles = deposition::run_ensemble(
        realizations,
        [&](std::size_t k, std::uint64_t s) {
          deposition::PileConfig c = scene;
          c.seed = s;
          auto dep = deposition::make_pile_2d(c);
          const auto r = deposition::pour_and_settle(dep.sim, dep.inserter);
          auto net = dep.sim.network();
          analysis::PileEnsemble<2> one(ec);
          one.add(net);
          if (k == 0) {
            std::lock_guard<std::mutex> lock(m);
            first = net;
          }
          return std::pair{std::move(one), r};
        },
        eo);
    double wall = 0, simt = 0;
    std::uint64_t removed = 0;
    for (auto& [one, r] : piles) {
      ensemble.merge(one);
      wall += r.wall_seconds;
      simt += r.sim_time;
      removed += r.removed;
      scene_run::check_kept(scene_run::Holds::pile, r.poured, r.removed, r.resting);
      if (r.reason != deposition::StopReason::settled)
        std::fprintf(stderr, "warning: a pile stopped on the time limit, not at rest (KE/particle %.2g J)\n",
                     r.ke_per_particle);
    }

    // Contact lines: streamlines of the ensemble-mean R field, seeded along the top.
    const analysis::GridSampler<2> sampler(ensemble.contact_field(), 1);
    const auto seeds = analysis::seeds_along_top(sampler, 2);
    const auto lines = analysis::trace_streamlines<2>(sampler, std::span<const Vec2>(seeds));
    const analysis::GridSampler<2> fsampler(ensemble.force_field(), 1);
    const auto flines = analysis::trace_streamlines<2>(fsampler, std::span<const Vec2>(seeds));
    io::write_streamlines_csv(out + "/contact_lines.csv", lines);
    io::write_streamlines_csv(out + "/force_lines.csv", flines);
    io::write_field_csv(out + "/contact_field.csv", ensemble.contact_field());
    io::write_field_csv(out + "/layering_field.csv", ensemble.layering_field());
    const auto R0 = analysis::contact_vectors(first);
    io::write_particles_csv(out + "/particles.csv", first, &R0);

    // Base stress: DEM and RW, ensemble mean and standard error.
    {
      std::ofstream os(out + "/base_stress.csv");
      os << "x_over_dp,dem_sigma_over_tw,dem_stderr,rw_sigma_over_tw,rw_stderr\n";
      const auto& a = ensemble.base_stress_dem();
      const auto& b = ensemble.base_stress_rw();
      const auto am = a.mean(), ae = a.standard_error(), bm = b.mean(), be = b.standard_error();
      for (std::size_t k = 0; k < a.coord().size(); ++k)
        os << a.coord()[k] / d << ',' << am[k] * d << ',' << ae[k] * d << ',' << bm[k] * d << ',' << be[k] * d
           << '\n';
    }
    const auto dip_dem = analysis::central_dip(ensemble.base_stress_dem());
    const auto dip_rw = analysis::central_dip(ensemble.base_stress_rw());
    const auto shape = ensemble.mean_shape();
    {
      std::ofstream os(out + "/summary.csv");
      os << "quantity,value\n"
         << "realizations," << ensemble.realizations() << "\nparticles_poured," << particles
         << "\nremoved_per_pile," << static_cast<double>(removed) / realizations << "\nH_P_over_dp,"
         << shape.height / d << "\nR_P_over_dp," << shape.radius / d << "\nangle_of_repose_deg," << shape.angle_deg
         << "\ncore_packing," << shape.core_packing << "\ncoordination," << shape.coordination
         << "\ndip_dem," << dip_dem.dip << "\ndip_dem_stderr," << dip_dem.standard_error << "\ndip_rw,"
         << dip_rw.dip << "\ndip_rw_stderr," << dip_rw.standard_error << "\nstranded_weight_fraction,"
         << ensemble.stranded_fraction() << "\nsimulated_seconds_per_pile," << simt / realizations
         << "\nwall_seconds_per_pile," << wall / realizations << "\n";
    }
    std::printf("%zu piles of %llu grains: H_P = %.1f d_p, R_P = %.1f d_p, angle of repose %.1f deg\n",
                ensemble.realizations(), static_cast<unsigned long long>(particles), shape.height / d,
                shape.radius / d, shape.angle_deg);
    std::printf("central dip of the base stress: DEM %.3f +- %.3f, RW %.3f +- %.3f\n", dip_dem.dip,
                dip_dem.standard_error, dip_rw.dip, dip_rw.standard_error);
    std::printf("%.1f s of simulated time and %.1f s of wall time per pile\n", simt / realizations,
                wall / realizations);
    std::printf("CSV written to %s/\n", out.c_str());
    return 0;
  });
}
