#pragma once
// Observers for Simulation::add_observer, in one place (observers/): what watches a run
// from outside the step loop. The loop calls them every k steps; none reaches into it.
//   observers/progress.hpp   progress_reporter: a progress line every few wall seconds
//   observers/snapshots.hpp  SnapshotRecorder: a snapshot every Delta t (displacements, layering)
#include "grainline/observers/progress.hpp"
#include "grainline/observers/snapshots.hpp"
