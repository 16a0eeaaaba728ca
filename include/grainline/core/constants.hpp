#pragma once
// The paper's material in SI units (SPEC §2). Defaults, not constraints: every function
// that uses one takes it as a parameter.
#include <numbers>

namespace grainline {

inline constexpr double k_pi = std::numbers::pi;
inline constexpr double k_standard_gravity = 9.81;   // m/s^2
inline constexpr double k_paper_diameter = 0.01;     // d_p, m
inline constexpr double k_paper_density = 2500.0;    // glass, kg/m^3 (SPEC §2 reading)

/// Mass of a sphere (also used for the paper's 2D "spheres in a plane").
inline constexpr double sphere_mass(double radius, double density) {
  return density * 4.0 / 3.0 * k_pi * radius * radius * radius;
}

}  // namespace grainline
