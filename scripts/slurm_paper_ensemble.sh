#!/bin/bash
# The paper's 2D narrow-source ensemble (1000 piles of 6000 grains) on a Slurm cluster:
# 128 ranks, one thread each, realization k on rank k mod 128 (docs/ensembles.md).
#
#   sbatch scripts/slurm_paper_ensemble.sh            # first submission
#   sbatch scripts/slurm_paper_ensemble.sh            # after a timeout or preemption: the
#                                                     # piles already written are read back,
#                                                     # only the missing ones are poured
#
# Needs: grainline built with MPI on the cluster (cmake -S . -B build; cmake --build build
# --target paper), and OUT on a filesystem every node sees (each rank writes its piles
# there as they finish; rank 0 merges and writes the CSV). Cost at our rate: ~700 CPU s per
# 6000-grain pile, so ~195 CPU hours for 1000: 8 piles per rank, ~1.6 h wall on 128 cores
# plus the spread of pile times (the slowest rank's 8 piles set the end).
#SBATCH --job-name=grainline-pile2d
#SBATCH --nodes=4
#SBATCH --ntasks-per-node=32
#SBATCH --cpus-per-task=1
#SBATCH --mem-per-cpu=1G
#SBATCH --time=03:00:00
#SBATCH --output=grainline-pile2d-%j.log
#SBATCH --requeue
set -euo pipefail
cd "${SLURM_SUBMIT_DIR:-.}"
OUT=${OUT:-$PWD/out/paper}
PAPER=${PAPER:-$PWD/build/examples/paper/paper}
mkdir -p "$OUT"
# srun starts the ranks through Slurm's PMI(x); where OpenMPI was built without it, use
#   mpirun -np "$SLURM_NTASKS" "$PAPER" ...
srun --cpu-bind=cores "$PAPER" fig2 --case pile2d_narrow --particles 6000 --realizations 1000 \
     --threads 1 --seed 1 --out "$OUT"
# The merged ensemble: $OUT/pile2d_narrow/ensemble.grle (a few MB: commit it with the
# results); the 1000 per-pile files: $OUT/pile2d_narrow/realizations/pile2d_narrow-narrow_a-n6000-seed1/.
