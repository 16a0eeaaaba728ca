// LAMMPS dumps -> ContactNetwork. The data: tests/data/lammps/{atoms,pairs}.dump, made by
// tests/data/lammps/in.settle2d (Debian lammps, 29 Sep 2021): 48 grains settled on a fixed
// line of 21 d_p spheres (ids 1-21, type 2), 3 of them lost off the ends; frames every
// 40 000 steps from 0 to 160 000, written with %.17g.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "grainline/analysis/contact_detection.hpp"
#include "grainline/analysis/r_vector.hpp"
#include "grainline/io/lammps_dump.hpp"

using namespace grainline;
using namespace grainline::analysis;

namespace {

const std::string k_atoms = GRAINLINE_TEST_DATA_DIR "/lammps/atoms.dump";
const std::string k_pairs = GRAINLINE_TEST_DATA_DIR "/lammps/pairs.dump";
const std::string k_tmp = GRAINLINE_TEST_TMP_DIR;

io::LammpsReadOptions base_is_type_2() {
  io::LammpsReadOptions o;
  o.type_roles = {{2, Role::base}};
  return o;
}

std::vector<std::string> read_lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  REQUIRE(!lines.empty());
  return lines;
}

std::string write_lines(const std::string& name, const std::vector<std::string>& lines,
                        const char* eol = "\n") {
  const std::string path = k_tmp + "/" + name;
  std::ofstream out(path, std::ios::binary);
  for (const auto& l : lines) out << l << eol;
  return path;
}

// Index (0-based) of the last line equal to / starting with `prefix`.
std::size_t last_line(const std::vector<std::string>& lines, const std::string& prefix) {
  for (std::size_t i = lines.size(); i-- > 0;)
    if (lines[i].rfind(prefix, 0) == 0) return i;
  FAIL("no line starts with " << prefix);
  return 0;
}

// Character column (1-based) of whitespace-separated field k of a line.
std::size_t field_column(const std::string& line, int k) {
  std::size_t i = 0;
  for (int f = 0;; ++f) {
    while (line[i] == ' ') ++i;
    if (f == k) return i + 1;
    while (i < line.size() && line[i] != ' ') ++i;
  }
}

std::string replace_field(const std::string& line, int k, const std::string& with) {
  const std::size_t b = field_column(line, k) - 1;
  const std::size_t e = line.find(' ', b);
  return line.substr(0, b) + with + (e == std::string::npos ? "" : line.substr(e));
}

