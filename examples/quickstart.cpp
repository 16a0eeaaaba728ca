// The main example: pour 2D piles from a narrow source, analyse their contact networks,
// and write what the paper's Figs 2 and 4 draw (contact lines over the packing, base
// stress from DEM and from the random walk) as CSV, for scripts/plot_quickstart.py.
//
//   quickstart --particles 1500 --realizations 4 --out out/quickstart
//   mpirun -np 8 quickstart --threads 1 --realizations 64 --store out/realizations
//
// Under mpirun the piles are spread over the ranks and merged on rank 0 in realization
// order (the same bits as one process); with --store each finished pile is written at
// once, a rerun pours only the missing ones, and a larger --realizations extends the
// ensemble (docs/ensembles.md).
//
// It reads like the paper's methods: scene (Supp. Note 2), run until at rest, analyse
// (contact vectors R, ensemble fields, streamlines, random walk, base stress).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>

#include "grainline/deposition/poured_ensemble.hpp"
#include "grainline/deposition/realization_store.hpp"
#include "grainline/grainline.hpp"
#include "grainline/io/ensemble_csv.hpp"
#include "scene_run.hpp"  // the shared argument checks, main wrapper and lost-grain rule
#ifdef GRAINLINE_WITH_MPI
#include "grainline/deposition/mpi_ensemble.hpp"
#endif

using namespace grainline;

