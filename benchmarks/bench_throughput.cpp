// Throughput of the step loop in particle-steps per second on the LAMMPS side-by-side
// scenes (same initial state, contact law, dt and skin as the LAMMPS inputs):
//   pile2d: a settled 2D pile of ~2 200 spheres (2 000 poured + 201 fixed base spheres),
//           from a LAMMPS `write_dump` of ../shared/lammps/in.pile2d
//   box3d:  10 368 spheres dropped onto a frictional floor, periodic in x and y, from the
//           `read_data` file of ../shared/lammps/make_box3d.py
// Prints one CSV row (header with --header). Run by benchmarks/run_lammps_side_by_side.sh.
#include "program_args.hpp"

#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>

#include "grainline/simulation.hpp"
#include "support/lammps_state.hpp"

using namespace grainline;

namespace {
struct Args {
  std::string scene = "pile2d", input, neighbor = "cell";
  long steps = 20000;
  double skin_dp = 0.1;
  int sort_every = 50;
  int tile = 1;  // box3d: the periodic box repeated tile x tile times in x and y (the N sweep)
  long prefetch_from = -1;  // SimulationOptions::prefetch_from_particles; -1: the default
  std::string write_dump;  // the final state as a dump this program reads (a settled box to tile)
  bool header = false;
};

template <int D, class Sim>
void load(Sim& sim, const bench::LammpsState& st, bool base_type2) {
  for (const auto& a : st.atoms) {
    Vec<D> x, v;
    for (int k = 0; k < D; ++k) {
      x[k] = a.x[k];
      v[k] = a.v[k];
    }
    const Role role = base_type2 && a.type == 2 ? Role::base : Role::bulk;
    const std::size_t i = sim.add_particle_with_mass(x, a.radius, sphere_mass(a.radius, a.density), role, v);
    if constexpr (D == 2) sim.set_spin(i, a.w[2]);
    else sim.set_spin(i, Vec3(a.w[0], a.w[1], a.w[2]));
  }
}

// The state as `ITEM:` dump lines that bench::read_lammps_dump reads back (%.17g: the same
// bits), so a dropped box can be saved once and tiled for the N sweep.
template <int D, class Sim>
void write_state(const std::string& path, const Sim& sim, const Domain<D>& dom) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  require(f != nullptr, "--write-dump: cannot write '", path, "'");
  const auto& p = sim.particles();
  std::fprintf(f, "ITEM: TIMESTEP\n%llu\nITEM: NUMBER OF ATOMS\n%zu\nITEM: BOX BOUNDS pp pp fm\n",
               static_cast<unsigned long long>(sim.step()), p.size());
  for (int k = 0; k < 3; ++k) std::fprintf(f, "%.17g %.17g\n", k < D ? dom.lo[k] : -0.005, k < D ? dom.hi[k] : 0.005);
  std::fprintf(f, "ITEM: ATOMS id type radius x y z vx vy vz omegax omegay omegaz\n");
  for (std::size_t i = 0; i < p.size(); ++i) {
    double x[3] = {0, 0, 0}, v[3] = {0, 0, 0}, w[3] = {0, 0, 0};
    for (int k = 0; k < D; ++k) x[k] = p.x[i][k], v[k] = p.v[i][k];
    if constexpr (D == 2) w[2] = p.w[i];
    else for (int k = 0; k < 3; ++k) w[k] = p.w[i][k];
    std::fprintf(f, "%llu %d %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n",
                 static_cast<unsigned long long>(p.id[i] + 1), p.is_fixed(i) ? 2 : 1, p.radius[i], x[0], x[1], x[2],
                 v[0], v[1], v[2], w[0], w[1], w[2]);
  }
  require(std::fclose(f) == 0, "--write-dump: error writing '", path, "'");
}

