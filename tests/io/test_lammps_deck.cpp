// A grainline scene as a LAMMPS deck (io/lammps_deck.hpp). The deck's text is checked
// everywhere; the round trip through LAMMPS runs where CMake found `lmp` (GRAINLINE_LMP).
#include <doctest/doctest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "grainline/analysis/contact_detection.hpp"
#include "grainline/analysis/random_walk.hpp"
#include "grainline/boundary/particle_wall.hpp"
#include "grainline/contact/collision_time.hpp"
#include "grainline/io/lammps_deck.hpp"

using namespace grainline;

namespace {

const std::string k_tmp = GRAINLINE_TEST_TMP_DIR;

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

std::vector<std::string> lines_of(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

bool has_line(const std::vector<std::string>& lines, const std::string& l) {
  return std::find(lines.begin(), lines.end(), l) != lines.end();
}

// The paper's law (k_n = 1e5, gamma_n = 2750, k_t = 2/7 k_n, gamma_t = gamma_n/2, mu 0.5)
// at dt = t_c/50 of two d_p spheres, as in tests/data/lammps/in.settle2d.
double paper_dt() {
  return contact::hooke_collision_time(1e5, 2750, 0.5 * sphere_mass(0.005, k_paper_density)) / 50;
}

// 21 touching d_p base spheres at y = 0 between side walls at x = +-0.12, and 40 grains
// of [0.8, 1.2] d_p on a 1.3 d_p lattice above them (no overlaps), with a small sideways
// velocity each so that the Velocities section matters.
Simulation<2> small_pile() {
  Simulation<2> sim(contact::HookeHistory(contact::ContactParams::paper_default()), paper_dt());
  const double d = k_paper_diameter;
  for (const auto& x : base_line_2d(21, d, 0.0)) sim.add_particle(x, 0.5 * d, Role::base);
  const auto p = contact::ContactParams::paper_default();
  sim.add_wall(PlaneWall<2>::side(0, -0.12, +1, p));
  sim.add_wall(PlaneWall<2>::side(0, 0.12, -1, p.frictionless()));
  for (int k = 0; k < 40; ++k) {
    const double frac = std::fmod(0.6180339887498949 * (k + 1), 1.0);
    const Vec2 x(-0.0585 + 1.3 * d * (k % 8), 0.012 + 1.3 * d * (k / 8));
    sim.add_particle(x, 0.5 * d * (0.8 + 0.4 * frac), Role::bulk, Vec2(0.05 * (frac - 0.5), 0));
  }
  return sim;
}

}  // namespace

TEST_CASE("LAMMPS deck: a 2D pile's law, fixes, walls and atoms as LAMMPS reads them") {
  const auto sim = small_pile();
  io::LammpsDeckOptions opt;
  opt.name = "pile";
  opt.steps = 20000;
  opt.dump_every = 5000;
  const auto deck = io::write_lammps_deck(sim, k_tmp + "/deck_text", opt);
  const auto in = lines_of(deck.input);
  // The law: gran/hooke/history kn kt gamma_n gamma_t xmu dampflag, to 17 digits.
  CHECK(has_line(in, "pair_style   gran/hooke/history 100000 28571.428571428569 2750 1375 0.5 1"));
  CHECK(has_line(in, "neighbor     0.001 bin"));
  CHECK(has_line(in, "neigh_modify delay 0 every 1 check yes exclude type 2 2"));
  CHECK(has_line(in, "timestep     " + io::detail::g17(paper_dt())));
  CHECK(has_line(in, "boundary     m m p"));
  CHECK(has_line(in, "fix          frz fixed freeze"));
  CHECK(has_line(in, "fix          integ flow nve/sphere"));
  CHECK(has_line(in, "fix          grav flow gravity 9.8100000000000005 vector 0 -1 0"));
  // Each wall with its own parameters (the right one frictionless), particles on its + side.
  CHECK(has_line(in, "fix          wall0 flow wall/gran hooke/history 100000 28571.428571428569 "
                     "2750 1375 0.5 1 xplane -0.12 NULL   # wall"));
  CHECK(has_line(in, "fix          wall1 flow wall/gran hooke/history 100000 0 2750 0 0 0 "
                     "xplane NULL 0.12   # wall"));
  CHECK(has_line(in, "run          20000"));
  // fix enforce2d is the last fix (LAMMPS's rule).
  std::string last_fix;
  for (const auto& l : in)
    if (l.rfind("fix ", 0) == 0) last_fix = l;
  CHECK(last_fix.rfind("fix          e2d all enforce2d", 0) == 0);
  CHECK(deck.type_roles == std::map<int, Role>{{2, Role::base}});
  CHECK(deck.total_steps == 20000);
  CHECK(deck.notes.empty());
  CHECK(deck.command() == "cd '" + k_tmp + "/deck_text' && lmp -in in.pile -log log.pile -screen none");
  // Atoms: id = grainline id + 1, type, diameter, density with m = rho 4/3 pi r^3 (to
  // 1e-15: one division and one product), position; 61 of them.
  const auto data = lines_of(deck.data);
  CHECK(has_line(data, "61 atoms"));
  const auto at = std::find(data.begin(), data.end(), "Atoms # sphere");
  REQUIRE(at != data.end());
  const auto& p = sim.particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    std::istringstream is(*(at + 2 + static_cast<std::ptrdiff_t>(i)));
    std::uint64_t id;
    int type;
    double dia, rho, x, y, z;
    is >> id >> type >> dia >> rho >> x >> y >> z;
    CHECK(id == p.id[i] + 1);
    CHECK(type == (p.role[i] == Role::base ? 2 : 1));
    CHECK(dia == 2 * p.radius[i]);
    CHECK(sphere_mass(0.5 * dia, rho) == doctest::Approx(p.mass[i]).epsilon(1e-15));
    CHECK(x == p.x[i].x());
    CHECK(y == p.x[i].y());
    CHECK(z == 0.0);
  }
}

