#pragma once
#include <cstdint>
#include <string_view>

namespace grainline {

/// What a particle is in a packing. Base and wall particles are held fixed by the engine
/// and are the boundary particles of the analysis (SPEC §4, §6): the random walk is
/// absorbed on them and their loads are the base-stress and wall-load profiles.
enum class Role : std::uint8_t { bulk = 0, base = 1, wall = 2 };

inline constexpr bool is_boundary(Role r) { return r != Role::bulk; }

/// False for a byte that is none of the roles (a damaged or crafted file).
inline constexpr bool valid_role(Role r) { return r == Role::bulk || r == Role::base || r == Role::wall; }

inline constexpr std::string_view to_string(Role r) {
  switch (r) {
    case Role::bulk: return "bulk";
    case Role::base: return "base";
    case Role::wall: return "wall";
  }
  return "?";
}

}  // namespace grainline
