// A small 3D silo of the paper (Supp. Note 2): spheres rained into a box silo of W_s x
// depth with rough (fixed d_p spheres), smooth frictional or smooth frictionless walls on a
// rough base, until at rest. Writes the packing with its contacts and forces (CSV, VTK) and
// its metrics (fill height, packing fraction, coordination, times, throughput). The
// default is a few thousand spheres (minutes); the paper's size is --width 20 --depth 25
// --fill 12 (~66 000 spheres).
//
//   silo_3d --walls rough --out out/silo_3d
//   silo_3d --walls smooth_frictionless --width 20 --depth 25 --fill 12
#include "scene_run.hpp"

int main(int argc, char** argv) {
  return scene_run::silo_program<3>(
      argc, argv,
      {10, 10, 3, "out/silo_3d", "Fill a small 3D silo (rough, smooth frictional or frictionless walls) and write the packing and its metrics"});
}
