#pragma once
// Umbrella header: everything grainline offers.
#include "grainline/core/constants.hpp"
#include "grainline/core/error.hpp"
#include "grainline/core/rng.hpp"
#include "grainline/core/role.hpp"
#include "grainline/core/vec.hpp"
#include "grainline/neighbor/kdtree.hpp"
#include "grainline/analysis/contact_network.hpp"
#include "grainline/analysis/gravity_frame.hpp"
#include "grainline/analysis/random_walk.hpp"
#include "grainline/analysis/profiles.hpp"
#include "grainline/analysis/drift_diffusion.hpp"
