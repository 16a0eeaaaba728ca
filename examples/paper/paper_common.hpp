#pragma once
// What every figure of examples/paper/paper.cpp shares: one "case" (a scene poured as an
// ensemble, analysed, written as CSV into its own folder), for piles and for silos, in 2D
// and 3D. A case whose folder already holds a summary of the same size is reused, so
// fig4 and supp11 draw the ensembles fig2 and fig3 poured (--force pours again). Below
// that, each finished realization is kept in <case>/realizations/<key>/ (one small file,
// deposition/realization_store.hpp): a killed run resumes, a larger --realizations pours
// only the new ones, and under mpirun the realizations are spread over the ranks.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "grainline/analysis/silo_ensemble.hpp"
#include "grainline/deposition/realization_store.hpp"
#include "grainline/grainline.hpp"
#include "run_checks.hpp"  // a pour that lost its grains fails the case
#ifdef GRAINLINE_WITH_MPI
#include "grainline/deposition/mpi_ensemble.hpp"
#endif

namespace paper {

using namespace grainline;

/// The knobs every subcommand has.
struct Knobs {
  std::uint64_t particles = 0;   // grains per realization (0: the subcommand's default)
  std::size_t realizations = 0;  // ensemble size (0: the subcommand's default)
  unsigned threads = 0;          // realizations at once (0: all cores)
  std::uint64_t seed = 1;
  std::string out = "out/paper";
  bool force = false;            // pour again even if the case's CSV exist
  std::vector<std::string> only; // run only these cases (empty: all of the subcommand's)
  /// Named by --case.
  bool named(const std::string& name) const { return std::find(only.begin(), only.end(), name) != only.end(); }
  /// Named, or no case named at all.
  bool wanted(const std::string& name) const { return only.empty() || named(name); }
};

/// One summary.csv: ordered (quantity, value) rows.
class Summary {
 public:
  template <class T>
  void put(const std::string& key, const T& value) {
    std::ostringstream s;
    s.precision(8);
    s << value;
    rows_.emplace_back(key, s.str());
  }
  void write(const std::string& path) const {
    std::ofstream os(path);
    os << "quantity,value\n";
    for (const auto& [k, v] : rows_) os << k << ',' << v << '\n';
    require(static_cast<bool>(os), "cannot write ", path);
  }
  static std::map<std::string, std::string> read(const std::string& path) {
    std::map<std::string, std::string> m;
    std::ifstream is(path);
    std::string line;
    std::getline(is, line);
    while (std::getline(is, line)) {
      const auto c = line.find(',');
      if (c != std::string::npos) m[line.substr(0, c)] = line.substr(c + 1);
    }
    return m;
  }