template <int D>
int run(const Args& a) {
  const auto params = contact::ContactParams::paper_default();
  const double m = sphere_mass(0.005, 2500);
  const double dt = contact::hooke_collision_time(params.kn, params.gamma_n, m / 2) / 50;
  SimulationOptions<D> o;
  o.skin = a.skin_dp * 0.01;
  o.neighbor = a.neighbor == "kdtree" ? NeighborMethod::kd_tree : NeighborMethod::cell_list;
  o.sort_every_rebuilds = static_cast<std::uint32_t>(a.sort_every);
  if (a.prefetch_from >= 0) o.prefetch_from_particles = static_cast<std::size_t>(a.prefetch_from);
  o.check_insertion_overlap = false;  // a settled pile overlaps by its load
  const bool is_data = a.input.size() > 5 && a.input.substr(a.input.size() - 5) == ".data";
  auto st = is_data ? bench::read_lammps_data(a.input) : bench::read_lammps_dump(a.input);
  if (D == 3 && a.tile > 1) {  // copies of a periodic box side by side are the same packing, larger
    const std::size_t n0 = st.atoms.size();
    const double Lx = st.hi[0] - st.lo[0], Ly = st.hi[1] - st.lo[1];
    for (int ix = 0; ix < a.tile; ++ix)
      for (int iy = 0; iy < a.tile; ++iy) {
        if (ix == 0 && iy == 0) continue;
        for (std::size_t k = 0; k < n0; ++k) {
          auto c = st.atoms[k];
          c.x[0] += ix * Lx;
          c.x[1] += iy * Ly;
          st.atoms.push_back(c);
        }
      }
    st.hi[0] = st.lo[0] + a.tile * Lx;
    st.hi[1] = st.lo[1] + a.tile * Ly;
  }
  if constexpr (D == 2) {
    o.domain = Domain<2>::box(Vec2(st.lo[0], st.lo[1]), Vec2(st.hi[0], st.hi[1]));
  } else {
    o.domain.lo = Vec3(st.lo[0], st.lo[1], st.lo[2]);
    o.domain.hi = Vec3(st.hi[0], st.hi[1], st.hi[2]);
    o.domain.set(0, Bound::periodic).set(1, Bound::periodic).set(2, Bound::remove);
  }
  Simulation<D> sim(contact::HookeHistory(params), dt, o);
  if constexpr (D == 3) sim.add_wall(PlaneWall<3>::floor(0.0, params));
  load<D>(sim, st, D == 2);
  const std::size_t n = sim.particles().size();
  sim.run(0);
  const auto t0 = std::chrono::steady_clock::now();
  sim.run(static_cast<std::uint64_t>(a.steps));
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (a.header)
    std::printf("code,scene,neighbor,particles,steps,seconds,particle_steps_per_s,rebuilds,contacts,ke,tile,x_checksum\n");
  // A checksum of the final positions: runs that must agree bit for bit (neighbour methods,
  // instruction sets) print the same value.
  double sum = 0;
  for (const auto& x : sim.particles().x) sum += x.sum();
  std::printf("grainline,%s,%s,%zu,%ld,%.4f,%.4e,%llu,%zu,%.4e,%d,%.17g\n", a.scene.c_str(), a.neighbor.c_str(), n,
              a.steps, secs, n * a.steps / secs, static_cast<unsigned long long>(sim.rebuild_count()),
              sim.contact_count(), sim.kinetic_energy(), a.tile, sum);
  if (!a.write_dump.empty()) write_state<D>(a.write_dump, sim, o.domain);
  return 0;
}
}  // namespace

static int main_body(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    auto val = [&] {
      if (i + 1 >= argc) program::usage_fail(k, " needs a value (see --help)");
      return std::string(argv[++i]);
    };
    auto one_of = [&](const std::string& v, std::initializer_list<const char*> names) {
      for (const char* n : names)
        if (v == n) return v;
      program::usage_fail(k, ": '", v, "' is not one of the choices (see --help)");
    };
    if (k == "--scene") a.scene = one_of(val(), {"pile2d", "box3d"});
    else if (k == "--input") a.input = val();
    else if (k == "--steps") a.steps = static_cast<long>(program::parse_integer(k, val(), 0, 1000000000000));
    else if (k == "--neighbor") a.neighbor = one_of(val(), {"cell", "kdtree"});
    else if (k == "--skin-dp") a.skin_dp = program::parse_positive(k, val());
    else if (k == "--sort-every") a.sort_every = static_cast<int>(program::parse_integer(k, val(), 0, 1000000000));
    else if (k == "--tile") a.tile = static_cast<int>(program::parse_integer(k, val(), 1, 100));
    else if (k == "--write-dump") a.write_dump = val();
    else if (k == "--prefetch-from") a.prefetch_from = static_cast<long>(program::parse_integer(k, val(), 0, 1000000000000));
    else if (k == "--header") a.header = true;
    else if (k == "--help" || k == "-h") {
      std::printf("usage: bench_throughput --scene pile2d|box3d --input FILE [--steps N] [--neighbor cell|kdtree]\n"
                  "                        [--skin-dp 0.1] [--sort-every 50] [--tile 1] [--prefetch-from N]\n"
                  "                        [--write-dump FILE] [--header]\n");
      return 0;
    } else {
      program::usage_fail("unknown option ", k, " (see --help)");
    }
  }
  if (a.input.empty()) program::usage_fail("--input FILE is required (see --help)");
  program::check_input_file("--input", a.input);
  try {
    return a.scene == "box3d" ? run<3>(a) : run<2>(a);
  } catch (const grainline::Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}

// Every exception (bad arguments included) as one line on stderr and exit status 1.
int main(int argc, char** argv) {
  return program::guard("bench_throughput", [&] { return main_body(argc, argv); });
}
