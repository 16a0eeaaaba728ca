// A 2D silo of the paper (Supp. Note 2): grains rained from an (W_s - 2) x 100 d_p region
// into a silo of width W_s (20 or 40 d_p) with rough, smooth frictional or smooth
// frictionless walls on a rough base, filled to about 12 widths, until at rest. Writes the
// packing with its contacts and forces (CSV, VTK) and its metrics (fill height, packing
// fraction, coordination, times, throughput).
//
//   silo_2d --walls rough --width 20 --out out/silo_2d       # ~4 900 grains
//   silo_2d --walls smooth_frictionless --fill 4             # a quicker, shallower silo
#include "scene_run.hpp"

int main(int argc, char** argv) {
  return scene_run::silo_program<2>(
      argc, argv,
      {20, 0, 12, "out/silo_2d", "Fill a 2D silo (rough, smooth frictional or frictionless walls) and write the packing and its metrics"});
}
