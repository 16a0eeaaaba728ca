#pragma once
// Ensembles over MPI ranks (mpirun -np N): realization k runs on rank k mod N (threads
// within a rank as in run_ensemble), seeded from (seed, k) only; rank 0 receives every
// realization's result as named records (io/archive.hpp) and merges them in realization
// order, so the merged ensemble has the same bits as a serial run, whatever the number of
// ranks and the order in which they finish. With a RealizationStore each rank also writes
// its realizations as they finish and skips those present (realization_store.hpp).
//
// Only programs that link MPI (CMake: MPI::MPI_CXX) include this header; the rest of
// grainline never sees MPI.
#if !__has_include(<mpi.h>)
#error "grainline/deposition/mpi_ensemble.hpp needs MPI: install libopenmpi-dev and link MPI::MPI_CXX (find_package(MPI COMPONENTS CXX)), or run ensembles on one process with deposition/ensemble.hpp"
#endif
// The C API only: the deprecated C++ bindings (OpenMPI's, MPICH's) warn and are not used.
#ifndef OMPI_SKIP_MPICXX
#define OMPI_SKIP_MPICXX 1
#endif
#ifndef MPICH_SKIP_MPICXX
#define MPICH_SKIP_MPICXX 1
#endif
#include <mpi.h>

#include <cstdint>
#include <cstdio>
#include <exception>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "grainline/core/error.hpp"
#include "grainline/deposition/ensemble.hpp"
#include "grainline/deposition/realization_store.hpp"
#include "grainline/io/archive.hpp"

namespace grainline::deposition::mpi {

/// MPI for the life of a program: initialises it unless someone already has, finalises
/// it only if it initialised it. Threads of a rank never call MPI (FUNNELED).
class Environment {
 public:
  Environment(int& argc, char**& argv) {
    int ready = 0;
    MPI_Initialized(&ready);
    if (!ready) {
      int provided = 0;
      MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
      owner_ = true;
    }
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  Environment(const Environment&) = delete;
  Environment& operator=(const Environment&) = delete;
  ~Environment() {
    int done = 0;
    MPI_Finalized(&done);
    if (owner_ && !done) MPI_Finalize();
  }
  int rank() const { return rank_; }
  int size() const { return size_; }
  bool root() const { return rank_ == 0; }

 private:
  bool owner_ = false;
  int rank_ = 0, size_ = 1;
};

namespace detail {
inline void check(int rc, const char* call) {
  if (rc != MPI_SUCCESS) {
    char msg[MPI_MAX_ERROR_STRING];
    int len = 0;
    MPI_Error_string(rc, msg, &len);
    fail("MPI: ", call, " failed: ", std::string(msg, static_cast<std::size_t>(len)));
  }
}
// Sizes above 2^31 - 1 bytes do not fit one MPI message count; one realization's result is
// O(cells) (a few MB), so a larger one means a misconfigured grid.
inline int message_size(std::size_t n) {
  require(n <= static_cast<std::size_t>(std::numeric_limits<int>::max()), "run_ensemble (MPI): a result of ", n,
          " bytes does not fit one message; use coarser field cells");
  return static_cast<int>(n);
}
}  // namespace detail

/// Runs realizations 0 .. count-1 over the ranks of `comm` and returns, on rank 0, all of
/// them merged in realization order into a copy of `empty` (nullopt on the other ranks).
/// f(k, seed_k) returns one realization's result (anything with merge() and archive(),
/// e.g. a PileEnsemble holding one pile). opt.threads threads per rank; opt.progress is
/// called on each rank for its own share. `store` (optional) makes the run resumable: see
/// run_share. An error on any rank is printed with its rank and aborts the job (the
/// realizations already stored are kept).
template <class A, class F>
std::optional<A> run_ensemble(std::size_t count, F&& f, const A& empty, const EnsembleOptions& opt = {},
                              const RealizationStore* store = nullptr, MPI_Comm comm = MPI_COMM_WORLD,
                              ShareCounts* counts = nullptr) {
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  try {
    const Share share{static_cast<std::size_t>(rank), static_cast<std::size_t>(size)};
    auto mine = run_share(count, f, empty, store, opt, share, counts);
    if (rank != 0) {
      // In increasing k, which is the order rank 0 asks for them: no deadlock.
      for (auto& [k, a] : mine) {
        const auto bytes = io::archive_bytes(a);
        detail::check(MPI_Send(bytes.data(), detail::message_size(bytes.size()), MPI_BYTE, 0,
                               static_cast<int>(k % 32768), comm),
                      "MPI_Send");
      }
      return std::nullopt;
    }
    A all = empty;
    std::size_t own = 0;
    for (std::size_t k = 0; k < count; ++k) {
      const int from = static_cast<int>(k % static_cast<std::size_t>(size));
      if (from == 0) {
        all.merge(mine[own++].second);
        continue;
      }
      MPI_Status st;
      const int tag = static_cast<int>(k % 32768);
      detail::check(MPI_Probe(from, tag, comm, &st), "MPI_Probe");
      int n = 0;
      detail::check(MPI_Get_count(&st, MPI_BYTE, &n), "MPI_Get_count");
      std::vector<unsigned char> bytes(static_cast<std::size_t>(n));
      detail::check(MPI_Recv(bytes.data(), n, MPI_BYTE, from, tag, comm, MPI_STATUS_IGNORE), "MPI_Recv");
      A one = empty;
      io::load_archive_bytes(one, std::move(bytes), "realization " + std::to_string(k) + " from rank " +
                                                        std::to_string(from));
      all.merge(one);
    }
    return all;
  } catch (const std::exception& e) {
    // The other ranks would wait for this one forever: stop the job with the reason.
    std::fprintf(stderr, "error on rank %d of %d: %s\n", rank, size, e.what());
    std::fflush(stderr);
    MPI_Abort(comm, 1);
    throw;  // not reached
  }
}

/// Sum of a count over the ranks, on every rank (e.g. realizations poured this run).
inline std::uint64_t sum_over_ranks(std::uint64_t v, MPI_Comm comm = MPI_COMM_WORLD) {
  unsigned long long in = v, out = 0;
  detail::check(MPI_Allreduce(&in, &out, 1, MPI_UNSIGNED_LONG_LONG, MPI_SUM, comm), "MPI_Allreduce");
  return out;
}

}  // namespace grainline::deposition::mpi
