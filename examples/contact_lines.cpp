// Contact lines and force lines of a 2D LAMMPS packing (paper Figs 2-3), from its dumps:
//
//   contact_lines ATOMS.dump [PAIRS.dump] [--out DIR] [--base-type T] [--kn K] [--cell H]
//                 [--pair-local KEYWORDS]
//
// With PAIRS.dump (compute property/local + pair/local, see io/lammps_dump.hpp) the
// contacts and forces are LAMMPS's, its columns recognised from its header; without, contacts
// are found geometrically and F_n is estimated as K overlap. Writes DIR/particles.csv, contact_field.csv, force_field.csv,
// layering_field.csv, contact_lines.csv, force_lines.csv, particles.vtk, contacts.vtk;
// scripts/plot_contact_lines.py draws them.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include <grainline/grainline.hpp>

#include "program_args.hpp"

using namespace grainline;
using namespace grainline::analysis;

namespace {
void usage(std::FILE* to) {
  std::fprintf(to,
               "usage: contact_lines ATOMS.dump [PAIRS.dump] [--out DIR] [--base-type T]\n"
               "                     [--kn K] [--cell H] [--pair-local KEYWORDS]\n"
               "  --out DIR       output directory (default: contact_lines_out)\n"
               "  --base-type T   LAMMPS atom type of the fixed base particles (default 2)\n"
               "  --kn K          F_n = K overlap when there is no pair dump (default 1e5)\n"
               "  --pair-local KEYWORDS  keywords of the pair dump's compute pair/local, e.g.\n"
               "                  \"dist fx fy fz\" (default: recognised from its header)\n"
               "  --cell H        cell size of the fields, m (default d_p = 0.01)\n");
}

template <class FieldT>
StreamlineSet<2> lines_of(const FieldT& field) {
  const GridSampler<2> sampler(field);
  const auto seeds = seeds_along_top(sampler, 2);
  TraceOptions opt;  // RK4, a fifth of a cell per step
  return trace_streamlines<2>(sampler, std::span<const Vec2>(seeds), opt);
}

void report(const char* what, const StreamlineSet<2>& s) {
  std::printf("%s: %zu lines;", what, s.lines.size());
  for (std::size_t r = 0; r < k_stop_reasons; ++r)
    if (s.stopped[r])
      std::printf(" %s %zu", std::string(to_string(static_cast<StopReason>(r))).c_str(),
                  s.stopped[r]);
  std::printf("\n");
}
int run(int argc, char** argv);
}  // namespace

int main(int argc, char** argv) {
  return program::guard("contact_lines", [&] { return run(argc, argv); });
}

namespace {
int run(int argc, char** argv) {
  std::vector<std::string> files;
  std::string out = "contact_lines_out";
  int base_type = 2;
  double kn = 1e5, cell = k_paper_diameter;
  std::string pair_local;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) program::usage_fail(a, " needs a value (see --help)");
      return argv[++i];
    };
    if (a == "--out") out = value();
    else if (a == "--base-type")
      base_type = static_cast<int>(program::parse_integer(a, value(), 1, std::numeric_limits<int>::max()));
    else if (a == "--kn") kn = program::parse_positive(a, value());
    else if (a == "--cell") cell = program::parse_positive(a, value());
    else if (a == "--pair-local") pair_local = value();
    else if (a == "-h" || a == "--help") {
      usage(stdout);
      return 0;
    } else if (!a.empty() && a[0] == '-') program::usage_fail("unknown option ", a, " (see --help)");
    else files.push_back(a);
  }
  if (files.empty() || files.size() > 2)
    program::usage_fail("needs one or two dump files (ATOMS.dump [PAIRS.dump]), got ", files.size(), " (see --help)");
  for (const auto& f : files) program::check_input_file("dump", f);
  program::check_output_dir("--out", out);

  io::LammpsReadOptions opt;
  opt.type_roles = {{base_type, Role::base}};
  opt.pair_local_keywords = pair_local;
  // The pair dump's own forces, never an estimate in their place (the reader refuses a
  // pair dump without them and says what to dump).
  auto frame = files.size() == 2 ? io::read_lammps_dump<2>(files[0], files[1], opt)
                                 : io::read_lammps_dump<2>(files[0], opt);
  auto& net = frame.network;
  if (files.size() == 2) std::printf("pair dump read as %s\n", frame.local_layout.c_str());
  if (files.size() == 1) {
    ContactDetection det;
    det.normal_stiffness = kn;
    det.boundary_pairs = false;
    det.overlap_tolerance = 1e-12;  // base spheres touch to round-off
    detect_contacts(net, det);
  }
  const auto R = contact_vectors(net);
  const auto F = force_vectors(net);
  std::printf("timestep %lld: %zu particles (%zu bulk), %zu contacts; %zu bulk particles "
              "without a downward contact\n",
              static_cast<long long>(frame.timestep), net.size(), R.bulk, net.contacts.size(),
              R.bulk_unsupported);

  const auto grid = grid_covering(Cartesian<2>{}, net, cell);  // bounded: refuses a stray far grain
  program::prepare_output_dir("--out", out);  // the inputs are sound: now the folder
  VectorField<Cartesian<2>> contact_field(grid), force_field(grid);
  ScalarField<Cartesian<2>> layering_field(grid);
  bin_vectors(contact_field, net, std::span<const Vec2>(R.r));
  bin_vectors(force_field, net, std::span<const Vec2>(F.r));
  const auto layer = layering_order(net);
  bin_scalars(layering_field, net, std::span<const double>(layer));
  const auto contact_lines = lines_of(contact_field);
  const auto force_lines = lines_of(force_field);
  report("contact lines", contact_lines);
  report("force lines", force_lines);

  io::write_particles_csv(out + "/particles.csv", net, &R);
  io::write_field_csv(out + "/contact_field.csv", contact_field);
  io::write_field_csv(out + "/force_field.csv", force_field);
  io::write_field_csv(out + "/layering_field.csv", layering_field);
  io::write_streamlines_csv(out + "/contact_lines.csv", contact_lines);
  io::write_streamlines_csv(out + "/force_lines.csv", force_lines);
  io::write_particles_vtk(out + "/particles.vtk", net, &R);
  io::write_contacts_vtk(out + "/contacts.vtk", net);
  std::printf("wrote %s/{particles,contact_field,force_field,layering_field,contact_lines,"
              "force_lines}.csv and {particles,contacts}.vtk\n", out.c_str());
  return 0;
}
}  // namespace
