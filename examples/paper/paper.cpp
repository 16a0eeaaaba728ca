// The paper (SPEC §7), reproduced at laptop scale: one subcommand per figure, each pours
// its ensembles on all cores, analyses them and writes CSV into --out (one folder per
// case); scripts/plot_paper.py draws the PNGs, scripts/paper.sh <fig> runs both.
//
//   paper fig2      contact lines of 2D piles (narrow source, rained, monodisperse), Fig. 2f
//                   orientation of R in the core; --3d adds small 3D piles (axisymmetric)
//   paper fig3      contact lines of 2D silos (rough, smooth frictional, frictionless);
//                   --3d adds a small 3D rough silo
//   paper fig4      base stress DEM vs RW of each pile, silo F(depth) DEM vs RW + Janssen fit
//                   (reuses the ensembles of fig2 and fig3 when they are of the same size)
//   paper supp11    contact, RW and force lines overlaid (narrow-source pile, rough silo)
//   paper evolution Supp. Note 4: frames every 0.25 s of contact lines over layering and of
//                   the displacement field S (streamlines over log10 |S|)
//
// Default sizes (2D): piles of 1500 grains (the paper: ~6000), 24 per case (the paper:
// 1000 / 400); silos W_s = 10 d_p filled to 12 W_s (~1250 grains; the paper: W_s = 20,
// ~5000 grains), 16 per case (the paper: 600). On a 2-core machine fig2 + fig3 take about
// an hour together. The paper's sizes: --particles 6000 --realizations 1000, and
// --silo-width 20 --silo-realizations 600.
#include <algorithm>

#include "cli_args.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>

#include "paper_common.hpp"

using namespace grainline;
using paper::Knobs;

