// Contacts CSV: one row per contact with the documented columns; values read back exactly.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "grainline/io/csv.hpp"
#include "../support/csv_rows.hpp"

using namespace grainline;
using namespace grainline::analysis;

namespace {
using test_csv::num;
using test_csv::parse_csv;

// Grain 1 rests on grain 0 (pair contact, normal from 1 down to 0), grain 2 lies on the
// floor plane (plane contact). Forces are made up but distinct so each can be checked.
ContactNetwork<2> hand_made() {
  ContactNetwork<2> net;
  const std::vector<Vec2> x = {{0, 0.005}, {0, 0.01499}, {0.02, 0.00499}};
  for (int i = 0; i < 3; ++i) {
    net.position.push_back(x[i]);
    net.radius.push_back(0.005);
    net.weight.push_back(1e-2);
    net.role.push_back(i == 0 ? Role::base : Role::bulk);
    net.order.push_back(i);
  }
  net.planes.push_back({Vec2(0, 0), Vec2(0, 1), 0.5, Role::base});
  NetworkContact<2> pair;
  pair.a = 1;
  pair.b = 0;
  pair.normal = Vec2(0, -1);
  pair.overlap = 1e-5;
  pair.fn = 0.75;
  pair.ft = Vec2(0.125, 0);
  NetworkContact<2> plane;
  plane.a = 2;
  plane.b = NetworkContact<2>::plane_code(0);
  plane.normal = Vec2(0, -1);
  plane.overlap = 1e-5;
  plane.fn = 0.3;
  plane.ft = Vec2(-0.0625, 0);
  net.contacts = {pair, plane};
  return net;
}
}  // namespace

TEST_CASE("contacts CSV: header, one row per contact, pair and plane rows read back exactly") {
  const auto net = hand_made();
  const auto path = (std::filesystem::temp_directory_path() / "grainline_test_contacts.csv").string();
  io::write_contacts_csv(path, net);
  std::ifstream is(path);
  std::stringstream text;
  text << is.rdbuf();
  const auto rows = parse_csv(text.str());
  REQUIRE(rows.size() == 1 + net.contacts.size());
  const std::vector<std::string> header = {"contact", "a",   "b",      "plane", "kind", "p_x", "p_y",
                                           "n_x",     "n_y", "overlap", "fn",   "ft_x", "ft_y"};
  CHECK(rows[0] == header);
  for (std::size_t r = 1; r < rows.size(); ++r) CHECK(rows[r].size() == header.size());

  // Pair row: indices, kind, and the numbers exactly (shortest round-trip text).
  const auto& p = rows[1];
  CHECK(p[1] == "1");
  CHECK(p[2] == "0");
  CHECK(p[3] == "-1");
  CHECK(p[4] == "pair");
  CHECK(num(p[10]) == 0.75);
  CHECK(num(p[11]) == 0.125);
  CHECK(num(p[9]) == 1e-5);
  // Contact point halfway into the overlap below grain 1: y = 0.01499 - (0.005 - 0.5e-5).
  // Relative 1e-12: the writer computes it in floating point, so allow a few roundings.
  CHECK(num(p[6]) == doctest::Approx(0.01499 - 0.005 + 0.5e-5).epsilon(1e-12));

  // Plane row: b = -1, plane index 0, contact point on the plane face (y = 0).
  const auto& q = rows[2];
  CHECK(q[2] == "-1");
  CHECK(q[3] == "0");
  CHECK(q[4] == "plane");
  CHECK(num(q[10]) == 0.3);
  CHECK(num(q[11]) == -0.0625);
  CHECK(std::abs(num(q[6])) < 1e-15);
  std::filesystem::remove(path);
}

TEST_CASE("contacts CSV: an inconsistent network is refused with a message, not written") {
  auto net = hand_made();
  net.contacts[0].b = 7;  // no such particle
  std::ostringstream os;
  CHECK_THROWS_WITH_AS(io::write_contacts_csv(os, net), doctest::Contains("refers to particle 7"), Error);
}
