#!/usr/bin/env bash
# Install prrr_pin into .venv (created if missing), at the versions of requirements/, and run
# all of the paper's experiments into
# results/: one folder per experiment (arrays, energy account, summary, plots, replay), the
# least-energy motion of the paper's circle, seven comparisons, and a sweep of the energy
# weights.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/install.sh
install_prrr_pin "[all]"
run=.venv/bin/prrr-pin
for config in configs/*.yaml; do
    "$run" run "$config" --out "results/$(basename "$config" .yaml)"
done
"$run" compare configs/case1_pseudoinverse.yaml configs/case2_energy.yaml \
    configs/case2_no_potential.yaml --out results/compare_analytic --quiet
"$run" compare configs/bounded_qp.yaml configs/drift_corrected.yaml \
    --out results/compare_bounded --quiet
# beyond the paper: tracking first (prioritized), and case 2 without its jump from rest
"$run" compare configs/drift_corrected.yaml configs/prioritized.yaml \
    --out results/compare_prioritized --quiet
"$run" compare configs/case2_energy.yaml configs/case2_smooth.yaml \
    --out results/compare_smooth --quiet
# the least-energy motion of the paper's circle under the URDF's limits (crocoddyl), and
# what each method costs in energy beside it (the runs above, each replay in its own folder)
"$run" optimal configs/drift_corrected.yaml --out results/optimal_circle --quiet
"$run" compare results/optimal_circle results/case1_pseudoinverse results/case2_no_potential \
    results/case2_energy results/bounded_qp results/drift_corrected results/prioritized \
    results/case2_smooth results/preview_circle --out results/compare_energy --quiet --no-replay
# the collision limit: the same paths without it and with it
"$run" compare configs/drift_corrected.yaml configs/floor_circle.yaml \
    --out results/compare_floor --quiet
"$run" compare configs/panda_circle.yaml configs/panda_box.yaml \
    --out results/compare_panda_box --quiet --no-replay
# the weights' trade-off: drift_qp's wp x wt on the paper's circle, as a sweep on Dask
"$run" sweep configs/sweeps/energy_weights.yaml --out results/sweep_energy_weights --quiet
echo "results/: one folder per experiment (open its replay.html in a browser);"
echo "results/compare_*/: plots, metrics.md and metrics.csv (tracking and energy side by side),"
echo "and a replay.html that overlays the methods; results/sweep_energy_weights/: the sweep's"
echo "table (sweep.parquet, sweep.csv), pareto.png and sweep.md"
cat results/compare_energy/metrics.md