namespace {

struct PileKnobs {
  std::uint64_t particles = 1500;
  std::size_t realizations = 24;
  bool three_d = false;
  std::uint64_t particles_3d = 4000;
  std::size_t realizations_3d = 4;
  double source_bottom = 0;  // d_p; 0: each protocol's
};
struct SiloKnobs {
  double width = 10;
  std::uint64_t particles = 0;  // 0: fill to 12 W_s
  std::size_t realizations = 16;
  bool three_d = false;
  double width_3d = 8, depth_3d = 10, fill_3d = 60;
  std::size_t realizations_3d = 4;
};

void add_common(CLI::App* c, Knobs& k) {
  c->add_option("--out", k.out, "output folder (one subfolder per case)")
      ->check(program::output_dir())
      ->capture_default_str();
  c->add_option("--threads", k.threads, "realizations poured at once (0 = all cores)")
      ->check(program::integer(0, 4096));
  c->add_option("--seed", k.seed, "ensemble seed (realization k gets its own seed from it)")
      ->check(program::count())
      ->capture_default_str();
  c->add_flag("--force", k.force, "pour again even if the case's folder holds an ensemble of the same size");
  c->add_option("--case", k.only,
                "run only this case (repeatable): pile2d_narrow, pile2d_rained, pile2d_mono, pile3d_narrow, "
                "pile3d_rained, silo2d_rough, silo2d_smooth, silo2d_frictionless, silo3d_rough; also "
                "pile2d_narrow_b (narrow source (b), only when named)");
}
// The dips, fits and error bars are over realizations: one is refused before pouring,
// not after (a 6000-grain 3D pile of one realization used to fail only at the analysis).
const CLI::Validator k_ensemble =
    program::integer(2, 1000000000).description("at least 2 (standard errors are over realizations)");

void add_pile(CLI::App* c, PileKnobs& p, bool with_3d) {
  c->add_option("--particles", p.particles, "grains per 2D pile (paper: ~6000)")
      ->check(program::integer(1))
      ->capture_default_str();
  c->add_option("--realizations", p.realizations, "2D piles per case (paper: 1000)")->check(k_ensemble)->capture_default_str();
  c->add_option("--source-bottom", p.source_bottom,
                "2D piles: lower edge of the pouring region, d_p above the base (0: the protocol's, 60 for "
                "narrow source (a) and rained, 45 for (b)); the case's folder gets _bottom<H>")
      ->check(program::non_negative())
      ->capture_default_str();
  if (!with_3d) return;
  c->add_flag("--3d", p.three_d, "also pour small 3D piles (narrow source, rained)");
  c->add_option("--particles-3d", p.particles_3d, "grains per 3D pile (paper: ~350 000)")
      ->check(program::integer(1))
      ->capture_default_str();
  c->add_option("--realizations-3d", p.realizations_3d, "3D piles per case (paper: 30)")->check(k_ensemble)->capture_default_str();
}
void add_silo(CLI::App* c, SiloKnobs& s, bool with_3d) {
  c->add_option("--silo-width", s.width, "2D silo width W_s, d_p (paper: 20)")
      ->check(program::real(2, std::numeric_limits<double>::max(), true))
      ->capture_default_str();
  c->add_option("--silo-particles", s.particles, "grains per 2D silo (0 = fill to 12 W_s)")
      ->check(program::count())
      ->capture_default_str();
  c->add_option("--silo-realizations", s.realizations, "2D silos per case (paper: 600)")->check(k_ensemble)->capture_default_str();
  if (!with_3d) return;
  c->add_flag("--3d", s.three_d, "also fill a small 3D rough silo");
  c->add_option("--silo-width-3d", s.width_3d, "3D silo width, d_p (paper: 20)")
      ->check(program::real(2, std::numeric_limits<double>::max(), true))
      ->capture_default_str();
  c->add_option("--silo-depth-3d", s.depth_3d, "3D silo depth (y), d_p (paper: 25)")
      ->check(program::positive())
      ->capture_default_str();
  c->add_option("--silo-fill-3d", s.fill_3d, "3D silo fill height, d_p (paper: ~266)")
      ->check(program::positive())
      ->capture_default_str();
  c->add_option("--silo-realizations-3d", s.realizations_3d, "3D silos (paper: 300)")->check(k_ensemble)->capture_default_str();
}

Knobs with(const Knobs& k, std::size_t realizations) {
  Knobs o = k;
  o.realizations = realizations;
  return o;
}

void run_piles(const Knobs& k, const PileKnobs& p, bool narrow_only = false) {
  deposition::PileConfig a;
  a.particles = p.particles;
  a.source = deposition::PileSource::narrow_a;
  a.source_bottom = p.source_bottom;
  const Knobs k2 = with(k, p.realizations);
  paper::run_pile_case<2>({"pile2d_narrow", a, 2}, k2);
  // Narrow source (b) (Supp. Note 2, 1.1.1b: a 10 x 10 d_p region at 45 d_p, area fraction
  // 0.4, less impact): only when asked for by name, it is not one of the figures' cases.
  if (k.named("pile2d_narrow_b")) {
    deposition::PileConfig b = a;
    b.source = deposition::PileSource::narrow_b;
    paper::run_pile_case<2>({"pile2d_narrow_b", b, 2}, k2);
  }
  if (narrow_only) return;
  deposition::PileConfig rained = a;
  rained.source = deposition::PileSource::rained;
  paper::run_pile_case<2>({"pile2d_rained", rained, 2}, k2);
  deposition::PileConfig mono = a;
  mono.sizes = SizeDistribution::monodisperse(a.d);
  paper::run_pile_case<2>({"pile2d_mono", mono, 2}, k2);
  if (!p.three_d) return;
  deposition::PileConfig a3 = a;
  a3.particles = p.particles_3d;
  a3.source_bottom = 0;  // a 2D knob
  const Knobs k3 = with(k, p.realizations_3d);
  paper::run_pile_case<3>({"pile3d_narrow", a3, 3}, k3);
  deposition::PileConfig r3 = a3;
  r3.source = deposition::PileSource::rained;
  paper::run_pile_case<3>({"pile3d_rained", r3, 3}, k3);
}

void run_silos(const Knobs& k, const SiloKnobs& s, bool rough_only = false) {
  deposition::SiloConfig c;
  c.width = s.width;
  c.particles = s.particles;
  const Knobs k2 = with(k, s.realizations);
  c.walls = deposition::SiloWalls::rough;
  paper::run_silo_case<2>({"silo2d_rough", c, 2}, k2);
  if (rough_only) return;
  c.walls = deposition::SiloWalls::smooth_frictional;
  paper::run_silo_case<2>({"silo2d_smooth", c, 2}, k2);
  c.walls = deposition::SiloWalls::smooth_frictionless;
  paper::run_silo_case<2>({"silo2d_frictionless", c, 2}, k2);
  if (!s.three_d) return;
  deposition::SiloConfig c3;
  c3.walls = deposition::SiloWalls::rough;
  c3.width = s.width_3d;
  c3.depth = s.depth_3d;
  c3.fill_height = s.fill_3d;
  paper::run_silo_case<3>({"silo3d_rough", c3, 3}, with(k, s.realizations_3d));
}

// ------------------------------------------------------------------------------ evolution

struct Frame {
  using VF = analysis::VectorField<analysis::Cartesian<2>>;
  using SF = analysis::ScalarField<analysis::Cartesian<2>>;
  VF contact, disp;
  SF layering;
  double time = 0;
  std::size_t realizations = 0;
  explicit Frame(const analysis::Grid<2>& g) : contact(g), disp(g), layering(g) {}
  void merge(const Frame& o) {
    contact.merge(o.contact);
    disp.merge(o.disp);
    layering.merge(o.layering);
    time = std::max(time, o.time);
    realizations += o.realizations;
  }
};

/// Displacement lines seeded on a lattice of cells (every `stride`-th along each axis) where
/// |S| is drawn (analysis::seeds_on_lattice).
analysis::StreamlineSet<2> displacement_lines(const Frame::VF& disp, int stride, analysis::TraceOptions opt) {
  const analysis::GridSampler<2> sampler(disp, 1);
  const auto seeds = analysis::seeds_on_lattice(sampler, stride, opt.min_magnitude);
  return analysis::trace_streamlines<2>(sampler, std::span<const Vec2>(seeds), opt);
}

void run_evolution(const Knobs& k, std::uint64_t particles, double interval) {
  const std::string dir = k.out + "/evolution";
  std::filesystem::create_directories(dir);
  deposition::PileConfig scene;
  scene.particles = particles;
  const double d = scene.d;
  const double R = deposition::expected_heap_radius(2, scene.source, particles);
  const double hw = (1.25 * R + 10) * d;
  const auto grid = analysis::Grid<2>::covering(Vec2(-hw, 0.5 * d), Vec2(hw, 0.5 * d + (0.6 * R + 10) * d),
                                                Vec2(d, d), Vec2(0.0, 0.5 * d));
  std::printf("evolution: %llu grains, %zu realizations, a frame every %.2f s\n",
              static_cast<unsigned long long>(particles), k.realizations, interval);
  const auto t0 = std::chrono::steady_clock::now();
  auto runs = deposition::run_ensemble(
      k.realizations,
      [&](std::size_t, std::uint64_t s) {
        deposition::PileConfig c = scene;
        c.seed = s;
        auto dep = deposition::make_pile_2d(c);
        std::vector<Frame> frames;
        observers::SnapshotRecorder<2> rec(interval);
        rec.on_pair([&](const auto& before, const auto& after, const analysis::ContactNetwork<2>& net) {
          Frame f(grid);
          const auto R = analysis::contact_vectors(net);
          analysis::bin_vectors(f.contact, net, std::span<const Vec2>(R.r));
          const auto layer = analysis::layering_order(net);
          analysis::bin_scalars(f.layering, net, std::span<const double>(layer));
          analysis::bin_displacements(f.disp, analysis::displacement(before, after));
          f.time = after.time;
          f.realizations = 1;
          frames.push_back(std::move(f));
        });
        rec.attach(dep.sim);
        const auto r = deposition::pour_and_settle(dep.sim, dep.inserter);
        return std::pair{std::move(frames), r};
      },
      paper::ensemble_options(k, "piles poured"));
  std::vector<Frame> frames;
  paper::PourTotals totals;
  for (auto& [fs, r] : runs) {
    totals.add(r);
    for (std::size_t j = 0; j < fs.size(); ++j) {
      if (j < frames.size()) frames[j].merge(fs[j]);
      else frames.push_back(std::move(fs[j]));
    }
  }
  std::ofstream index(dir + "/frames.csv");
  index << "frame,time,realizations\n";
  analysis::TraceOptions dopt;
  dopt.min_magnitude = analysis::k_displacement_shown * d;
  char name[64];
  for (std::size_t j = 0; j < frames.size(); ++j) {
    const auto& f = frames[j];
    index << j << ',' << f.time << ',' << f.realizations << '\n';
    std::snprintf(name, sizeof name, "/frame_%03zu_", j);
    const std::string p = dir + name;
    io::write_streamlines_csv(p + "contact_lines.csv", paper::lines_of(f.contact));
    io::write_streamlines_csv(p + "displacement_lines.csv", displacement_lines(f.disp, 4, dopt));
    io::write_field_csv(p + "layering_field.csv", f.layering);
    io::write_field_csv(p + "displacement_field.csv", f.disp);
  }
  paper::Summary s;
  s.put("case", "evolution");
  s.put("realizations", k.realizations);
  s.put("particles_poured", particles);
  s.put("frames", frames.size());
  s.put("interval_s", interval);
  totals.put(s);
  s.put("wall_seconds_ensemble", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  s.write(dir + "/summary.csv");
  std::printf("evolution: %zu frames written to %s/\n", frames.size(), dir.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "The paper's figures at laptop scale: pour ensembles, analyse, write CSV (scripts/plot_paper.py draws them).\n"
      "Defaults: 2D piles of 1500 grains x 24 per case, 2D silos W_s = 10 d_p filled to 12 W_s (~1250 grains) x 16\n"
      "per case: fig2 + fig3 about 1.5 hours on 2 cores. Paper sizes: --particles 6000 --realizations 1000,\n"
      "--silo-width 20 --silo-realizations 600."};
  app.require_subcommand(1);
  Knobs k;
  PileKnobs pk;
  SiloKnobs sk;
  std::uint64_t evo_particles = 1500;
  std::size_t evo_realizations = 4;
  double interval = 0.25;

  auto* fig2 = app.add_subcommand("fig2", "contact lines of 2D piles (narrow source, rained, monodisperse), Fig. 2f");
  add_common(fig2, k);
  add_pile(fig2, pk, true);
  auto* fig3 = app.add_subcommand("fig3", "contact lines of 2D silos (rough, smooth frictional, frictionless)");
  add_common(fig3, k);
  add_silo(fig3, sk, true);
  auto* fig4 = app.add_subcommand("fig4", "base stress DEM vs RW per pile; silo F(depth) DEM vs RW, Janssen fit");
  add_common(fig4, k);
  add_pile(fig4, pk, true);
  add_silo(fig4, sk, false);
  auto* supp11 = app.add_subcommand("supp11", "contact, RW and force lines overlaid (narrow-source pile, rough silo)");
  add_common(supp11, k);
  add_pile(supp11, pk, false);
  add_silo(supp11, sk, false);
  auto* evo = app.add_subcommand("evolution", "Supp. Note 4: frames of contact lines and displacement fields");
  add_common(evo, k);
  evo->add_option("--particles", evo_particles, "grains per pile")
      ->check(program::integer(1))
      ->capture_default_str();
  evo->add_option("--realizations", evo_realizations, "piles averaged per frame")
      ->check(program::integer(1, 1000000000))
      ->capture_default_str();
  evo->add_option("--interval", interval, "seconds between frames (paper: 0.25)")
      ->check(program::positive())
      ->capture_default_str();

  return program::run(app, argc, argv, [&] {
#ifdef GRAINLINE_WITH_MPI
    // Under mpirun every subcommand but evolution spreads its realizations over the ranks;
    // rank 0 merges, prints and writes, the others only pour (their stdout is closed, so a
    // job's log is rank 0's; errors still reach stderr with their rank).
    deposition::mpi::Environment mpi(argc, argv);  // MPI lives as long as the run
    paper::ranks() = {mpi.rank(), mpi.size()};
    if (!mpi.root()) std::freopen("/dev/null", "w", stdout);
#endif
    grainline::require(!(*evo && paper::ranks().size > 1),
                       "paper evolution runs on one process (its frames are not spread over ranks); run it without "
                       "mpirun, or with -np 1");
    program::prepare_output_dir("--out", k.out);
    if (*fig2) run_piles(k, pk);
    if (*fig3) run_silos(k, sk);
    if (*fig4) {
      run_piles(k, pk);
      run_silos(k, sk);
    }
    if (*supp11) {
      run_piles(k, pk, true);
      run_silos(k, sk, true);
    }
    if (*evo) run_evolution(with(k, evo_realizations), evo_particles, interval);
    std::printf("CSV written under %s/\n", k.out.c_str());
    return 0;
  });
}