 private:
  std::vector<std::pair<std::string, std::string>> rows_;
};

/// True if `dir` holds the results of this ensemble (the same grains per realization,
/// ensemble size and seed), so it need not be poured again.
inline bool cached(const std::string& dir, std::uint64_t particles, std::size_t realizations, std::uint64_t seed) {
  const std::string p = dir + "/summary.csv";
  if (!std::filesystem::exists(p)) return false;
  auto m = Summary::read(p);
  // (Summaries written before the seed was recorded were all poured with seed 1.)
  const std::string s = m.count("seed") ? m["seed"] : "1";
  return m["particles_poured"] == std::to_string(particles) && m["realizations"] == std::to_string(realizations) &&
         s == std::to_string(seed);
}

/// A realization's pour, or the failure of the case if the domain lost its grains.
inline const deposition::PourResult& held(scene_run::Holds holds, const deposition::PourResult& r) {
  scene_run::check_kept(holds, r.poured, r.removed, r.resting);
  return r;
}

/// Totals of the pours of one ensemble.
struct PourTotals {
  double wall = 0, sim = 0;
  std::uint64_t removed = 0;
  std::size_t not_settled = 0, count = 0;
  void add(const deposition::PourResult& r) {
    wall += r.wall_seconds;
    sim += r.sim_time;
    removed += r.removed;
    not_settled += r.reason != deposition::StopReason::settled;
    ++count;
  }
  void merge(const PourTotals& o) {
    wall += o.wall;
    sim += o.sim;
    removed += o.removed;
    not_settled += o.not_settled;
    count += o.count;
  }
  template <class Ar>
  void archive(Ar& ar) {
    ar("wall_seconds", wall);
    ar("sim_seconds", sim);
    ar("removed", removed);
    ar("not_settled", not_settled);
    ar("count", count);
  }
  void put(Summary& s) const {
    const double n = count ? static_cast<double>(count) : 1.0;
    s.put("simulated_seconds_per_realization", sim / n);
    s.put("cpu_seconds_per_realization", wall / n);
    s.put("removed_per_realization", static_cast<double>(removed) / n);
    s.put("not_settled", not_settled);
  }
};

/// This process's place in an mpirun job (rank 0 of 1 without MPI): only rank 0 prints
/// and writes; the others pour their share and hand it to rank 0.
struct Ranks {
  int rank = 0, size = 1;
  bool root() const { return rank == 0; }
};
inline Ranks& ranks() {
  static Ranks r;
  return r;
}

/// One realization's result, or the merge of many in realization order: the ensemble's
/// analysis and the totals of its pours.
template <class E>
struct Realized {
  E ensemble;
  PourTotals totals;
  void merge(const Realized& o) {
    ensemble.merge(o.ensemble);
    totals.merge(o.totals);
  }
  template <class Ar>
  void archive(Ar& ar) {
    ar.nested("ensemble", ensemble);
    ar.nested("pours", totals);
  }
};

/// Plain names of the protocols, for the store's folder names.
inline const char* protocol_name(deposition::PileSource s) {
  switch (s) {
    case deposition::PileSource::narrow_a: return "narrow_a";
    case deposition::PileSource::narrow_b: return "narrow_b";
    case deposition::PileSource::rained: return "rained";
  }
  return "unknown";
}
inline const char* protocol_name(deposition::SiloWalls w) {
  switch (w) {
    case deposition::SiloWalls::rough: return "rough";
    case deposition::SiloWalls::smooth_frictional: return "smooth_frictional";
    case deposition::SiloWalls::smooth_frictionless: return "smooth_frictionless";
  }
  return "unknown";
}

/// Realizations 0 .. count-1 of one case, merged in realization order: those in the
/// case's store (dir/realizations/<key>/) are read, the others poured by f(k, seed_k) and
/// stored as each finishes (--force pours them all again); over the ranks under mpirun.
/// The merged result on rank 0, nullopt on the other ranks.
template <class E, class F>
std::optional<Realized<E>> run_case_ensemble(const std::string& dir, const deposition::EnsembleKey& key,
                                             std::size_t count, F&& f, const E& empty,
                                             const deposition::EnsembleOptions& eo, bool force) {
  const deposition::RealizationStore store(dir + "/realizations", key,
                                           force ? deposition::RealizationStore::Mode::overwrite
                                                 : deposition::RealizationStore::Mode::reuse);
  const Realized<E> none{empty, PourTotals{}};
  deposition::ShareCounts c;
  std::optional<Realized<E>> all;
  std::uint64_t poured = 0, reused = 0;
#ifdef GRAINLINE_WITH_MPI
  all = deposition::mpi::run_ensemble(count, f, none, eo, &store, MPI_COMM_WORLD, &c);
  poured = deposition::mpi::sum_over_ranks(c.poured);
  reused = deposition::mpi::sum_over_ranks(c.reused);
#else
  all = deposition::run_stored_ensemble(count, f, none, &store, eo, &c);
  poured = c.poured;
  reused = c.reused;
#endif
  if (ranks().root())  // (the other ranks' stdout is closed by main; this is rank 0's line)
    std::printf("%s: %llu realizations poured, %llu read from %s (%d rank%s)\n", key.scene.c_str(),
                static_cast<unsigned long long>(poured), static_cast<unsigned long long>(reused),
                store.folder().c_str(), ranks().size, ranks().size == 1 ? "" : "s");
  return all;
}

inline deposition::EnsembleOptions ensemble_options(const Knobs& k, const char* what) {
  deposition::EnsembleOptions eo;
  eo.seed = k.seed;
  eo.threads = k.threads;
  if (ranks().root())  // each rank counts its own share; one progress line is enough
    eo.progress = [what](std::size_t d, std::size_t n, double s) { deposition::print_progress(what, d, n, s); };
  return eo;
}

/// Streamlines of an ensemble-mean vector field, one seed per column along the top.
template <class FieldT>
analysis::StreamlineSet<2> lines_of(const FieldT& field, int stride = 1, analysis::TraceOptions opt = {}) {
  const analysis::GridSampler<2> sampler(field, 1);
  const auto seeds = analysis::seeds_along_top(sampler, stride);
  return analysis::trace_streamlines<2>(sampler, std::span<const Vec2>(seeds), opt);
}

/// Contact, force and RW lines and the fields behind them, into dir.
template <class Ens>
void write_lines(const std::string& dir, const Ens& e, std::array<const char*, 2> axes) {
  io::write_streamlines_csv(dir + "/contact_lines.csv", lines_of(e.contact_field()), axes);
  io::write_streamlines_csv(dir + "/force_lines.csv", lines_of(e.force_field()), axes);
  io::write_streamlines_csv(dir + "/rw_lines.csv", lines_of(e.rw_field()), axes);
  io::write_field_csv(dir + "/contact_field.csv", e.contact_field());
  io::write_field_csv(dir + "/layering_field.csv", e.layering_field());
}

/// The first realization's particles with R (particles.csv), when this run poured it; a
/// realization 0 read from the store left its particles.csv from the run that poured it.
template <int D>
void write_first(const std::string& dir, const analysis::ContactNetwork<D>& first, bool poured) {
  if (poured) {
    const auto R0 = analysis::contact_vectors(first);
    io::write_particles_csv(dir + "/particles.csv", first, &R0);
  } else if (!std::filesystem::exists(dir + "/particles.csv")) {
    std::fprintf(stderr, "note: realization 0 was read from the store; %s/particles.csv is not written\n",
                 dir.c_str());
  }
}

/// Total-variation distance between two profiles normalised by T_W: half the integral of
/// |a - b| over the base (2D: dx; 3D: 2 pi r dr). 0 = identical, 1 = disjoint. Points where
/// either is undefined are skipped.
inline double profile_distance(const std::vector<double>& coord, const std::vector<double>& a,
                               const std::vector<double>& b, int dim) {
  double s = 0;
  for (std::size_t k = 0; k < coord.size(); ++k) {
    if (!std::isfinite(a[k]) || !std::isfinite(b[k])) continue;
    const double lo = k > 0 ? 0.5 * (coord[k] + coord[k - 1]) : coord[k] - 0.5 * (coord[1] - coord[0]);
    const double hi = k + 1 < coord.size() ? 0.5 * (coord[k] + coord[k + 1]) : coord[k] + 0.5 * (coord[k] - coord[k - 1]);
    const double w = dim == 2 ? hi - lo : k_pi * (hi * hi - std::max(0.0, lo) * std::max(0.0, lo));
    s += std::abs(a[k] - b[k]) * w;
  }
  return 0.5 * s;
}

/// Integral of a profile over the base (2D: dx; 3D: 2 pi r dr): 1 if all the weight is on
/// the base and the profile is normalised by T_W.
inline double profile_integral(const std::vector<double>& coord, const std::vector<double>& a, int dim) {
  const std::vector<double> zero(a.size(), 0.0);
  std::vector<double> fin(a);
  for (auto& x : fin)
    if (!std::isfinite(x)) x = 0;
  return 2 * profile_distance(coord, fin, zero, dim);
}

/// A dip measured between fixed windows rather than at the profile's maximum: 1 - (mean
/// over |x| <= centre) / (mean over shoulder_lo <= |x| <= shoulder_hi). The maximum of a
/// noisy profile is biased upwards and its jackknife error hardly falls with the ensemble
/// size; this ratio of two window means is smooth in the data, so its jackknife error
/// falls like 1/sqrt(n). Negative: more stress under the apex than on the shoulders.
struct WindowDip {
  double dip = analysis::k_no_sample, standard_error = analysis::k_no_sample;
};

inline WindowDip window_dip(const analysis::EnsembleProfile& e, double centre, double shoulder_lo,
                            double shoulder_hi) {
  const auto& x = e.coord();
  auto ratio_parts = [&](const std::vector<double>& v) {
    double c = 0, s = 0;
    int nc = 0, ns = 0;
    for (std::size_t k = 0; k < x.size(); ++k) {
      if (!std::isfinite(v[k])) continue;
      const double a = std::abs(x[k]);
      if (a <= centre) c += v[k], ++nc;
      if (a >= shoulder_lo && a <= shoulder_hi) s += v[k], ++ns;
    }
    return std::pair{nc ? c / nc : analysis::k_no_sample, ns ? s / ns : analysis::k_no_sample};
  };
  WindowDip w;
  const auto& kept = e.kept();
  const std::size_t n = kept.size();
  if (n < 2) return w;
  std::vector<double> cs(n), ss(n);
  double ct = 0, st = 0;
  for (std::size_t r = 0; r < n; ++r) {
    std::tie(cs[r], ss[r]) = ratio_parts(kept[r]);
    ct += cs[r];
    st += ss[r];
  }
  w.dip = 1 - ct / st;
  std::vector<double> loo(n);
  double mean = 0;
  for (std::size_t r = 0; r < n; ++r) {
    loo[r] = 1 - (ct - cs[r]) / (st - ss[r]);
    mean += loo[r] / static_cast<double>(n);
  }
  double q = 0;
  for (double v : loo) q += (v - mean) * (v - mean);
  w.standard_error = std::sqrt(q * static_cast<double>(n - 1) / static_cast<double>(n));
  return w;
}

/// Windows of window_dip for a pile of radius R_P: centre |x| <= 0.05 R_P (at least 2 d_p),
/// shoulders 0.15 - 0.45 R_P (where the paper's Fig. 4 profiles peak).
inline WindowDip pile_window_dip(const analysis::EnsembleProfile& e, double radius, double d_p) {
  return window_dip(e, std::max(0.05 * radius, 2 * d_p), 0.15 * radius, 0.45 * radius);
}

/// The central dip measured on the first n realizations, for growing n: how its
/// jackknife error falls with the ensemble size (rows n, dip_dem, se_dem, dip_rw, se_rw).
inline void write_dip_scaling(const std::string& path, const analysis::EnsembleProfile& dem,
                              const analysis::EnsembleProfile& rw, double radius, double d_p) {
  std::ofstream os(path);
  os << "n,dip_dem,dip_dem_stderr,dip_rw,dip_rw_stderr,wdip_dem,wdip_dem_stderr,wdip_rw,wdip_rw_stderr\n";
  const std::size_t N = dem.realizations();
  std::vector<std::size_t> ns;
  for (std::size_t n = 2; n < N; n *= 2) ns.push_back(n);
  if (N >= 2) ns.push_back(N);
  for (std::size_t n : ns) {
    analysis::EnsembleProfile a(dem.coord()), b(rw.coord());
    for (std::size_t k = 0; k < n; ++k) {
      a.add(dem.kept()[k]);
      b.add(rw.kept()[k]);
    }
    const auto da = analysis::central_dip(a), db = analysis::central_dip(b);
    const auto wa = pile_window_dip(a, radius, d_p), wb = pile_window_dip(b, radius, d_p);
    os << n << ',' << da.dip << ',' << da.standard_error << ',' << db.dip << ',' << db.standard_error << ','
       << wa.dip << ',' << wa.standard_error << ',' << wb.dip << ',' << wb.standard_error << '\n';
  }
}

/// Every realization's profile (rows: realization, method, then one value per point), so a
/// later analysis can resample the ensemble.
inline void write_profile_realizations(const std::string& path, const analysis::EnsembleProfile& dem,
                                       const analysis::EnsembleProfile& rw, double unit, double d_p) {
  std::ofstream os(path);
  os << "realization,method";
  for (double x : dem.coord()) os << ',' << x / d_p;
  os << '\n';
  for (auto [name, e] : {std::pair{"dem", &dem}, std::pair{"rw", &rw}})
    for (std::size_t r = 0; r < e->kept().size(); ++r) {
      os << r << ',' << name;
      for (double v : e->kept()[r]) os << ',' << v * unit;
      os << '\n';
    }
}

// ------------------------------------------------------------------------------ piles

struct PileCase {
  std::string name;  // the case (--case), and its folder under --out
  deposition::PileConfig scene;
  int dim = 2;
  /// The folder: the name, with the source height when it is not the protocol's (so
  /// ensembles poured from other heights sit side by side).
  std::string folder() const {
    if (scene.source_bottom == 0) return name;
    std::ostringstream s;
    s << name << "_bottom" << scene.source_bottom;
    return s.str();
  }
};

/// Pours the ensemble of one pile case and writes into out/<name>/: contact, force and RW
/// lines and fields, the layering field, the first pile's particles with R, the base
/// stress DEM and RW (mean, standard error), the orientation density of R in the core,
/// the dip against ensemble size, and summary.csv (shape, dips, distances, timings).
template <int D>
void run_pile_case(const PileCase& pc, const Knobs& k) {
  const std::string dir = k.out + "/" + pc.folder();
  if (!k.wanted(pc.name)) return;
  if (!k.force && cached(dir, pc.scene.particles, k.realizations, k.seed)) {
    std::printf("%s: reusing %s (same size and seed; --force pours again)\n", pc.name.c_str(), dir.c_str());
    return;
  }
  std::filesystem::create_directories(dir);
  const double d = pc.scene.d;
  const double R = deposition::expected_heap_radius(D, pc.scene.source, pc.scene.particles);
  analysis::PileEnsembleConfig<D> ec;
  ec.d_p = d;
  ec.cell = d;
  ec.half_width = (1.25 * R + 10) * d;
  ec.height = (D == 2 ? 0.6 : 0.8) * R * d + 10 * d;
  ec.base_top = 0.5 * d;
  std::printf("%s: %s, %llu grains, %zu realizations, seed %llu", pc.name.c_str(), to_string(pc.scene.source),
              static_cast<unsigned long long>(pc.scene.particles), k.realizations,
              static_cast<unsigned long long>(k.seed));
  if (pc.scene.source_bottom > 0) std::printf(", source's lower edge %g d_p above the base", pc.scene.source_bottom);
  std::printf("\n");
  std::mutex m;
  analysis::ContactNetwork<D> first;
  bool have_first = false;
  const auto t0 = std::chrono::steady_clock::now();
  // The key names all that makes realization k: the case (scene, its folder), the source,
  // the grains and the seed family; not the ensemble size, so a larger one extends it.
  const deposition::EnsembleKey key{pc.folder(), protocol_name(pc.scene.source), pc.scene.particles, k.seed};
  auto merged = run_case_ensemble(
      dir, key, k.realizations,
      [&](std::size_t r, std::uint64_t s) {
        deposition::PileConfig c = pc.scene;
        c.seed = s;
        Realized<analysis::PileEnsemble<D>> one{analysis::PileEnsemble<D>(ec), PourTotals{}};
        auto run = [&](auto& dep) {
          one.totals.add(held(scene_run::Holds::pile, deposition::pour_and_settle(dep.sim, dep.inserter)));
          const auto net = dep.sim.network();
          one.ensemble.add(net);
          if (r == 0) {
            std::lock_guard<std::mutex> lock(m);
            first = net;
            have_first = true;
          }
        };
        if constexpr (D == 2) {
          auto dep = deposition::make_pile_2d(c);
          run(dep);
        } else {
          auto dep = deposition::make_pile_3d(c);
          run(dep);
        }
        return one;
      },
      analysis::PileEnsemble<D>(ec), ensemble_options(k, "piles poured"), k.force);
  if (!merged) return;  // not rank 0: its share is with rank 0
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto& e = merged->ensemble;
  // The merged ensemble in the store's format (O(cells)): small enough to keep with the
  // results, and read back by deposition::load_result without pouring.
  deposition::save_result(dir + "/ensemble.grle", key, 0, k.realizations, e);
  const auto& totals = merged->totals;
  if (totals.not_settled)
    std::fprintf(stderr, "warning: %zu piles stopped on the time limit, not at rest\n", totals.not_settled);

  write_lines(dir, e, D == 2 ? std::array<const char*, 2>{"x", "y"} : std::array<const char*, 2>{"r", "z"});
  write_first(dir, first, have_first);
  const auto& a = e.base_stress_dem();
  const auto& b = e.base_stress_rw();
  const auto am = a.mean(), ae = a.standard_error(), bm = b.mean(), be = b.standard_error();
  const double unit = D == 2 ? d : d * d;  // sigma / T_W in units of 1/d_p (2D), 1/d_p^2 (3D)
  {
    std::ofstream os(dir + "/base_stress.csv");
    os << "x_over_dp,dem_sigma_over_tw,dem_stderr,rw_sigma_over_tw,rw_stderr\n";
    for (std::size_t j = 0; j < a.coord().size(); ++j)
      os << a.coord()[j] / d << ',' << am[j] * unit << ',' << ae[j] * unit << ',' << bm[j] * unit << ','
         << be[j] * unit << '\n';
  }
  {
    std::ofstream os(dir + "/orientation.csv");
    os << "angle_deg,density\n";
    const auto od = e.orientation_density();
    for (std::size_t j = 0; j < od.size(); ++j) os << -90 + (j + 0.5) * 180.0 / od.size() << ',' << od[j] << '\n';
  }
  {
    std::ofstream os(dir + "/height_profile.csv");
    os << "r_over_dp,height_over_dp\n";
    const auto hp = e.mean_height();
    for (std::size_t j = 0; j < hp.height.size(); ++j) os << hp.distance[j] / d << ',' << hp.height[j] / d << '\n';
  }
  const auto shape = e.mean_shape();
  write_dip_scaling(dir + "/dip_scaling.csv", a, b, shape.radius, d);
  write_profile_realizations(dir + "/base_stress_realizations.csv", a, b, unit, d);

  Summary s;
  const auto dd = analysis::central_dip(a), dr = analysis::central_dip(b);
  s.put("case", pc.name);
  s.put("dim", D);
  s.put("source", to_string(pc.scene.source));
  s.put("monodisperse", pc.scene.sizes.min_diameter() == pc.scene.sizes.max_diameter() ? 1 : 0);
  s.put("realizations", e.realizations());
  s.put("particles_poured", pc.scene.particles);
  s.put("seed", k.seed);
  s.put("source_bottom_dp", pc.scene.source_bottom);  // 0: the protocol's
  s.put("H_P_over_dp", shape.height / d);
  s.put("R_P_over_dp", shape.radius / d);
  s.put("angle_of_repose_deg", shape.angle_deg);
  s.put("core_packing", shape.core_packing);
  s.put("coordination", shape.coordination);
  s.put("dip_dem", dd.dip);
  s.put("dip_dem_stderr", dd.standard_error);
  s.put("dip_dem_peak_x_over_dp", dd.peak_coord / d);
  s.put("dip_rw", dr.dip);
  s.put("dip_rw_stderr", dr.standard_error);
  s.put("dip_rw_peak_x_over_dp", dr.peak_coord / d);
  // Ensemble size at which the dip would reach 2 standard errors, if the dip stays and the
  // error falls as 1/sqrt(n).
  auto needed = [&](const analysis::CentralDip& x) {
    return x.dip > 0 ? static_cast<double>(e.realizations()) * std::pow(2 * x.standard_error / x.dip, 2) : analysis::k_no_sample;
  };
  s.put("realizations_for_2sigma_dem", needed(dd));
  s.put("realizations_for_2sigma_rw", needed(dr));
  const auto wd = pile_window_dip(a, shape.radius, d), wr = pile_window_dip(b, shape.radius, d);
  s.put("window_dip_dem", wd.dip);
  s.put("window_dip_dem_stderr", wd.standard_error);
  s.put("window_dip_rw", wr.dip);
  s.put("window_dip_rw_stderr", wr.standard_error);
  auto wneeded = [&](const WindowDip& x) {
    return x.dip > 0 ? static_cast<double>(e.realizations()) * std::pow(2 * x.standard_error / x.dip, 2)
                     : analysis::k_no_sample;
  };
  s.put("window_realizations_for_2sigma_dem", wneeded(wd));
  s.put("window_realizations_for_2sigma_rw", wneeded(wr));
  s.put("rw_dem_profile_distance", profile_distance(a.coord(), am, bm, D));
  s.put("dem_profile_integral", profile_integral(a.coord(), am, D));
  s.put("rw_profile_integral", profile_integral(b.coord(), bm, D));
  s.put("stranded_weight_fraction", e.stranded_fraction());
  totals.put(s);
  s.put("wall_seconds_ensemble", elapsed);
  s.write(dir + "/summary.csv");
  std::printf("%s: H_P %.1f R_P %.1f d_p, angle %.1f deg; dip DEM %.3f +- %.3f, RW %.3f +- %.3f; %.0f s\n",
              pc.name.c_str(), shape.height / d, shape.radius / d, shape.angle_deg, dd.dip, dd.standard_error, dr.dip,
              dr.standard_error, elapsed);
}

// ------------------------------------------------------------------------------ silos

struct SiloCase {
  std::string name;
  deposition::SiloConfig scene;  // particles = 0: from the fill height
  int dim = 2;
};

/// Pours the ensemble of one silo case and writes into out/<name>/: contact, force and RW
/// lines and fields, layering, the first silo's particles, the depth profiles of the mean
/// contact force and of the wall load (DEM and RW), and summary.csv with the Janssen fits.
template <int D>
void run_silo_case(const SiloCase& sc, const Knobs& k) {
  const std::string dir = k.out + "/" + sc.name;
  if (!k.wanted(sc.name)) return;
  deposition::SiloConfig scene = sc.scene;
  const double d = scene.d;
  if (scene.fill_height <= 0) scene.fill_height = 12 * scene.width;
  if (scene.particles == 0)
    scene.particles = deposition::silo_particles_for_height(D, scene.width, scene.depth, scene.fill_height, scene.sizes, d);
  else
    scene.fill_height = deposition::silo_height_for_particles(D, scene.width, scene.depth, scene.particles, scene.sizes, d);
  if (!k.force && cached(dir, scene.particles, k.realizations, k.seed)) {
    std::printf("%s: reusing %s (same size and seed; --force pours again)\n", sc.name.c_str(), dir.c_str());
    return;
  }
  std::filesystem::create_directories(dir);
  analysis::SiloEnsembleConfig ec;
  ec.d_p = d;
  ec.cell = d;
  ec.half_width = (0.5 * scene.width + 1.5) * d;
  ec.height = (scene.fill_height * 1.2 + 10) * d;
  ec.base_top = 0.5 * d;
  std::printf("%s: %dD silo W_s = %.0f d_p, %s, %llu grains (fill ~%.0f d_p), %zu realizations\n", sc.name.c_str(), D,
              scene.width, to_string(scene.walls), static_cast<unsigned long long>(scene.particles), scene.fill_height,
              k.realizations);
  std::mutex m;
  analysis::ContactNetwork<D> first;
  bool have_first = false;
  const auto t0 = std::chrono::steady_clock::now();
  const deposition::EnsembleKey key{sc.name, protocol_name(scene.walls), scene.particles, k.seed};
  auto merged = run_case_ensemble(
      dir, key, k.realizations,
      [&](std::size_t r, std::uint64_t s) {
        deposition::SiloConfig c = scene;
        c.seed = s;
        Realized<analysis::SiloEnsemble<D>> one{analysis::SiloEnsemble<D>(ec), PourTotals{}};
        auto run = [&](auto dep) {
          one.totals.add(held(scene_run::Holds::silo, deposition::pour_and_settle(dep.sim, dep.inserter)));
          const auto net = dep.sim.network();
          one.ensemble.add(net);
          if (r == 0) {
            std::lock_guard<std::mutex> lock(m);
            first = net;
            have_first = true;
          }
        };
        if constexpr (D == 2) run(deposition::make_silo_2d(c));
        else run(deposition::make_silo_3d(c));
        return one;
      },
      analysis::SiloEnsemble<D>(ec), ensemble_options(k, "silos filled"), k.force);
  if (!merged) return;  // not rank 0
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto& e = merged->ensemble;
  deposition::save_result(dir + "/ensemble.grle", key, 0, k.realizations, e);
  const auto& totals = merged->totals;
  write_lines(dir, e, D == 2 ? std::array<const char*, 2>{"x", "y"} : std::array<const char*, 2>{"x", "z"});
  write_first(dir, first, have_first);
  {
    std::ofstream os(dir + "/depth_profiles.csv");
    os << "depth_over_dp,fn_dem,fn_dem_stderr,fn_rw,fn_rw_stderr,wall_dem,wall_dem_stderr,wall_rw,wall_rw_stderr\n";
    const analysis::EnsembleProfile* ps[] = {&e.mean_force_dem(), &e.mean_force_rw(), &e.wall_load_dem(),
                                             &e.wall_load_rw()};
    std::vector<std::vector<double>> mean, se;
    for (auto* p : ps) {
      mean.push_back(p->mean());
      se.push_back(p->standard_error());
    }
    for (std::size_t j = 0; j < e.mean_force_dem().coord().size(); ++j) {
      os << e.mean_force_dem().coord()[j] / d;
      for (std::size_t q = 0; q < 4; ++q) os << ',' << mean[q][j] << ',' << se[q][j];
      os << '\n';
    }
  }
  Summary s;
  s.put("case", sc.name);
  s.put("dim", D);
  s.put("walls", to_string(scene.walls));
  s.put("width_over_dp", scene.width);
  s.put("realizations", e.realizations());
  s.put("particles_poured", scene.particles);
  s.put("seed", k.seed);
  s.put("fill_height_over_dp", e.mean_fill_height() / d);
  s.put("fill_height_sd_over_dp", e.fill_height_sd() / d);
  for (auto [key, prof] : {std::pair{"dem", &e.mean_force_dem()}, std::pair{"rw", &e.mean_force_rw()}}) {
    const auto sum = e.summary(*prof);
    const auto& j = sum.janssen;
    const std::string p = std::string("janssen_") + key + "_";
    s.put(p + "lambda_over_dp", j.lambda / d);
    s.put(p + "lambda_err_over_dp", j.lambda_error / d);
    s.put(p + "sigma_inf", j.sigma_inf);
    s.put(p + "sigma_inf_err", j.sigma_inf_error);
    s.put(p + "initial_slope_per_dp", j.initial_slope * d);
    s.put(p + "max_depth_over_dp", j.max_depth / d);
    s.put(p + "lambda_over_fill", j.lambda / e.mean_fill_height());
    s.put(p + "saturation", j.saturation == analysis::JanssenSaturation::saturated ? "saturated"
                            : j.saturation == analysis::JanssenSaturation::partial ? "partial"
                                                                                   : "not_saturating");
  }
  {
    const auto fa = e.mean_force_dem().mean(), fb = e.mean_force_rw().mean();
    // Relative L1 distance of the two mean-force profiles (they are not densities).
    double num = 0, den = 0;
    for (std::size_t j = 0; j < fa.size(); ++j)
      if (std::isfinite(fa[j]) && std::isfinite(fb[j]) && e.mean_force_dem().count()[j] == e.realizations()) {
        num += std::abs(fa[j] - fb[j]);
        den += std::abs(fa[j]);
      }
    s.put("rw_dem_profile_distance", den > 0 ? num / den : analysis::k_no_sample);
  }
  s.put("stranded_weight_fraction", e.stranded_fraction());
  totals.put(s);
  s.put("wall_seconds_ensemble", elapsed);
  s.write(dir + "/summary.csv");
  const auto jd = e.summary(e.mean_force_dem()).janssen, jr = e.summary(e.mean_force_rw()).janssen;
  std::printf("%s: fill %.1f d_p; Janssen lambda DEM %.1f +- %.1f d_p, RW %.1f +- %.1f d_p; %.0f s\n", sc.name.c_str(),
              e.mean_fill_height() / d, jd.lambda / d, jd.lambda_error / d, jr.lambda / d, jr.lambda_error / d, elapsed);
}

}  // namespace paper
