#pragma once
// Reading back what the CSV writers wrote, for tests: rows of comma-separated cells (no
// quoting: the writers' numeric tables have none) and a cell as a number.
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

namespace test_csv {

inline std::vector<std::vector<std::string>> parse_csv(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream is(text);
  for (std::string line; std::getline(is, line);) {
    std::vector<std::string> cells;
    std::istringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) cells.push_back(c);
    rows.push_back(cells);
  }
  return rows;
}

inline double num(const std::string& s) { return std::strtod(s.c_str(), nullptr); }

}  // namespace test_csv