TEST_CASE("LAMMPS deck: 3D, periodic and bounded axes, a pour, Hertz, discs, what cannot be exported") {
  const auto p = contact::ContactParams::paper_default();
  SimulationOptions<3> so;
  so.domain = Domain<3>::box(Vec3(-0.05, -0.05, 0), Vec3(0.05, 0.05, 0.2));
  so.domain.set(0, Bound::periodic).set(1, Bound::periodic);
  Simulation<3, contact::HertzHistory> sim(contact::HertzHistory(p), 1e-6, so);
  sim.add_wall(PlaneWall<3>::floor(0.0, p));
  io::LammpsPour<3> pour;
  pour.lo = Vec3(-0.04, -0.04, 0.1);
  pour.hi = Vec3(0.04, 0.04, 0.18);
  pour.count = 100;
  pour.steps = 5000;
  pour.velocity = Vec3(0, 0, -1);
  io::LammpsDeckOptions opt;
  opt.steps = 1000;
  const auto deck = io::write_lammps_deck(sim, k_tmp + "/deck3d", opt, pour);
  const auto in = lines_of(deck.input);
  CHECK(has_line(in, "boundary     p p f"));
  CHECK(has_line(in, "pair_style   gran/hertz/history 100000 28571.428571428569 2750 1375 0.5 1"));
  CHECK(has_line(in, "fix          wall0 flow wall/gran hertz/history 100000 28571.428571428569 "
                     "2750 1375 0.5 1 zplane 0 NULL   # base"));
  CHECK(has_line(in, "region       src block -0.040000000000000001 0.040000000000000001 "
                     "-0.040000000000000001 0.040000000000000001 0.10000000000000001 "
                     "0.17999999999999999 units box"));
  CHECK(has_line(in, "fix          ins flow pour 100 1 4767548 vol 0.29999999999999999 100 diam "
                     "range 0.0080000000000000002 0.012 dens 2500 2500 vel 0 0 0 0 -1 region src"));
  CHECK(has_line(in, "run          5000"));
  CHECK(has_line(in, "unfix        ins"));
  CHECK(has_line(in, "run          1000"));
  CHECK(!has_line(in, "fix          e2d all enforce2d   # must be the last fix"));
  CHECK(has_line(in, "dump         atoms all custom 6000 scene_atoms.dump id type x y z radius "
                     "mass vx vy vz"));
  const auto data = lines_of(deck.data);
  CHECK(has_line(data, "-0.050000000000000003 0.050000000000000003 xlo xhi"));
  CHECK(has_line(data, "0 0.20000000000000001 zlo zhi"));

  // 2D discs: nve/sphere's disc keyword (inertia m r^2 / 2).
  SimulationOptions<2> discs;
  discs.shape2d = Shape2D::disc;
  Simulation<2> sd(contact::HookeHistory(p), 1e-6, discs);
  sd.add_particle(Vec2(0, 0.1), 0.005);
  CHECK(has_line(lines_of(io::write_lammps_deck(sd, k_tmp + "/deck_disc").input),
                 "fix          integ flow nve/sphere disc"));

  // Refused, with the reason.
  auto r = p;
  r.restitution = 0.9;
  Simulation<2> restitution(contact::HookeHistory(r), 1e-6);
  restitution.add_particle(Vec2(0, 0.1), 0.005);
  CHECK(error_of([&] { io::write_lammps_deck(restitution, k_tmp + "/deck_bad"); })
            .find("restitution-based damping (ContactParams::restitution = 0.9) gives each pair "
                  "its own gamma_n") != std::string::npos);
  Simulation<2> oblique(contact::HookeHistory(p), 1e-6);
  oblique.add_particle(Vec2(0, 0.1), 0.005);
  PlaneWall<2> w;
  w.normal = Vec2(1, 1).normalized();
  oblique.add_wall(w);
  CHECK(error_of([&] { io::write_lammps_deck(oblique, k_tmp + "/deck_bad"); })
            .find("fix wall/gran planes are perpendicular to x, y or z") != std::string::npos);
  Simulation<2, contact::HookeHistory, integrate::SymplecticEuler> euler(contact::HookeHistory(p), 1e-6);
  euler.add_particle(Vec2(0, 0.1), 0.005);
  CHECK(error_of([&] { io::write_lammps_deck(euler, k_tmp + "/deck_bad"); })
            .find("LAMMPS integrates with velocity Verlet") != std::string::npos);
  SimulationOptions<2> boxed;
  boxed.domain = Domain<2>::box(Vec2(-0.1, 0.0), Vec2(0.1, 0.2));
  Simulation<2> outside(contact::HookeHistory(p), 1e-6, boxed);
  outside.add_particle(Vec2(0, -0.005), 0.005, Role::base);  // fixed, below the box
  CHECK(error_of([&] { io::write_lammps_deck(outside, k_tmp + "/deck_bad"); })
            .find("fixed particle 0 lies outside the domain on axis 1") != std::string::npos);
  io::LammpsPour<2> up_pour;
  up_pour.lo = Vec2(-0.01, 0.1);
  up_pour.hi = Vec2(0.01, 0.12);
  up_pour.count = 10;
  up_pour.steps = 100;
  up_pour.velocity = Vec2(0, 1);
  CHECK(error_of([&] { io::write_lammps_deck(sd, k_tmp + "/deck_bad", {}, up_pour); })
            .find("downward velocity (vy <= 0)") != std::string::npos);
}

