#pragma once
// What makes a finished pour a failure, for every program that pours (scene_run.hpp,
// quickstart, paper): grains lost from a domain that should hold them.
#include <cstdint>

#include "grainline/core/error.hpp"

namespace scene_run {

using grainline::fail;

/// What a scene's domain is built to hold. A pile's base is finite: grains that bounce
/// off it leave and are counted (the default 3D pile of 3000 loses ~18 %, docs/deposition.md;
/// 2D piles about one grain in 1500). A silo's walls and base hold every grain: there is
/// no gap a grain of 0.8 d_p fits through, and grains start at rest below the walls' top.
enum class Holds { pile, silo };

/// The rule for grains lost from the domain (LAMMPS stops on lost atoms by default; a pour
/// that lost its grains is not a settled packing, whatever its kinetic energy says): a
/// pile fails when more than half of the poured grains left the domain, or none rests; a
/// silo when more than one grain in a thousand left (a silo that loses grains leaks: they
/// fell through the base; the allowance is for a rare grain kicked out over the top), or
/// none rests. Throws grainline::Error naming the counts.
inline void check_kept(Holds holds, std::uint64_t poured, std::uint64_t lost, std::uint64_t resting) {
  const bool failed = resting == 0 || (holds == Holds::silo ? 1000 * lost > poured : 2 * lost > poured);
  if (!failed) return;
  fail(lost, " of ", poured, " poured grains left the domain and ", resting, " rest: ",
       holds == Holds::silo ? "a silo's walls and base must hold its grains (more than 1 in 1000 lost: they fell "
                              "through the base or the walls; contact stiffness too low, or the scene is broken)"
                            : "a pile that lost more than half of its grains is not a pile (base too small or too "
                              "large to build, or contact stiffness so low that grains fall through the base)");
}

}  // namespace scene_run
