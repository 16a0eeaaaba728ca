// CSV and VTK output: documented columns, values that read back exactly.
#include <doctest/doctest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "grainline/analysis/contact_detection.hpp"
#include "grainline/analysis/field.hpp"
#include "grainline/analysis/r_vector.hpp"
#include "grainline/analysis/streamline.hpp"
#include "grainline/io/csv.hpp"
#include "grainline/io/vtk.hpp"
#include "../support/csv_rows.hpp"

using namespace grainline;
using namespace grainline::analysis;

namespace {
using test_csv::num;
using test_csv::parse_csv;

ContactNetwork<2> small_network() {
  // Two grains on a base sphere and a floor plane.
  ContactNetwork<2> net;
  const std::vector<Vec2> x = {{0, 0}, {0.0, 0.0099}, {0.0099, 0.0001}};
  const std::vector<Role> role = {Role::base, Role::bulk, Role::bulk};
  for (int i = 0; i < 3; ++i) {
    net.position.push_back(x[i]);
    net.radius.push_back(0.005);
    net.weight.push_back(1e-2);
    net.role.push_back(role[i]);
    net.order.push_back(i + 1);
  }
  net.planes.push_back({Vec2(0, -0.00499), Vec2(0, 1), 0.5, Role::base});
  ContactDetection opt;
  opt.normal_stiffness = 1e5;
  detect_contacts(net, opt);
  return net;
}
}  // namespace

TEST_CASE("CSV: a field writes one row per cell with the documented columns") {
  Field<Cartesian<2>> f(Grid<2>::covering({0, 0}, {1.9, 0.9}, {1.0, 1.0}));
  f.add(Vec2(0.5, 0.5), Vec2(1, -2));
  f.add(Vec2(0.5, 0.5), Vec2(0.1, -0.3));
  f.end_realization();
  f.add(Vec2(0.5, 0.5), Vec2(2, 2));
  f.end_realization();
  std::ostringstream os;
  io::write_field_csv(os, f);
  const auto rows = parse_csv(os.str());
  REQUIRE(rows.size() == 3);  // header + 2 cells
  const std::vector<std::string> header = {
      "i", "j", "x", "y", "count", "weight", "mean_x", "mean_y", "var_x", "var_y",
      "stderr_x", "stderr_y", "realizations", "real_stderr_x", "real_stderr_y"};
  CHECK(rows[0] == header);
  // Shortest round-trip numbers: the values read back bit for bit.
  const auto s = f.stats(0);
  CHECK(rows[1][0] == "0");
  CHECK(num(rows[1][2]) == 0.5);
  CHECK(rows[1][4] == "3");
  CHECK(num(rows[1][6]) == s.mean.x());
  CHECK(num(rows[1][9]) == s.variance.y());
  CHECK(num(rows[1][11]) == s.std_error.y());
  CHECK(rows[1][12] == "2");
  CHECK(num(rows[1][13]) == s.realization_std_error.x());
  CHECK(rows[2][4] == "0");  // the empty cell is written too, its statistics nan
  CHECK(rows[2][6] == "nan");
  // Other coordinates name their axes; scalar fields have unsuffixed statistics.
  std::ostringstream ax, sc;
  io::write_field_csv(ax, Field<Axisymmetric>(Grid<2>::covering({0, 0}, {1, 1}, {1.0, 1.0})));
  CHECK(parse_csv(ax.str())[0][2] == "r");
  CHECK(parse_csv(ax.str())[0][7] == "mean_z");
  io::write_field_csv(sc, ScalarField<Cartesian<2>>(Grid<2>::covering({0, 0}, {1, 1}, {1.0, 1.0})));
  CHECK(parse_csv(sc.str())[0][6] == "mean");
  CHECK(parse_csv(sc.str())[0].size() == 11);
  CHECK_THROWS_WITH_AS(io::write_field_csv("/nonexistent-dir/f.csv", f),
                       doctest::Contains("cannot write '/nonexistent-dir/f.csv'"), Error);
}