#ifdef GRAINLINE_LMP
TEST_CASE("LAMMPS deck: round trip through lmp (the same run, the same network)") {
  // The small pile, exported, run by LAMMPS for 40 000 steps (0.2 s: the grains fall a
  // few d_p, land, collide and pile up), dumped every 5 000; grainline runs the same scene
  // beside it. LAMMPS's dumps are read straight back with the deck's read options.
  auto sim = small_pile();
  io::LammpsDeckOptions opt;
  opt.name = "pile";
  opt.steps = 40000;
  opt.dump_every = 5000;
  const auto deck = io::write_lammps_deck(sim, k_tmp + "/deck_run", opt);
  std::filesystem::remove(deck.atom_dump);
  std::filesystem::remove(deck.pair_dump);
  const std::string cmd = deck.command(GRAINLINE_LMP);
  REQUIRE_MESSAGE(std::system(cmd.c_str()) == 0, cmd);
  io::LammpsDump<2> dump(deck.atom_dump, deck.pair_dump, deck.read_options());
  REQUIRE(dump.size() == 9);
  CHECK(dump.timesteps().back() == 40000);

  // Frame 0 is the scene: positions, radii and masses round-trip through the data file
  // and the %.17g dump exactly (mass: rho = m / (4/3 pi r^3) and back, 2e-16 relative).
  const auto f0 = dump.frame(0);
  const auto& p = sim.particles();
  REQUIRE(f0.network.size() == p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    REQUIRE(f0.ids[i] == static_cast<std::int64_t>(p.id[i]) + 1);  // ids sorted; grainline's too
    CHECK(f0.network.position[i] == p.x[i]);
    CHECK(f0.network.radius[i] == p.radius[i]);
    CHECK(f0.network.weight[i] == doctest::Approx(p.mass[i] * k_standard_gravity).epsilon(1e-15));
    CHECK(f0.network.role[i] == p.role[i]);
  }

  // The same law, parameters, walls, gravity and dt: LAMMPS and grainline take the same
  // trajectory through the first landings (step 10 000: 4 contacts), measured
  // max |x_LAMMPS - x_grainline| = 1.9e-14 m, bound 1e-12 m (1e-10 d_p); a 1 % error in
  // k_n, k_t, a gamma or mu would show as ~1e-7 m. Later, grain-grain collisions amplify
  // the rounding differences (a chaotic system: 1e-9 m at 15 000, 4e-5 m at 20 000 steps),
  // so only the first two frames are compared; later ones are printed.
  std::optional<analysis::ContactNetwork<2>> mine;  // grainline's network at step 10 000
  for (std::size_t k = 1; k < dump.size(); ++k) {
    sim.run(5000);
    if (k == 2) mine = sim.network();
    const auto f = dump.frame(k);
    REQUIRE(f.network.size() == sim.particles().size());
    // grainline reorders its particles by cell from time to time: match them by id.
    double dx = 0;
    const auto& q = sim.particles();
    for (std::size_t j = 0; j < q.size(); ++j) {
      const std::size_t i = static_cast<std::size_t>(q.id[j]);  // LAMMPS id - 1 = row
      REQUIRE(f.ids[i] == static_cast<std::int64_t>(q.id[j]) + 1);
      dx = std::max(dx, (f.network.position[i] - q.x[j]).norm());
    }
    MESSAGE("step " << f.timestep << ": max |dx| = " << dx << " m, " << f.network.contacts.size()
                    << " contacts");
    if (k <= 2) CHECK(dx <= 1e-12);
  }

  // The last frame's network. (1) Every contact found by geometry on the dumped positions
  // is in the dumped pair list, and nothing else is (base-base pairs excluded in both).
  const auto last = dump.frame(dump.size() - 1);
  const auto& net = last.network;
  auto geo = net;
  analysis::ContactDetection det;
  det.boundary_pairs = false;
  analysis::detect_contacts(geo, det);
  REQUIRE(net.contacts.size() > 20);
  REQUIRE(geo.contacts.size() == net.contacts.size());
  for (std::size_t c = 0; c < net.contacts.size(); ++c) {
    CHECK(geo.contacts[c].a == net.contacts[c].a);
    CHECK(geo.contacts[c].b == net.contacts[c].b);
    CHECK(std::abs(geo.contacts[c].overlap - net.contacts[c].overlap) <= 1e-16);
  }
  // (2) LAMMPS's contact forces at step 10 000 are grainline's: the same pairs in
  // grainline's network of that step (order = grainline id = LAMMPS id - 1), F_n and F_t
  // to 1e-6 of the largest F_n (positions agree to 1e-14 m, k_n 1e-14 m = 1e-9 N).
  const auto early = dump.frame(2);
  REQUIRE(early.timestep == 10000);
  REQUIRE(!early.network.contacts.empty());
  double fmax = 0;
  for (const auto& c : early.network.contacts) fmax = std::max(fmax, std::abs(c.fn));
  std::size_t matched = 0;
  double dfn = 0, dft = 0;
  for (const auto& m : mine->contacts) {
    if (m.with_plane() || (mine->role[m.a] != Role::bulk && mine->role[m.b] != Role::bulk)) continue;
    auto ia = static_cast<std::int64_t>(mine->order[m.a]) + 1;
    auto ib = static_cast<std::int64_t>(mine->order[static_cast<std::size_t>(m.b)]) + 1;
    const bool swap = ia > ib;
    if (swap) std::swap(ia, ib);
    for (const auto& c : early.network.contacts)
      if (early.ids[c.a] == ia && early.ids[c.b] == ib) {
        ++matched;
        dfn = std::max(dfn, std::abs(c.fn - m.fn));
        dft = std::max(dft, (c.ft - (swap ? Vec2(-m.ft) : m.ft)).norm());
      }
  }
  MESSAGE("step 10000: matched " << matched << " of " << early.network.contacts.size()
                                 << " contacts; max |dF_n| = " << dfn << " N, |dF_t| = " << dft
                                 << " N, max F_n = " << fmax << " N");
  CHECK(matched == early.network.contacts.size());
  CHECK(dfn <= 1e-6 * fmax);
  CHECK(dft <= 1e-6 * fmax);
  // (3) The random walk on LAMMPS's network conserves weight: absorbed + stranded = the
  // bulk weight to rounding, and the base takes some.
  const auto rw = analysis::random_walk_exact(net);
  CHECK(rw.source_weight == doctest::Approx(net.total_weight(Role::bulk)).epsilon(1e-15));
  CHECK(std::abs(rw.balance()) <= 1e-12 * rw.source_weight);
  CHECK(rw.absorbed_by_particles() > 0);
}
#endif

