#pragma once
// Umbrella header: everything grainline offers.
#include "grainline/core/constants.hpp"
#include "grainline/core/error.hpp"
#include "grainline/core/rng.hpp"
#include "grainline/core/role.hpp"
#include "grainline/core/vec.hpp"
#include "grainline/neighbor/kdtree.hpp"
#include "grainline/analysis/contact_network.hpp"
#include "grainline/analysis/contact_detection.hpp"
#include "grainline/analysis/r_vector.hpp"
#include "grainline/analysis/field.hpp"
#include "grainline/analysis/displacement.hpp"
#include "grainline/analysis/streamline.hpp"