TEST_CASE("CSV: streamlines write one row per point with the line's stop reason") {
  const auto grid = Grid<2>::covering({0, 0}, {0.999, 0.999}, Vec2::Constant(0.1));
  const GridSampler<2> s(grid, std::vector<Vec2>(grid.size(), Vec2(0, -1)),
                         std::vector<std::uint8_t>(grid.size(), 1));
  const std::vector<Vec2> seeds = {{0.3, 0.9}, {0.6, 0.5}};
  TraceOptions opt;
  opt.max_length = 0.3;
  const auto set = trace_streamlines<2>(s, std::span<const Vec2>(seeds), opt);
  std::ostringstream os;
  io::write_streamlines_csv(os, set);
  const auto rows = parse_csv(os.str());
  CHECK(rows[0] == std::vector<std::string>{"line", "point", "x", "y", "s", "reason"});
  REQUIRE(rows.size() == 1 + set.lines[0].points.size() + set.lines[1].points.size());
  CHECK(rows[1][0] == "0");
  CHECK(rows[1][5] == "max_length");
  CHECK(rows.back()[0] == "1");
  // s of the last point = the line's length (a straight line: chord sums = arc length).
  CHECK(num(rows.back()[4]) == doctest::Approx(0.3).epsilon(1e-12));
  CHECK(num(rows.back()[3]) == doctest::Approx(0.2).epsilon(1e-12));
  // The same to a file, with the axes named (r, z here): the file holds the same rows.
  const std::string path = GRAINLINE_TEST_TMP_DIR "/lines.csv";
  io::write_streamlines_csv(path, set, {"r", "z"});
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  const auto file_rows = parse_csv(text.str());
  CHECK(file_rows[0][2] == "r");
  CHECK(file_rows.size() == rows.size());
  CHECK(file_rows.back() == rows.back());
}

TEST_CASE("CSV and VTK: particles with R, contacts as lines") {
  const auto net = small_network();
  REQUIRE(net.contacts.size() == 3);  // 0-1, 0-2 and 0 on the floor (1 and 2 do not touch)
  const auto R = contact_vectors(net);
  std::ostringstream csv;
  io::write_particles_csv(csv, net, &R);
  const auto rows = parse_csv(csv.str());
  CHECK(rows[0] == std::vector<std::string>{"index", "id", "role", "radius", "weight",
                                            "layering", "x", "y", "R_x", "R_y", "counted"});
  REQUIRE(rows.size() == 4);
  CHECK(rows[1][2] == "base");
  CHECK(num(rows[2][5]) == doctest::Approx(2.0 / 3).epsilon(1e-15));  // order 2 of 3
  CHECK(num(rows[2][9]) == R.r[1].y());
  CHECK(rows[2][10] == "1");

  std::ostringstream pv;
  io::write_particles_vtk(pv, net, &R);
  const std::string p = pv.str();
  CHECK(p.rfind("# vtk DataFile Version 3.0\n", 0) == 0);
  CHECK(p.find("POINTS 3 double\n") != std::string::npos);
  CHECK(p.find("VERTICES 3 6\n") != std::string::npos);
  CHECK(p.find("POINT_DATA 3\n") != std::string::npos);
  CHECK(p.find("VECTORS R double\n") != std::string::npos);

  std::ostringstream cv;
  io::write_contacts_vtk(cv, net);
  // Points: 3 centres + 1 plane contact point; lines 0-1, 0-2, 0-3 (3 = the floor point).
  std::istringstream is(cv.str());
  std::string line;
  std::vector<std::string> all;
  while (std::getline(is, line)) all.push_back(line);
  const auto at = [&](const std::string& key) {
    for (std::size_t i = 0; i < all.size(); ++i)
      if (all[i].rfind(key, 0) == 0) return i;
    FAIL("missing " << key);
    return std::size_t{0};
  };
  CHECK(all[at("POINTS")] == "POINTS 4 double");
  // The floor contact point: 0.005 - overlap below the centre of particle 0 = on the plane.
  std::istringstream fp(all[at("POINTS") + 4]);
  double px, py, pz;
  fp >> px >> py >> pz;
  CHECK(py == doctest::Approx(-0.00499).epsilon(1e-12));
  const std::size_t lines_at = at("LINES");
  CHECK(all[lines_at] == "LINES 3 9");
  CHECK(all[lines_at + 1] == "2 0 1");
  CHECK(all[lines_at + 2] == "2 0 2");
  CHECK(all[lines_at + 3] == "2 0 3");
  CHECK(all[at("CELL_DATA")] == "CELL_DATA 3");
}
