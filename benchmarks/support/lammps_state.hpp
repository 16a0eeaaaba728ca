#pragma once
// Reads the initial states of the LAMMPS side-by-side scenes (a `write_dump` of the 2D pile
// or the `read_data` file of the 3D box) into a grainline Simulation, so both codes start
// from the same bits. Minimal on purpose: the library's own reader (io/lammps_dump.hpp)
// is for analysis of packings; this loads exactly the two benchmark formats.
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "grainline/core/error.hpp"
#include "grainline/core/vec.hpp"

namespace grainline::bench {

struct LammpsAtom {
  long id = 0;
  int type = 1;
  double radius = 0, density = 2500;
  double x[3] = {0, 0, 0}, v[3] = {0, 0, 0}, w[3] = {0, 0, 0};
};

struct LammpsState {
  std::vector<LammpsAtom> atoms;
  double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
};

/// `write_dump ... custom id type radius x y vx vy omegaz` (any column order; z, vz taken
/// if present).
inline LammpsState read_lammps_dump(const std::string& path) {
  std::ifstream is(path);
  require(bool(is), "cannot open LAMMPS dump '", path, "'");
  LammpsState s;
  std::string line;
  long n = -1;
  while (std::getline(is, line)) {
    if (line.rfind("ITEM: NUMBER OF ATOMS", 0) == 0) {
      std::getline(is, line);
      n = std::stol(line);
    } else if (line.rfind("ITEM: BOX BOUNDS", 0) == 0) {
      for (int k = 0; k < 3; ++k) {
        std::getline(is, line);
        std::istringstream ls(line);
        ls >> s.lo[k] >> s.hi[k];
      }
    } else if (line.rfind("ITEM: ATOMS", 0) == 0) {
      std::istringstream hs(line.substr(11));
      std::vector<std::string> cols;
      for (std::string c; hs >> c;) cols.push_back(c);
      require(n >= 0, "'", path, "': ATOMS before NUMBER OF ATOMS");
      for (long a = 0; a < n; ++a) {
        require(bool(std::getline(is, line)), "'", path, "' ends after ", a, " of ", n, " atoms");
        std::istringstream ls(line);
        LammpsAtom at;
        for (const auto& c : cols) {
          double val;
          require(bool(ls >> val), "'", path, "': bad value in column ", c, " of atom line ", a + 1);
          if (c == "id") at.id = static_cast<long>(val);
          else if (c == "type") at.type = static_cast<int>(val);
          else if (c == "radius") at.radius = val;
          else if (c == "diameter") at.radius = 0.5 * val;
          else if (c == "x") at.x[0] = val;
          else if (c == "y") at.x[1] = val;
          else if (c == "z") at.x[2] = val;
          else if (c == "vx") at.v[0] = val;
          else if (c == "vy") at.v[1] = val;
          else if (c == "vz") at.v[2] = val;
          else if (c == "omegax") at.w[0] = val;
          else if (c == "omegay") at.w[1] = val;
          else if (c == "omegaz") at.w[2] = val;
        }
        s.atoms.push_back(at);
      }
    }
  }
  require(!s.atoms.empty(), "'", path, "' holds no atoms");
  return s;
}

/// `read_data` file with `Atoms` lines "id type diameter density x y z" and `Velocities`
/// lines "id vx vy vz wx wy wz" (the format make_box3d.py writes).
inline LammpsState read_lammps_data(const std::string& path) {
  std::ifstream is(path);
  require(bool(is), "cannot open LAMMPS data file '", path, "'");
  LammpsState s;
  std::string line;
  std::map<long, std::size_t> index;
  auto next_data = [&](std::string& l) {
    while (std::getline(is, l))
      if (l.find_first_not_of(" \t\r") != std::string::npos) return true;
    return false;
  };
  long natoms = 0;
  while (std::getline(is, line)) {
    std::istringstream ls(line);
    if (line.find("atoms") != std::string::npos && line.find("types") == std::string::npos) ls >> natoms;
    for (int k = 0; k < 3; ++k) {
      const char* key[] = {"xlo", "ylo", "zlo"};
      if (line.find(key[k]) != std::string::npos) {
        std::istringstream b(line);
        b >> s.lo[k] >> s.hi[k];
      }
    }
    if (line.rfind("Atoms", 0) == 0) {
      for (long a = 0; a < natoms; ++a) {
        require(next_data(line), "'", path, "' ends inside Atoms");
        std::istringstream al(line);
        LammpsAtom at;
        double dia;
        require(bool(al >> at.id >> at.type >> dia >> at.density >> at.x[0] >> at.x[1] >> at.x[2]), "'", path,
                "': bad Atoms line: ", line);
        at.radius = 0.5 * dia;
        index[at.id] = s.atoms.size();
        s.atoms.push_back(at);
      }
    } else if (line.rfind("Velocities", 0) == 0) {
      for (long a = 0; a < natoms; ++a) {
        require(next_data(line), "'", path, "' ends inside Velocities");
        std::istringstream vl(line);
        long id;
        double v[6];
        require(bool(vl >> id >> v[0] >> v[1] >> v[2] >> v[3] >> v[4] >> v[5]), "'", path, "': bad Velocities line");
        auto& at = s.atoms.at(index.at(id));
        for (int k = 0; k < 3; ++k) {
          at.v[k] = v[k];
          at.w[k] = v[3 + k];
        }
      }
    }
  }
  require(!s.atoms.empty(), "'", path, "' holds no atoms");
  return s;
}

}  // namespace grainline::bench
