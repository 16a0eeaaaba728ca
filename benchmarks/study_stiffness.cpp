// Study 3 of docs/speed-accuracy.md: stiffness. The paper's sets (SPEC §3) - linear
// k_n = 1e4, 1e5, 1e6 and Hertz (k_n = 1e6 N/m^1.5) - each at dt = t_c/50 of its own
// t_c: the cost of pouring 2D narrow-source (b) piles, and how far the contact-line field
// (mean R vector in 2 d_p cells) and the base-stress profile move from the stiffest linear
// set's ensemble; the noise floor says how far two ensembles of the same set lie apart by
// chance. Then contact::choose_stiffness picks the softest set for a few tolerances.
//   study_stiffness [--quick|--full] [--out DIR] [--seeds S] [--particles N]
// Writes DIR/stiffness.csv and DIR/stiffness_choice_unpaired.csv (this unpaired study is the
// issue-7 record). The chooser's table in docs/speed-accuracy.md comes from the paired study instead:
//   study_stiffness --paired FILE [--out DIR]
// reads FILE (paired/stiffness_deviation.csv, written by scripts/paired_stats.py: per linear
// set the largest (|paired delta| + 2 SE) / tolerance against k_n = 1e6) and writes
// DIR/stiffness_choice.csv: what contact::choose_stiffness picks at tolerances 0.5 ... 50 in
// those units (1 = every observable bounded within the protocol's tolerance).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "grainline/contact/choose_stiffness.hpp"
#include "support/study_piles.hpp"

using namespace grainline;

namespace {

struct SetResult {
  std::string name, law;
  contact::ContactParams params;
  double tc = 0, dt = 0;
  std::vector<bench::PileRun> piles;
};

// tc: the collision time dt = tc/50 is taken from; 0 = SPEC's t_coll (the linear formula,
// which is what deposition::paper_dt uses for every law).
template <class Law>
SetResult run_set(const std::string& name, const contact::ContactParams& p, int particles, int seeds, double time_limit,
                  double tc = 0) {
  SetResult r;
  r.name = name;
  r.law = Law::name();
  r.params = p;
  const double m = sphere_mass(0.5 * k_paper_diameter, k_paper_density);
  const double tc_spec = contact::hooke_collision_time(p.kn, p.gamma_n, 0.5 * m);
  r.tc = tc > 0 ? tc : tc_spec;
  r.dt = r.tc / 50;
  for (int s = 1; s <= seeds; ++s) {
    deposition::PileConfig c;
    c.steps_per_collision = 50 * tc_spec / r.tc;  // so that paper_dt gives r.tc / 50
    c.particles = static_cast<std::uint64_t>(particles);
    c.contact = p;
    c.seed = static_cast<std::uint64_t>(s);
    r.piles.push_back(bench::pour_pile<Law>(c, time_limit));
    const auto& pr = r.piles.back();
    std::printf("  %-14s seed %d: %s, %.2f s wall, %llu steps, phi_r %.2f deg\n", name.c_str(), s,
                pr.ok ? (pr.settled ? "settled" : "time limit") : pr.error.c_str(), pr.wall_s,
                static_cast<unsigned long long>(pr.steps), pr.shape.angle_deg);
    std::fflush(stdout);
  }
  return r;
}

/// What contact::choose_stiffness picks from the sets' deviations at each tolerance:
/// printed, and in stiffness_choice_unpaired.csv.
template <class Args>
void write_choice(const Args& a, const std::vector<contact::StiffnessOption>& options) {
  // stiffness_choice.csv is the paired table (--paired); this unpaired one is the issue-7 record.
  auto choice = bench::open_csv(a, "stiffness_choice_unpaired.csv",
                                "contact::choose_stiffness on the excess deviations of stiffness.csv (max of field and profile)");
  choice << "tolerance,chosen,chosen_dt_s\n";
  for (double tol : {0.02, 0.05, 0.1, 0.2, 0.3, 0.5}) {
    try {
      const auto& c = contact::choose_stiffness(options, tol);
      choice << tol << ',' << c.name << ',' << c.collision_time / 50 << '\n';
      std::printf("tolerance %.2f -> %s\n", tol, c.name.c_str());
    } catch (const grainline::Error& e) {
      choice << tol << ",none,\n";
      std::printf("tolerance %.2f -> %s\n", tol, e.what());
    }
  }
}

/// The paired chooser table: the candidates of `path` (paired/stiffness_deviation.csv:
/// set,setting,kn,gamma_n,reference,n,failed,candidate,deviation,...; '#' lines are comments)
/// as linear sets of d_p glass grains, and what choose_stiffness picks at each tolerance.
int paired_choice(const std::string& path, const std::string& out) {
  std::ifstream in(path);
  require(in.good(), "study_stiffness --paired: cannot read ", path, " (run scripts/paired_stats.py first)");
  std::vector<contact::StiffnessOption> options;
  std::string line, header;
  int pairs = 1 << 30;  // the fewest pairs behind a candidate's deviation
  const double m = sphere_mass(0.5 * k_paper_diameter, k_paper_density);
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (header.empty()) {
      header = line;
      require(line.rfind("set,setting,kn,gamma_n,reference,n,failed,candidate,deviation", 0) == 0, path,
              ": unexpected header '", line, "'");
      continue;
    }
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) f.push_back(c);
    require(f.size() >= 9, path, ": short row '", line, "'");
    if (f[7] != "1") {
      std::printf("%s: no candidate (n %s, failed %s)\n", f[0].c_str(), f[5].c_str(), f[6].c_str());
      continue;
    }
    const auto p = contact::ContactParams::from_kn(std::stod(f[2]), std::stod(f[3]));
    options.push_back(contact::hooke_option(f[0], p, m, std::stod(f[8])));
    pairs = std::min(pairs, std::stoi(f[5]));
    std::printf("%-10s t_c %.4g s, deviation %.4g (worst: %s)\n", f[0].c_str(), options.back().collision_time,
                options.back().deviation, f.size() > 9 ? f[9].c_str() : "");
  }
  require(!options.empty(), path, ": no candidate set");
  const std::string opath = out + "/stiffness_choice.csv";
  std::ofstream choice(opath);
  require(choice.good(), "cannot write ", opath);
  choice.precision(8);
  choice << "# grainline contact::choose_stiffness on " << std::filesystem::path(path).filename().string()
         << " (deviation = largest (|paired delta| + 2 SE) / tolerance against k_n = 1e6, >= " << pairs
         << " pairs of 600-grain 2D piles; tolerance in the same units)\n";
  choice << "tolerance,chosen,deviation,chosen_dt_s\n";
  for (double tol : {0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0}) {
    try {
      const auto& c = contact::choose_stiffness(options, tol);
      choice << tol << ',' << c.name << ',' << c.deviation << ',' << c.collision_time / 50 << '\n';
      std::printf("tolerance %5g -> %s\n", tol, c.name.c_str());
    } catch (const grainline::Error& e) {
      choice << tol << ",none,,\n";
      std::printf("tolerance %5g -> %s\n", tol, e.what());
    }
  }
  std::printf("wrote %s\n", opath.c_str());
  return 0;
}

}  // namespace