std::string where(const std::string& path, std::size_t line0, std::size_t col) {
  return path + ":" + std::to_string(line0 + 1) + ":" + std::to_string(col) + ": ";
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST_CASE("LAMMPS dump: the local dump's network equals geometric detection on its positions") {
  // The brief's round trip. Network L: atom dump + local dump (pairs filtered on
  // overlap > 0 with overlap = R_a + R_b - dist, dist from the dump). Network G: the atom
  // dump alone, contacts by detect_contacts (base-base pairs left out, as LAMMPS excluded
  // them with neigh_modify exclude type 2 2).
  const auto L = io::read_lammps_dump<2>(k_atoms, k_pairs, base_is_type_2());
  auto G = io::read_lammps_dump<2>(k_atoms, base_is_type_2());
  ContactDetection det;
  det.boundary_pairs = false;
  detect_contacts(G.network, det);
  CHECK(L.timestep == 160000);  // the last frame by default
  REQUIRE(L.network.size() == 66);  // 21 base + 45 grains left (the input's thermo log)
  CHECK(L.pairs_listed > L.network.contacts.size());  // pair/local lists non-touching pairs
  CHECK(L.pairs_duplicate == 0);
  // Same pairs, in the same (a, b) order.
  REQUIRE(L.network.contacts.size() == G.network.contacts.size());
  REQUIRE(!L.network.contacts.empty());
  for (std::size_t c = 0; c < L.network.contacts.size(); ++c) {
    const auto& l = L.network.contacts[c];
    const auto& g = G.network.contacts[c];
    REQUIRE(l.a == g.a);
    REQUIRE(l.b == g.b);
    // Overlaps: the dump's dist was computed by LAMMPS as sqrt(dx^2 + dy^2 + dz^2) from the
    // same doubles the atom dump prints with 17 digits; ours is the same formula, so they
    // agree to an ulp or two of 0.01 m (2e-18): 1e-16 m is 50 ulps and 3e-9 of the
    // smallest overlap here (3.3e-8 m).
    CHECK(std::abs(l.overlap - g.overlap) <= 1e-16);
    CHECK((l.normal - g.normal).norm() <= 1e-15);
    CHECK(l.overlap > 0);
  }

  // Normals checked against an independent source: the dump's force vector. pair/local
  // writes fx = (x_a - x_b) F/r and force = F, so -f/force is n_ab to ~1e-16 relative
  // (17 printed digits); 1e-13 allows for the division and the ~0.01 m lever.
  const auto lines = read_lines(k_pairs);
  const std::size_t head = last_line(lines, "ITEM: ENTRIES");
  std::map<std::pair<std::int64_t, std::int64_t>, Vec2> n_dump;
  for (std::size_t i = head + 1; i < lines.size(); ++i) {
    std::istringstream is(lines[i]);
    std::int64_t ia, ib;
    double dist, force, fx, fy;
    is >> ia >> ib >> dist >> force >> fx >> fy;
    if (force != 0) n_dump[{ia, ib}] = -Vec2(fx, fy) / force;
  }
  std::size_t checked = 0;
  for (const auto& g : G.network.contacts) {
    const std::int64_t ia = G.ids[g.a], ib = G.ids[g.b];
    const auto it = n_dump.find({ia, ib});
    const auto jt = n_dump.find({ib, ia});
    REQUIRE((it != n_dump.end() || jt != n_dump.end()));
    const Vec2 n = it != n_dump.end() ? it->second : Vec2(-jt->second);
    CHECK((n - g.normal).norm() <= 1e-13);
    ++checked;
  }
  CHECK(checked == n_dump.size());  // and every pair with a force is a geometric contact

  // Physics of the dump's forces, read through our conventions (normal from a to b,
  // fn > 0 repulsive, ft on a). (1) At rest F_n = k_n overlap: the dashpot part is what
  // is left of the motion (KE 1.7e-15 J), measured 1e-5 relative; bound 1e-4.
  for (const auto& l : L.network.contacts)
    CHECK(std::abs(l.fn - 1e5 * l.overlap) <= 1e-4 * 1e5 * l.overlap);
  // (2) The base carries the grains' weight: the sum of the downward contact forces on
  // base particles equals the total bulk weight (mass column x 9.81), to the same 1e-5.
  double load = 0;
  const auto& net = L.network;
  for (const auto& c : net.contacts) {
    if (net.role[c.a] == Role::base) load += c.force_on_a().dot(net.gravity_direction);
    if (net.role[c.b] == Role::base) load += c.force_on_b().dot(net.gravity_direction);
  }
  CHECK(load == doctest::Approx(net.total_weight(Role::bulk)).epsilon(1e-5));
  // Filtering on the force column instead of the overlap gives the same contacts here:
  // no pair is within round-off of touching (the smallest overlap is 3.3e-8 m).
  auto by_force = base_is_type_2();
  by_force.filter = io::PairFilter::force;
  CHECK(io::read_lammps_dump<2>(k_atoms, k_pairs, by_force).network.contacts.size() ==
        net.contacts.size());
  // Every grain rests on something: contact vectors of the settled packing.
  const auto R = contact_vectors(net);
  CHECK(R.bulk == 45);
}

TEST_CASE("LAMMPS dump: frames, ids, roles, weights") {
  // The input dumps every 40 000 steps of a 160 000-step run.
  CHECK(io::lammps_dump_timesteps(k_atoms) ==
        std::vector<std::int64_t>{0, 40000, 80000, 120000, 160000});
  auto opt = base_is_type_2();
  opt.timestep = 0;
  const auto f0 = io::read_lammps_dump<2>(k_atoms, k_pairs, opt);
  CHECK(f0.network.size() == 21 + 48);  // the input creates 21 base spheres and 48 grains
  CHECK(f0.network.contacts.empty());   // a loose lattice: no pair within the cutoff
  CHECK(f0.pairs_listed == 0);
  // Sorted by atom id (LAMMPS's atom sorting reorders the rows); order = id; base = ids 1-21.
  const auto& net = f0.network;
  for (std::size_t i = 0; i < net.size(); ++i) {
    CHECK(f0.ids[i] == static_cast<std::int64_t>(i) + 1);
    CHECK(net.order[i] == i + 1);
    CHECK(net.role[i] == (i < 21 ? Role::base : Role::bulk));
  }
  // Base spheres: d_p = 0.01, density 2500 (set in the input): weight = m g with the mass
  // column, which LAMMPS wrote as 4/3 pi r^3 rho to 17 digits: 1e-15 relative.
  CHECK(net.weight[0] ==
        doctest::Approx(sphere_mass(0.005, 2500.0) * 9.81).epsilon(1e-15));
  CHECK(net.position[0].x() == doctest::Approx(-0.1).epsilon(1e-15));
  CHECK(net.position[0].y() == 0.0);
  // Without roles, everything is bulk.
  const auto plain = io::read_lammps_dump<2>(k_atoms);
  CHECK(plain.network.total_weight(Role::bulk) > plain.network.total_weight(Role::base));
  CHECK(plain.network.total_weight(Role::base) == 0.0);
  opt.timestep = 12345;
  CHECK_THROWS_WITH_AS(io::read_lammps_dump<2>(k_atoms, opt),
                       doctest::Contains("no frame at timestep 12345"), Error);
  // Windows line ends read the same.
  const std::string crlf = write_lines("atoms_crlf.dump", read_lines(k_atoms), "\r\n");
  const auto f = io::read_lammps_dump<2>(crlf, k_pairs, base_is_type_2());
  CHECK(f.network.contacts.size() ==
        io::read_lammps_dump<2>(k_atoms, k_pairs, base_is_type_2()).network.contacts.size());
}

TEST_CASE("LAMMPS dump: diameter, density, scaled coordinates, 3D, periodic pairs") {
  // A hand-written 3D frame, box [0, 0.1]^3 periodic in x: atom 7 at x = 0.001 and atom 3
  // at x = 0.0995 (scaled 0.995) are 0.0015 apart through the periodic boundary, radii
  // 0.001: overlap 0.0005. Weight from the density column: rho 4/3 pi r^3 g.
  const std::string atoms = write_lines("small3d.dump", {
      "ITEM: TIMESTEP", "5", "ITEM: NUMBER OF ATOMS", "2", "ITEM: BOX BOUNDS pp ff ff",
      "0 0.1", "0 0.1", "0 0.1", "ITEM: ATOMS id xs ys zs diameter density type",
      "7 0.01 0.5 0.5 0.002 1000 1", "3 0.995 0.5 0.5 0.002 1000 1"});
  const std::string pairs = write_lines("small3d_pairs.dump", {
      "ITEM: TIMESTEP", "5", "ITEM: NUMBER OF ENTRIES", "1", "ITEM: BOX BOUNDS pp ff ff",
      "0 0.1", "0 0.1", "0 0.1", "ITEM: ENTRIES id1 id2 d",
      "7 3 0.0015"});
  io::LammpsReadOptions opt;
  opt.local = io::LammpsLocalColumns{"id1", "id2", "d", "", {"", "", ""}, {"", "", ""}};
  opt.normal_stiffness = 2e3;
  const auto f = io::read_lammps_dump<3>(atoms, pairs, opt);
  REQUIRE(f.network.size() == 2);
  CHECK(f.ids[0] == 3);
  CHECK(f.network.position[0].isApprox(Vec3(0.0995, 0.05, 0.05), 1e-15));
  CHECK(f.network.radius[0] == 0.001);
  CHECK(f.network.weight[0] == doctest::Approx(sphere_mass(0.001, 1000) * 9.81).epsilon(1e-15));
  REQUIRE(f.network.contacts.size() == 1);
  const auto& c = f.network.contacts[0];
  CHECK(c.a == 0);  // stored a < b: atom 3 (index 0) then atom 7
  CHECK(c.overlap == doctest::Approx(0.0005).epsilon(1e-12));
  CHECK(c.normal.isApprox(Vec3(1, 0, 0), 1e-12));  // from 0.0995 across x = 0.1 to 0.101
  CHECK(c.fn == doctest::Approx(2e3 * 0.0005).epsilon(1e-12));  // F_n = k_n overlap
  CHECK(f.network.gravity_direction == Vec3(0, 0, -1));
}

TEST_CASE("LAMMPS dump: malformed input gives errors naming file:line:column") {
  const auto lines = read_lines(k_atoms);
  const std::size_t head = last_line(lines, "ITEM: ATOMS");  // id type x y z radius mass
  const std::size_t row = head + 4;

  SUBCASE("a NaN field") {
    auto bad = lines;
    bad[row] = replace_field(bad[row], 5, "nan");
    const auto path = write_lines("nan.dump", bad);
    const auto msg = error_of([&] { io::read_lammps_dump<2>(path); });
    CHECK(msg.find(where(path, row, field_column(bad[row], 5)) + "column 'radius'") == 0);
    CHECK(msg.find("'nan' is not a finite number") != std::string::npos);
  }
  SUBCASE("a field that is not a number") {
    auto bad = lines;
    bad[row] = replace_field(bad[row], 2, "0.1.2");
    const auto path = write_lines("word.dump", bad);
    const auto msg = error_of([&] { io::read_lammps_dump<2>(path); });
    CHECK(msg.find(where(path, row, field_column(bad[row], 2)) + "column 'x'") == 0);
    CHECK(msg.find("expected a number, found '0.1.2'") != std::string::npos);
  }
  SUBCASE("a truncated line") {
    auto bad = lines;
    bad[row] = bad[row].substr(0, field_column(bad[row], 3) - 2);  // id type x
    const auto path = write_lines("short_line.dump", bad);
    const auto msg = error_of([&] { io::read_lammps_dump<2>(path); });
    CHECK(msg.find(where(path, row, bad[row].size() + 1)) == 0);
    CHECK(msg.find("row has 3 values but 'ITEM: ATOMS' (line " + std::to_string(head + 1) +
                   ") names 7 columns") != std::string::npos);
  }
  SUBCASE("a truncated file") {
    auto bad = lines;
    bad.resize(bad.size() - 10);
    const auto path = write_lines("truncated.dump", bad);
    const auto msg = error_of([&] { io::read_lammps_dump<2>(path); });
    CHECK(msg.find(where(path, bad.size(), 1)) == 0);
    CHECK(msg.find("file ends after 56 of the 66 ATOMS rows") != std::string::npos);
  }
  SUBCASE("a truncated frame in the middle of the file") {
    auto bad = lines;
    const std::size_t first = last_line(lines, "ITEM: TIMESTEP");  // the last frame starts here
    bad.erase(bad.begin() + static_cast<std::ptrdiff_t>(first) - 1);  // previous frame: a row short
    const auto path = write_lines("short_frame.dump", bad);
    const auto msg = error_of([&] { io::read_lammps_dump<2>(path); });
    CHECK(msg.find(where(path, first - 1, 1)) == 0);
    CHECK(msg.find("a new ITEM starts after") != std::string::npos);
  }
  SUBCASE("a missing column") {
    auto bad = lines;
    for (auto& l : bad)
      if (l.rfind("ITEM: ATOMS", 0) == 0) l = "ITEM: ATOMS id type x y z rad mass";
    const auto path = write_lines("no_radius.dump", bad);
    const auto msg = error_of([&] { io::read_lammps_dump<2>(path); });
    CHECK(msg.find(where(path, head, 1)) == 0);
    CHECK(msg.find("no column 'radius'") != std::string::npos);
    CHECK(msg.find("its columns: id type x y z rad mass") != std::string::npos);
  }
  SUBCASE("huge counts are refused before anything is sized by them") {
    const std::size_t count = last_line(lines, "ITEM: NUMBER OF ATOMS") + 1;
    auto bad = lines;
    bad[count] = "2000000000";  // fits an int32, not the bytes left in the file
    auto path = write_lines("huge.dump", bad);
    auto msg = error_of([&] { io::read_lammps_dump<2>(path); });
    CHECK(msg.find(where(path, head, 1)) == 0);
    CHECK(msg.find("announces 2000000000 ATOMS rows of 7 columns") != std::string::npos);
    bad[count] = "99999999999999";
    path = write_lines("huger.dump", bad);
    msg = error_of([&] { io::read_lammps_dump<2>(path); });
    CHECK(msg.find(where(path, count, 1)) == 0);
    CHECK(msg.find("must be between 0 and 2^31 - 1") != std::string::npos);
    bad[count] = "-3";
    path = write_lines("negative.dump", bad);
    CHECK(error_of([&] { io::read_lammps_dump<2>(path); }).find("must be between") !=
          std::string::npos);
  }
  SUBCASE("a repeated atom id") {
    auto bad = lines;
    bad[row + 1] = replace_field(bad[row + 1], 0, lines[row].substr(0, lines[row].find(' ')));
    const auto path = write_lines("dup.dump", bad);
    CHECK(error_of([&] { io::read_lammps_dump<2>(path); }).find("appears twice") !=
          std::string::npos);
  }
  SUBCASE("files that are not dumps, or the wrong kind") {
    const auto text = write_lines("hello.txt", {"hello world"});
    CHECK(error_of([&] { io::read_lammps_dump<2>(text); }).find(where(text, 0, 1) +
                                                                "not a LAMMPS text dump") == 0);
    const auto empty = write_lines("empty.dump", {""});
    CHECK(error_of([&] { io::read_lammps_dump<2>(empty); }).find("empty file") !=
          std::string::npos);
    CHECK(error_of([&] { io::read_lammps_dump<2>(k_tmp + "/does_not_exist.dump"); })
              .find("cannot read LAMMPS dump") != std::string::npos);
    CHECK(error_of([&] { io::read_lammps_dump<2>(k_pairs); }).find("is this the local dump?") !=
          std::string::npos);
    CHECK(error_of([&] { io::read_lammps_dump<2>(k_atoms, k_atoms); })
              .find("is this the atom dump?") != std::string::npos);
  }
}

TEST_CASE("LAMMPS local dump: bad pairs and mismatched files are caught") {
  const auto pl = read_lines(k_pairs);
  const std::size_t head = last_line(pl, "ITEM: ENTRIES");
  const std::size_t row = head + 1;

  // A pair naming an atom the atom dump does not have.
  auto bad = pl;
  bad[row] = replace_field(bad[row], 1, "999");
  auto path = write_lines("unknown_atom.dump", bad);
  auto msg = error_of([&] { io::read_lammps_dump<2>(k_atoms, path); });
  CHECK(msg.find(where(path, row, field_column(bad[row], 1)) + "column 'c_pid[2]': atom id 999") ==
        0);
  // A local dump without the atom dump's timestep (its last frame cut off).
  const std::size_t last = last_line(pl, "ITEM: TIMESTEP");
  path = write_lines("old_pairs.dump", std::vector<std::string>(pl.begin(), pl.begin() +
                                                                 static_cast<std::ptrdiff_t>(last)));
  CHECK(error_of([&] { io::read_lammps_dump<2>(k_atoms, path); })
            .find("no frame at timestep 160000") != std::string::npos);
  // Positions that do not fit the dump's distances (an atom moved by 1e-4 m, ten times
  // the 1e-3 (R_a + R_b) consistency bound): a hint that the files do not belong together.
  const auto al = read_lines(k_atoms);
  std::istringstream is(pl[row]);
  std::string moved_id;
  is >> moved_id;
  auto atoms = al;
  const std::size_t ahead = last_line(al, "ITEM: ATOMS");
  for (std::size_t i = ahead + 1; i < atoms.size(); ++i)
    if (atoms[i].substr(0, atoms[i].find(' ')) == moved_id) {
      std::istringstream a(atoms[i]);
      std::string id, type;
      double x;
      a >> id >> type >> x;
      std::ostringstream xs;
      xs.precision(17);
      xs << x + 1e-4;
      atoms[i] = replace_field(atoms[i], 2, xs.str());
    }
  path = write_lines("moved_atoms.dump", atoms);
  msg = error_of([&] { io::read_lammps_dump<2>(path, k_pairs); });
  CHECK(msg.find(k_pairs + ":") == 0);
  CHECK(msg.find("are the atom and local dumps from the same run and timestep?") !=
        std::string::npos);
  // Columns named wrong.
  auto opt = base_is_type_2();
  opt.local.distance = "c_dist";
  msg = error_of([&] { io::read_lammps_dump<2>(k_atoms, k_pairs, opt); });
  CHECK(msg.find(where(k_pairs, head, 1)) == 0);
  CHECK(msg.find("no column 'c_dist'") != std::string::npos);
  CHECK(msg.find("LammpsReadOptions::local") != std::string::npos);
  // A NaN force.
  bad = pl;
  bad[row] = replace_field(bad[row], 3, "-nan");
  path = write_lines("nan_pairs.dump", bad);
  msg = error_of([&] { io::read_lammps_dump<2>(k_atoms, path); });
  CHECK(msg.find(where(path, row, field_column(bad[row], 3)) + "column 'c_pfc[2]'") == 0);
}