namespace {
// One realization's result, or the merge of many: the pile's analysis and its pour (the
// records of the paper driver's realizations, so one store format serves both).
using Piles = deposition::PouredEnsemble<analysis::PileEnsemble<2>>;

/// The command line.
struct Args {
  std::uint64_t particles = 1500, seed = 1;
  std::size_t realizations = 4;
  unsigned threads = 0;
  std::string out = "out/quickstart", source = "a", store_dir;
};

void add_options(CLI::App& app, Args& a) {
  app.add_option("--particles", a.particles, "grains poured per pile (the paper's piles: ~6000)")
      ->check(program::integer(1));
  // The dips and error bars are over realizations: one is refused before pouring, not
  // after it (and zero used to dereference an empty profile).
  app.add_option("--realizations", a.realizations, "independent piles, at least 2 (the paper: 1000)")
      ->check(program::integer(2, 1000000000));
  app.add_option("--threads", a.threads, "piles poured at once (0 = all cores)")->check(program::integer(0, 4096));
  app.add_option("--seed", a.seed, "ensemble seed (realization k gets its own seed from it)")
      ->check(program::count());
  app.add_option("--source", a.source, "narrow source a (10 x 50 d_p at 60 d_p) or b (10 x 10 at 45)")
      ->check(CLI::IsMember({"a", "b"}));
  app.add_option("--out", a.out, "output directory (created; checked before any work)")->check(program::output_dir());
  app.add_option("--store", a.store_dir,
                 "keep each finished pile in this folder (one file per pile); a rerun pours only the missing ones");
}

/// Writes what the plots draw: the merged ensemble, contact and force lines and fields,
/// the first pile's particles with R (when this run poured it), the base stress, and
/// summary.csv; prints the pile's shape and dips.
void write_results(const Args& args, const deposition::EnsembleKey& key, const Piles& all,
                   const analysis::ContactNetwork<2>* first, double d) {
  const std::string& out = args.out;
  const std::size_t realizations = args.realizations;
  const std::uint64_t particles = args.particles;
  const auto& ensemble = all.ensemble;
  const double wall = all.totals.wall, simt = all.totals.sim;
  const std::uint64_t removed = all.totals.removed;
  if (all.totals.not_settled)
    std::fprintf(stderr, "warning: %llu piles stopped on the time limit, not at rest\n",
                 static_cast<unsigned long long>(all.totals.not_settled));
  // The merged ensemble itself (without timings, so runs compare byte for byte), in the
  // store's format: a later run or another machine reads it back.
  deposition::save_result(out + "/ensemble.grle", key, 0, realizations, ensemble);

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
  if (first) {
    const auto R0 = analysis::contact_vectors(*first);
    io::write_particles_csv(out + "/particles.csv", *first, &R0);
  } else {
    std::printf("pile 0 was read from the store: particles.csv is not written (the run that poured it wrote it)\n");
  }

  // Base stress: DEM and RW, ensemble mean and standard error (sigma / T_W in 1/d_p).
  io::write_base_stress_csv(out + "/base_stress.csv", ensemble.base_stress_dem(), ensemble.base_stress_rw(), d, d);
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
}

/// Pours the ensemble (spread over the ranks under MPI, merged in realization order),
/// keeping each finished pile in --store when given. Empty on the ranks other than 0.
template <class PourOne>
std::optional<Piles> pour_piles(const Args& args, const deposition::EnsembleKey& key, PourOne& pour_one,
                                const Piles& empty, const deposition::EnsembleOptions& eo, int ranks) {
  std::optional<deposition::RealizationStore> store;
  if (!args.store_dir.empty()) store.emplace(args.store_dir, key);
  deposition::ShareCounts counts;
#ifdef GRAINLINE_WITH_MPI
  auto merged = deposition::mpi::run_ensemble(args.realizations, pour_one, empty, eo, store ? &*store : nullptr,
                                              MPI_COMM_WORLD, &counts);
  const auto poured = deposition::mpi::sum_over_ranks(counts.poured);
  const auto reused = deposition::mpi::sum_over_ranks(counts.reused);
  if (!merged) return std::nullopt;
  std::printf("%zu piles over %d ranks: %llu poured, %llu read from the store\n", args.realizations, ranks,
              static_cast<unsigned long long>(poured), static_cast<unsigned long long>(reused));
  return std::move(*merged);
#else
  (void)ranks;
  Piles all = deposition::run_stored_ensemble(args.realizations, pour_one, empty, store ? &*store : nullptr, eo, &counts);
  if (store)
    std::printf("%zu piles: %zu poured, %zu read from %s\n", args.realizations, counts.poured, counts.reused,
                store->folder().c_str());
  return all;
#endif
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Pour 2D narrow-source piles, analyse their contact networks, write CSV for the plots"};
  Args args;
  add_options(app, args);
  return program::run(app, argc, argv, [&] {
#ifdef GRAINLINE_WITH_MPI
    deposition::mpi::Environment mpi(argc, argv);  // MPI lives as long as the run
    const bool root = mpi.root();
    const int ranks = mpi.size();
#else
    const bool root = true;
    const int ranks = 1;
#endif
    deposition::PileConfig scene;
    scene.particles = args.particles;
    scene.source = args.source == "a" ? deposition::PileSource::narrow_a : deposition::PileSource::narrow_b;
    const double d = scene.d;
    const double R = deposition::expected_heap_radius(2, scene.source, args.particles);
    (void)deposition::make_pile_2d(scene);  // the scene's sizes are checked before any pouring
    if (root) program::prepare_output_dir("--out", args.out);

    analysis::PileEnsembleConfig<2> ec;
    ec.half_width = (1.25 * R + 10) * d;
    ec.height = 0.6 * R * d;
    std::mutex m;
    analysis::ContactNetwork<2> first;
    bool have_first = false;
    deposition::EnsembleOptions eo;
    eo.seed = args.seed;
    eo.threads = args.threads;
    if (root)
      eo.progress = [](std::size_t k, std::size_t n, double s) { deposition::print_progress("piles poured", k, n, s); };
    // Each realization pours and analyses one pile; results merge in realization order so
    // the ensemble depends neither on the thread count nor on the number of ranks.
    auto pour_one = [&](std::size_t k, std::uint64_t s) {
      deposition::PileConfig c = scene;
      c.seed = s;
      auto dep = deposition::make_pile_2d(c);
      Piles one{analysis::PileEnsemble<2>(ec), {}};
      const auto net = deposition::pour_and_add(dep, one, [](const deposition::PourResult& r) {
        scene_run::check_kept(scene_run::Holds::pile, r.poured, r.removed, r.resting);  // lost grains fail the run
      });
      if (k == 0) {
        std::lock_guard<std::mutex> lock(m);
        first = net;
        have_first = true;
      }
      return one;
    };
    const Piles empty{analysis::PileEnsemble<2>(ec), {}};
    const deposition::EnsembleKey key{"quickstart_pile2d", args.source == "a" ? "narrow_a" : "narrow_b",
                                      args.particles, args.seed};
    auto all = pour_piles(args, key, pour_one, empty, eo, ranks);
    if (!root || !all) return 0;
    write_results(args, key, *all, have_first ? &first : nullptr, d);
    return 0;
  });
}