static int main_body(int argc, char** argv) {
  if (argc >= 3 && std::string(argv[1]) == "--paired") {
    std::string out = "docs/speed-accuracy";
    for (int i = 3; i < argc; ++i) {
      const std::string k = argv[i];
      if (k == "--out" && i + 1 < argc) out = argv[++i];
      else program::usage_fail("--paired FILE takes only --out DIR, got ", k);
    }
    return paired_choice(argv[2], out);
  }
  const auto a = bench::parse_study_args(argc, argv);
  const int particles = a.particles ? a.particles : (a.full ? 1500 : 300);
  const int seeds = a.seeds ? a.seeds : (a.full ? 8 : 3);
  const double time_limit = a.full ? 30.0 : 8.0;
  try {
    using P = contact::ContactParams;
    std::vector<SetResult> sets;
    sets.push_back(run_set<contact::HookeHistory>("hooke 1e4", P::paper_soft(), particles, seeds, time_limit));
    sets.push_back(run_set<contact::HookeHistory>("hooke 1e5", P::paper_default(), particles, seeds, time_limit));
    sets.push_back(run_set<contact::HookeHistory>("hooke 1e6", P::paper_stiff(), particles, seeds, time_limit));
    // Hertz at the paper's k_n = 1e6 (LAMMPS units, N/m^2) and SPEC's dt; and a stiffer
    // Hertz set (1e8, damping scaled like sqrt(k_n)) at dt = its own collision time / 50
    // (two d_p grains at 3 m/s, about the speed of a grain landing from the source).
    sets.push_back(run_set<contact::HertzHistory>("hertz 1e6", P::paper_stiff(), particles, seeds, time_limit));
    const double m = sphere_mass(0.5 * k_paper_diameter, k_paper_density);
    const double tc_hertz8 = contact::hertz_collision_time(1e8, 0.25 * k_paper_diameter, 0.5 * m, 3.0);
    sets.push_back(run_set<contact::HertzHistory>("hertz 1e8", P::from_kn(1e8, 86980), particles, seeds, time_limit,
                                                  tc_hertz8));
    const SetResult& ref = sets[2];
    const auto coords = bench::base_coords(ref.piles.front().net);
    const double half_width = 0.5 * static_cast<double>(coords.size()), height = 40;  // d_p
    auto observables = [&](const SetResult& s, std::vector<std::vector<double>>& prof,
                           std::vector<std::vector<double>>& field) {
      for (const auto& p : s.piles)
        if (p.ok) {
          prof.push_back(bench::base_stress(p.net, coords));
          field.push_back(bench::contact_line_field(p.net, half_width, height));
        }
    };
    std::vector<std::vector<double>> ref_prof, ref_field;
    observables(ref, ref_prof, ref_field);
    const auto ref_prof_mean = bench::mean_profile(ref_prof), ref_field_mean = bench::mean_profile(ref_field);
    const double prof_floor = bench::noise_floor(ref_prof, ref_prof_mean),
                 field_floor = bench::noise_floor(ref_field, ref_field_mean);

    auto csv = bench::open_csv(a, "stiffness.csv",
                               "study_stiffness: " + std::to_string(seeds) + " narrow-source (b) piles of " +
                                   std::to_string(particles) + " grains per set, dt = t_c/50, reference hooke 1e6");
    csv << "set,law,kn,tc_s,dt_s,piles_ok,piles_settled,wall_s_mean,steps_mean,phi_r_mean_deg,phi_r_sd_deg,"
           "contacts_per_grain,field_rel_l2,field_noise_floor,profile_rel_l2,profile_noise_floor,field_excess,"
           "profile_excess,first_error\n";
    std::vector<contact::StiffnessOption> options;
    std::printf("\n%-10s %10s %8s %10s %8s %12s %12s\n", "set", "dt [s]", "wall s", "steps", "phi_r", "field dev",
                "profile dev");
    for (const auto& s : sets) {
      std::vector<std::vector<double>> prof, field;
      observables(s, prof, field);
      const auto m = bench::summarize(s.piles);
      const int ok = m.ok;
      const double fd = ok ? bench::profile_rel_l2(bench::mean_profile(field), ref_field_mean) : std::nan("");
      const double pd = ok ? bench::profile_rel_l2(bench::mean_profile(prof), ref_prof_mean) : std::nan("");
      // What the set moves beyond chance: the distance with the noise floor taken out in quadrature.
      const double fx = std::sqrt(std::max(0.0, fd * fd - field_floor * field_floor));
      const double px = std::sqrt(std::max(0.0, pd * pd - prof_floor * prof_floor));
      csv << s.name << ',' << s.law << ',' << s.params.kn << ',' << s.tc << ',' << s.dt << ',' << ok << ',' << m.settled
          << ',' << m.wall_s << ',' << m.steps << ',' << m.phi_mean << ',' << m.phi_sd << ',' << m.coordination << ',' << fd << ','
          << field_floor << ',' << pd << ',' << prof_floor << ',' << (ok ? fx : std::nan("")) << ','
          << (ok ? px : std::nan("")) << ",\"" << m.first_error << "\"\n";
      std::printf("%-10s %10.3e %8.2f %10.0f %8.2f %12.4f %12.4f\n", s.name.c_str(), s.dt, m.wall_s, m.steps, m.phi_mean,
                  fd, pd);
      // The chooser's deviation: the larger of the two excesses (a set must keep both). A set
      // whose piles all failed is no candidate.
      if (ok) options.push_back({s.name, s.tc, std::max(fx, px), s.params});
    }
    std::printf("noise floor (two ensembles of the reference set): field %.4f, profile %.4f\n", field_floor, prof_floor);
    write_choice(a, options);
  } catch (const grainline::Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  std::printf("\nwrote %s/stiffness.csv, stiffness_choice_unpaired.csv\n", a.out.c_str());
  return 0;
}

// Every exception (bad arguments included) as one line on stderr and exit status 1.
int main(int argc, char** argv) {
  return program::guard("study_stiffness", [&] { return main_body(argc, argv); });
}
