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
  // Without roles the frame has no base: refused, naming the types present and the fix
  // (a forgotten type_roles used to give an all-bulk packing and a random walk that
  // strands every grain, silently).
  auto msg = error_of([&] { io::read_lammps_dump<2>(k_atoms); });
  CHECK(msg.find(k_atoms + ": timestep 160000: no atom is a base or wall particle (atom "
                 "types 1 (45 atoms), 2 (21 atoms); type_roles not set)") == 0);
  CHECK(msg.find("LammpsReadOptions::type_roles (e.g. {{2, Role::base}}") != std::string::npos);
  // A role for a type no atom has is a typo, not a choice.
  auto typo = base_is_type_2();
  typo.type_roles[3] = Role::wall;
  CHECK(error_of([&] { io::read_lammps_dump<2>(k_atoms, typo); })
            .find("type_roles gives type 3 the role wall but no atom has type 3 (atom types "
                  "1 (45 atoms), 2 (21 atoms))") != std::string::npos);
  // Asked for: everything bulk.
  io::LammpsReadOptions all_bulk;
  all_bulk.allow_no_boundary = true;
  const auto plain = io::read_lammps_dump<2>(k_atoms, all_bulk);
  CHECK(plain.network.total_weight(Role::bulk) > 0);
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
  opt.normal_stiffness = 2e3;  // no force dumped: F_n = k_n overlap, as asked
  opt.allow_no_boundary = true;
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
  CHECK(f.fn_source == io::NormalForceSource::stiffness);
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
    CHECK(error_of([&] { io::read_lammps_dump<2>(k_atoms, k_atoms, base_is_type_2()); })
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
  auto msg = error_of([&] { io::read_lammps_dump<2>(k_atoms, path, base_is_type_2()); });
  CHECK(msg.find(where(path, row, field_column(bad[row], 1)) + "column 'c_pid[2]': atom id 999") ==
        0);
  // A local dump without the atom dump's timestep (its last frame cut off).
  const std::size_t last = last_line(pl, "ITEM: TIMESTEP");
  path = write_lines("old_pairs.dump", std::vector<std::string>(pl.begin(), pl.begin() +
                                                                 static_cast<std::ptrdiff_t>(last)));
  CHECK(error_of([&] { io::read_lammps_dump<2>(k_atoms, path, base_is_type_2()); })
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
  msg = error_of([&] { io::read_lammps_dump<2>(path, k_pairs, base_is_type_2()); });
  CHECK(msg.find(k_pairs + ":") == 0);
  CHECK(msg.find("are the atom and local dumps from the same run and timestep") !=
        std::string::npos);
  // Columns named wrong.
  auto opt = base_is_type_2();
  opt.local.emplace().distance = "c_dist";
  msg = error_of([&] { io::read_lammps_dump<2>(k_atoms, k_pairs, opt); });
  CHECK(msg.find(where(k_pairs, head, 1)) == 0);
  CHECK(msg.find("no column 'c_dist'") != std::string::npos);
  CHECK(msg.find("LammpsReadOptions::local") != std::string::npos);
  // A NaN force.
  bad = pl;
  bad[row] = replace_field(bad[row], 3, "-nan");
  path = write_lines("nan_pairs.dump", bad);
  msg = error_of([&] { io::read_lammps_dump<2>(k_atoms, path, base_is_type_2()); });
  CHECK(msg.find(where(path, row, field_column(bad[row], 3)) + "column 'c_pfc[2]'") == 0);
}

namespace {

// The pairs dump with its ENTRIES header replaced and each row's values picked (by
// 0-based field index of the original c_pid[1] c_pid[2] c_pfc[1..8] rows) or computed.
std::string rewrite_pairs(const std::string& name, const std::string& header,
                          const std::function<std::string(const std::vector<std::string>&)>& row) {
  auto lines = read_lines(k_pairs);
  bool in_rows = false;
  for (auto& l : lines) {
    if (l.rfind("ITEM: ENTRIES", 0) == 0) {
      l = "ITEM: ENTRIES " + header;
      in_rows = true;
    } else if (l.rfind("ITEM:", 0) == 0) {
      in_rows = false;
    } else if (in_rows) {
      std::istringstream is(l);
      std::vector<std::string> f;
      for (std::string v; is >> v;) f.push_back(v);
      l = row(f);
    }
  }
  return write_lines(name, lines);
}

std::function<std::string(const std::vector<std::string>&)> pick(std::vector<int> fields) {
  return [fields](const std::vector<std::string>& f) {
    std::string s;
    for (int k : fields) s += (s.empty() ? "" : " ") + f[static_cast<std::size_t>(k)];
    return s;
  };
}

// Downward force of the contacts on the base particles; normal parts only if asked.
double base_load(const ContactNetwork<2>& net, bool normal_only = false) {
  double load = 0;
  for (auto c : net.contacts) {
    if (normal_only) c.ft = Vec2::Zero();
    if (net.role[c.a] == Role::base) load += c.force_on_a().dot(net.gravity_direction);
    if (net.role[c.b] == Role::base) load += c.force_on_b().dot(net.gravity_direction);
  }
  return load;
}

}  // namespace

TEST_CASE("LAMMPS local dump: common pair/local layouts are recognised from the ENTRIES header") {
  const auto ref = io::read_lammps_dump<2>(k_atoms, k_pairs, base_is_type_2());
  REQUIRE(ref.network.contacts.size() == 78);
  CHECK(ref.fn_source == io::NormalForceSource::force_column);
  CHECK(ref.local_layout.find("dist force fx fy fz p1 p2 p3 (recognised from 8 columns c_pfc)") !=
        std::string::npos);
  // Same pairs and overlaps as the reference; F_n to `fn_tol` relative.
  auto same_network = [&](const io::LammpsFrame<2>& f, double fn_tol) {
    REQUIRE(f.network.contacts.size() == ref.network.contacts.size());
    for (std::size_t c = 0; c < f.network.contacts.size(); ++c) {
      const auto& x = f.network.contacts[c];
      const auto& r = ref.network.contacts[c];
      REQUIRE(x.a == r.a);
      REQUIRE(x.b == r.b);
      CHECK(x.overlap == r.overlap);  // same dist column, or the same positions
      CHECK(std::abs(x.fn - r.fn) <= fn_tol * r.fn);
    }
  };
  SUBCASE("other compute ids") {
    const auto path = rewrite_pairs("ids.dump", "c_7[1] c_7[2] c_f[1] c_f[2] c_f[3] c_f[4] c_f[5] "
                                    "c_f[6] c_f[7] c_f[8]", pick({0, 1, 2, 3, 4, 5, 6, 7, 8, 9}));
    const auto f = io::read_lammps_dump<2>(k_atoms, path, base_is_type_2());
    same_network(f, 0);
    CHECK(f.local_layout.find("recognised from 8 columns c_f") != std::string::npos);
    CHECK(f.network.contacts[5].ft == ref.network.contacts[5].ft);
  }
  SUBCASE("self-describing names, any order") {
    const auto path = rewrite_pairs("named.dump", "force patom2 patom1 dist fx fy fz",
                                    pick({3, 1, 0, 2, 4, 5, 6}));
    const auto f = io::read_lammps_dump<2>(k_atoms, path, base_is_type_2());
    same_network(f, 0);
    CHECK(f.local_layout.find("named columns") == 0);
  }
  SUBCASE("dist fx fy fz: F_n is the force vector projected on the line of centres") {
    // LAMMPS's documented `compute pair/local dist fx fy fz`, no force column. The vector
    // is along the line of centres to ~1e-16 (17 printed digits), so its projection equals
    // the force column to a few ulps: 1e-13 relative.
    const auto path = rewrite_pairs("dfxyz.dump", "c_pid[1] c_pid[2] c_pfc[1] c_pfc[2] c_pfc[3] "
                                    "c_pfc[4]", pick({0, 1, 2, 4, 5, 6}));
    const auto f = io::read_lammps_dump<2>(k_atoms, path, base_is_type_2());
    same_network(f, 1e-13);
    CHECK(f.fn_source == io::NormalForceSource::force_vector);
    CHECK(f.local_layout.find("compute pair/local dist fx fy fz (recognised") == 0);
    // No p1 p2 p3 here, so no tangential forces (has_tangential says so): the base's
    // normal load is the reference's normal load; friction carries the rest of the
    // weight (measured 2.8 % of T_W).
    CHECK(!f.has_tangential);
    CHECK(ref.has_tangential);
    CHECK(base_load(f.network) == doctest::Approx(base_load(ref.network, true)).epsilon(1e-13));
    CHECK(base_load(ref.network) == doctest::Approx(ref.network.total_weight(Role::bulk)).epsilon(1e-5));
    CHECK(base_load(f.network) < 0.98 * f.network.total_weight(Role::bulk));
  }
  SUBCASE("force fx fy fz: the reading with dist fails its check, the next one is taken") {
    const auto path = rewrite_pairs("ffxyz.dump", "c_pid[1] c_pid[2] c_pfc[1] c_pfc[2] c_pfc[3] "
                                    "c_pfc[4]", pick({0, 1, 3, 4, 5, 6}));
    const auto f = io::read_lammps_dump<2>(k_atoms, path, base_is_type_2());
    // No dist column: overlaps from the 17-digit positions, which the reference's dist
    // matches to 1e-16 m (the first test case).
    REQUIRE(f.network.contacts.size() == ref.network.contacts.size());
    for (std::size_t c = 0; c < f.network.contacts.size(); ++c) {
      CHECK(std::abs(f.network.contacts[c].overlap - ref.network.contacts[c].overlap) <= 1e-16);
      CHECK(f.network.contacts[c].fn == ref.network.contacts[c].fn);
    }
    CHECK(f.local_layout.find("compute pair/local force fx fy fz (recognised") == 0);
  }
  SUBCASE("dist eng fx fy fz: an energy where a force could be is caught by the force vector") {
    // eng = k_n overlap^2 / 2 (the Hookean spring's energy): read as `force`, it disagrees
    // with the vector's normal part, so `dist eng fx fy fz` is taken.
    const auto path = rewrite_pairs(
        "deng.dump", "c_pid[1] c_pid[2] c_pfc[1] c_pfc[2] c_pfc[3] c_pfc[4] c_pfc[5]",
        [](const std::vector<std::string>& v) {
          const double overlap = 0.01 - std::stod(v[2]);  // only for a non-zero value
          std::ostringstream os;
          os.precision(17);
          os << v[0] << " " << v[1] << " " << v[2] << " " << 0.5e5 * overlap * overlap << " "
             << v[4] << " " << v[5] << " " << v[6];
          return os.str();
        });
    const auto f = io::read_lammps_dump<2>(k_atoms, path, base_is_type_2());
    same_network(f, 1e-13);
    CHECK(f.local_layout.find("compute pair/local dist eng fx fy fz (recognised") == 0);
  }
}

TEST_CASE("LAMMPS local dump: a plain LAMMPS dump (%g, index column, dist fx fy fz) reads as is") {
  // tests/data/lammps/in.settle2d_plain: the same run as in.settle2d, dumped with LAMMPS's
  // defaults. Nothing but the base type is said.
  const std::string atoms = GRAINLINE_TEST_DATA_DIR "/lammps/plain_atoms.dump";
  const std::string pairs = GRAINLINE_TEST_DATA_DIR "/lammps/plain_pairs.dump";
  const auto f = io::read_lammps_dump<2>(atoms, pairs, base_is_type_2());
  const auto ref = io::read_lammps_dump<2>(k_atoms, k_pairs, base_is_type_2());
  CHECK(f.timestep == 160000);
  CHECK(f.fn_source == io::NormalForceSource::force_vector);
  CHECK(f.local_layout.find("compute pair/local dist fx fy fz (recognised from 4 columns c_1)") ==
        0);
  // The run is deterministic, so it is the 17-digit run's final frame to 6 digits: the
  // same contacts (filtered on the 6-digit dist: the smallest overlap, 3.3e-8 m, is 7
  // units of its last digit), F_n to the rounding of 6-digit fx, fy plus normals from
  // 6-digit positions (1e-7 m over 0.01 m): 1e-4 relative bounds both.
  REQUIRE(f.network.contacts.size() == ref.network.contacts.size());
  for (std::size_t c = 0; c < f.network.contacts.size(); ++c) {
    const auto& x = f.network.contacts[c];
    const auto& r = ref.network.contacts[c];
    REQUIRE(f.ids[static_cast<std::size_t>(x.a)] == ref.ids[static_cast<std::size_t>(r.a)]);
    REQUIRE(f.ids[static_cast<std::size_t>(x.b)] == ref.ids[static_cast<std::size_t>(r.b)]);
    CHECK(std::abs(x.fn - r.fn) <= 1e-4 * r.fn);
  }
  CHECK(base_load(f.network) == doctest::Approx(base_load(ref.network, true)).epsilon(1e-4));
  auto by_force = base_is_type_2();
  by_force.filter = io::PairFilter::force;  // non-zero force vector
  CHECK(io::read_lammps_dump<2>(atoms, pairs, by_force).network.contacts.size() ==
        f.network.contacts.size());
}

TEST_CASE("LAMMPS local dump: what cannot be computed is refused, naming the column or option") {
  const std::size_t head = last_line(read_lines(k_pairs), "ITEM: ENTRIES");
  // Only the distance: `compute pfc all pair/local dist`, dumped as the bare c_pfc.
  const auto dist_only = rewrite_pairs("dist_only.dump", "c_pid[1] c_pid[2] c_pfc", pick({0, 1, 2}));
  auto opt = base_is_type_2();
  auto msg = error_of([&] { io::read_lammps_dump<2>(k_atoms, dist_only, opt); });
  CHECK(msg.find(where(dist_only, head, 1) + "cannot tell the columns of 'ITEM: ENTRIES c_pid[1] "
                 "c_pid[2] c_pfc': 1 columns of c_pfc match no common pair/local layout") == 0);
  CHECK(msg.find("LammpsReadOptions::pair_local_keywords") != std::string::npos);
  opt.pair_local_keywords = "dist";
  msg = error_of([&] { io::read_lammps_dump<2>(k_atoms, dist_only, opt); });
  CHECK(msg.find(dist_only + ": the local dump has no normal force: no 'force' column and no "
                 "force vector (fx fy) among its columns (c_pid[1] c_pid[2] c_pfc;") == 0);
  CHECK(msg.find("or set LammpsReadOptions::normal_stiffness") != std::string::npos);
  // Asked for: F_n = k_n overlap. At rest that is the dumped force to 1e-4 (first test
  // case), so the base's normal load is the dumped one's to 1e-4.
  opt.normal_stiffness = 1e5;
  const auto est = io::read_lammps_dump<2>(k_atoms, dist_only, opt);
  CHECK(est.fn_source == io::NormalForceSource::stiffness);
  CHECK(est.network.contacts.size() == 78);
  const auto ref = io::read_lammps_dump<2>(k_atoms, k_pairs, base_is_type_2());
  CHECK(base_load(est.network) == doctest::Approx(base_load(ref.network, true)).epsilon(1e-4));
  // A stiffness and a dumped force: which one to believe would be a guess.
  auto both = base_is_type_2();
  both.normal_stiffness = 1e5;
  CHECK(error_of([&] { io::read_lammps_dump<2>(k_atoms, k_pairs, both); })
            .find("the local dump has the normal force (c_pfc[2]) and normal_stiffness is set "
                  "too") != std::string::npos);
  // Keywords that do not fit the columns.
  auto wrong = base_is_type_2();
  wrong.pair_local_keywords = "dist force";
  CHECK(error_of([&] { io::read_lammps_dump<2>(k_atoms, k_pairs, wrong); })
            .find("pair_local_keywords 'dist force' has 2 keywords, the dump 8 columns of c_pfc") !=
        std::string::npos);
  wrong.pair_local_keywords = "dist force fx fy fz p1 p2 torque";
  CHECK(error_of([&] { io::read_lammps_dump<2>(k_atoms, k_pairs, wrong); })
            .find("'torque' is not a compute pair/local keyword") != std::string::npos);
  wrong.local = io::LammpsLocalColumns{};
  wrong.pair_local_keywords = "dist";
  CHECK(error_of([&] { io::read_lammps_dump<2>(k_atoms, k_pairs, wrong); })
            .find("set either LammpsReadOptions::local or pair_local_keywords") != std::string::npos);
  // No atom-id columns.
  const auto no_ids = rewrite_pairs("no_ids.dump", "c_pfc[1] c_pfc[2] c_pfc[3] c_pfc[4]",
                                    pick({2, 3, 4, 5}));
  CHECK(error_of([&] { io::read_lammps_dump<2>(k_atoms, no_ids, base_is_type_2()); })
            .find("no atom-id columns (patom1 patom2, or c_P[1] c_P[2] of compute "
                  "property/local)") != std::string::npos);
  // Four values in an order no common layout has (fx and fy swapped): every reading
  // fails its cross-check, and the message lists what each one hit.
  const auto swapped = rewrite_pairs("swapped.dump", "c_pid[1] c_pid[2] c_pfc[1] c_pfc[2] c_pfc[3] "
                                     "c_pfc[4]", pick({0, 1, 2, 5, 4, 6}));
  msg = error_of([&] { io::read_lammps_dump<2>(k_atoms, swapped, base_is_type_2()); });
  CHECK(msg.find(where(swapped, head, 1) + "no common compute pair/local layout fits") == 0);
  CHECK(msg.find("compute pair/local dist fx fy fz (recognised from 4 columns c_pfc)") !=
        std::string::npos);
  CHECK(msg.find("compute pair/local force fx fy fz (recognised from 4 columns c_pfc)") !=
        std::string::npos);
  CHECK(msg.find("is not along their line of centres") != std::string::npos);
  // ... and with the right keywords it reads.
  auto said = base_is_type_2();
  said.pair_local_keywords = "dist fy fx fz";
  CHECK(io::read_lammps_dump<2>(k_atoms, swapped, said).network.contacts.size() == 78);
}

TEST_CASE("LAMMPS dump: any frame by index or timestep, and every frame in order") {
  io::LammpsDump<2> dump(k_atoms, k_pairs, base_is_type_2());
  REQUIRE(dump.size() == 5);
  CHECK(dump.timesteps() == std::vector<std::int64_t>{0, 40000, 80000, 120000, 160000});
  // Every frame's local dump is its own: the pairs equal geometric detection on that
  // frame's positions (a frame read against another's positions fails the dist check).
  std::vector<std::int64_t> seen;
  dump.for_each([&](io::LammpsFrame<2>&& f) {
    CHECK(f.index == seen.size());
    seen.push_back(f.timestep);
    auto g = f.network;
    ContactDetection det;
    det.boundary_pairs = false;
    detect_contacts(g, det);
    REQUIRE(g.contacts.size() == f.network.contacts.size());
    for (std::size_t c = 0; c < g.contacts.size(); ++c) {
      CHECK(g.contacts[c].a == f.network.contacts[c].a);
      CHECK(g.contacts[c].b == f.network.contacts[c].b);
    }
  });
  CHECK(seen == dump.timesteps());
  const auto by_index = dump.frame(2), by_step = dump.at_timestep(80000);
  CHECK(by_index.timestep == 80000);
  CHECK(by_index.network.position == by_step.network.position);
  CHECK(by_index.network.contacts.size() == by_step.network.contacts.size());
  CHECK(!by_index.network.contacts.empty());
  auto opt = base_is_type_2();
  opt.frame = 1;
  CHECK(io::read_lammps_dump<2>(k_atoms, k_pairs, opt).timestep == 40000);
  opt.frame = 9;
  CHECK(error_of([&] { io::read_lammps_dump<2>(k_atoms, opt); })
            .find("frame 9 asked for, the dump has 5 frames (0 to 4)") != std::string::npos);
  opt.timestep = 40000;
  CHECK(error_of([&] { io::read_lammps_dump<2>(k_atoms, opt); })
            .find("set LammpsReadOptions::frame or timestep, not both") != std::string::npos);
  // A local dump with fewer frames is matched by timestep.
  const auto pl = read_lines(k_pairs);
  std::size_t cut = 0;
  for (std::size_t i = 0, seen_steps = 0; i < pl.size(); ++i)
    if (pl[i] == "ITEM: TIMESTEP" && ++seen_steps == 4) cut = i;
  const auto tail = write_lines("tail_pairs.dump", std::vector<std::string>(
                                    pl.begin() + static_cast<std::ptrdiff_t>(cut), pl.end()));
  io::LammpsDump<2> partial(k_atoms, tail, base_is_type_2());
  CHECK(partial.frame(4).network.contacts.size() == 78);
  CHECK(partial.frame(3).timestep == 120000);
  CHECK(error_of([&] { partial.frame(1); }).find("no frame at timestep 40000") != std::string::npos);
}