#ifdef GRAINLINE_LMP
TEST_CASE("LAMMPS deck: a pour protocol runs in lmp and reads back") {
  // The base line alone, and `fix pour` of 30 grains of [0.8, 1.2] d_p from a block
  // 4-8 d_p above it for 15 000 steps, then 100 000 more (0.5 s) to land.
  Simulation<2> sim(contact::HookeHistory(contact::ContactParams::paper_default()), paper_dt());
  const double d = k_paper_diameter;
  for (const auto& x : base_line_2d(21, d, 0.0)) sim.add_particle(x, 0.5 * d, Role::base);
  io::LammpsPour<2> pour;
  pour.lo = Vec2(-0.03, 0.04);
  pour.hi = Vec2(0.03, 0.08);
  pour.count = 30;
  pour.steps = 15000;
  pour.velocity = Vec2(0, -0.5);
  io::LammpsDeckOptions opt;
  opt.name = "pour";
  opt.steps = 100000;
  const auto deck = io::write_lammps_deck(sim, k_tmp + "/deck_pour", opt, pour);
  std::filesystem::remove(deck.atom_dump);
  const std::string cmd = deck.command(GRAINLINE_LMP);
  REQUIRE_MESSAGE(std::system(cmd.c_str()) == 0, cmd);
  io::LammpsDump<2> dump(deck.atom_dump, deck.pair_dump, deck.read_options());
  REQUIRE(dump.timesteps() == std::vector<std::int64_t>{0, 115000});
  const auto f = dump.frame(1);
  // LAMMPS inserts up to the count (fewer per batch in a small region); none are lost here.
  const std::size_t poured = f.network.size() - 21;
  MESSAGE("poured " << poured << " of 30; " << f.network.contacts.size() << " contacts");
  CHECK(poured > 0);
  CHECK(poured <= 30);
  CHECK(f.network.contacts.size() >= poured);  // landed: on average one contact or more each
  for (std::size_t i = 0; i < f.network.size(); ++i) {
    CHECK(f.network.role[i] == (f.ids[i] <= 21 ? Role::base : Role::bulk));
    if (f.ids[i] <= 21) continue;
    CHECK(f.network.radius[i] >= 0.4 * d);
    CHECK(f.network.radius[i] <= 0.6 * d);
    CHECK(f.network.weight[i] == doctest::Approx(sphere_mass(f.network.radius[i], k_paper_density) *
                                                 k_standard_gravity).epsilon(1e-14));
  }
  // The dumped pair list is the geometric contact set of the dumped positions.
  auto geo = f.network;
  analysis::ContactDetection det;
  det.boundary_pairs = false;
  analysis::detect_contacts(geo, det);
  CHECK(geo.contacts.size() == f.network.contacts.size());
}
#endif

#if defined(GRAINLINE_LMP) && defined(GRAINLINE_MPIRUN)
TEST_CASE("LAMMPS deck: the same deck under mpirun -np 2 gives the serial run's network") {
  // What a cluster run does, in small: two ranks split the box. Newton off lists a pair
  // cut by the rank boundary once per rank at most; the reader drops repeats.
  const auto sim = small_pile();
  io::LammpsDeckOptions opt;
  opt.name = "pile";
  opt.steps = 40000;
  opt.dump_every = 10000;
  const auto serial = io::write_lammps_deck(sim, k_tmp + "/deck_serial", opt);
  const auto ranks = io::write_lammps_deck(sim, k_tmp + "/deck_mpi", opt);
  for (const auto* d : {&serial, &ranks}) {
    std::filesystem::remove(d->atom_dump);
    std::filesystem::remove(d->pair_dump);
  }
  // OpenMPI refuses root without these (containers, CI); other users are unaffected.
  ::setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
  ::setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
  const std::string c1 = serial.command(GRAINLINE_LMP);
  const std::string c2 = ranks.command(std::string(GRAINLINE_MPIRUN) + " --oversubscribe -np 2 " +
                                       GRAINLINE_LMP);
  REQUIRE_MESSAGE(std::system(c1.c_str()) == 0, c1);
  REQUIRE_MESSAGE(std::system(c2.c_str()) == 0, c2);
  io::LammpsDump<2> a(serial.atom_dump, serial.pair_dump, serial.read_options());
  io::LammpsDump<2> b(ranks.atom_dump, ranks.pair_dump, ranks.read_options());
  REQUIRE(a.size() == 5);
  REQUIRE(b.timesteps() == a.timesteps());
  for (std::size_t k = 0; k < a.size(); ++k) {
    const auto fa = a.frame(k), fb = b.frame(k);
    REQUIRE(fb.network.size() == fa.network.size());
    double dx = 0;
    for (std::size_t i = 0; i < fa.network.size(); ++i)
      dx = std::max(dx, (fa.network.position[i] - fb.network.position[i]).norm());
    MESSAGE("step " << fa.timestep << ": serial vs 2 ranks max |dx| = " << dx << " m, "
                    << fb.network.contacts.size() << " contacts, " << fb.pairs_duplicate
                    << " repeated rows");
    // Up to step 10 000 the split changes at most the order of force sums: 1e-12 m, as
    // for LAMMPS against grainline (measured: the same bits on this machine).
    if (fa.timestep <= 10000) CHECK(dx <= 1e-12);
    // Whatever the trajectory, each rank-split frame's pairs are its geometric contacts.
    auto geo = fb.network;
    analysis::ContactDetection det;
    det.boundary_pairs = false;
    analysis::detect_contacts(geo, det);
    REQUIRE(geo.contacts.size() == fb.network.contacts.size());
    for (std::size_t c = 0; c < geo.contacts.size(); ++c) {
      CHECK(geo.contacts[c].a == fb.network.contacts[c].a);
      CHECK(geo.contacts[c].b == fb.network.contacts[c].b);
    }
  }
}
#endif
