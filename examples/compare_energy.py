"""What the energy objective buys: the paper's two closed forms side by side, the
pseudo-inverse (case 1: D = I, no potential) and the kinetic-plus-potential energy (case 2:
D(q), wp = 0.5), on the same circle. Both are shipped experiments (``prrr-pin examples``).

    python examples/compare_energy.py
"""

from __future__ import annotations

from prrr_pin import run_experiment

RUNS = ("prrr:case1_pseudoinverse", "prrr:case2_energy")
FIGURES = (  # (heading, metric of the summary, unit)
    ("kinetic integral", "kinetic_integral", "J s"),
    ("positive work", "positive_work", "J"),
    ("peak torque / effort limit", "effort_ratio_peak", ""),
    ("start jump", "start_velocity_jump", "rad/s or m/s"),
)


def main() -> None:
    energies = {name: run_experiment(name)[1]["metrics"]["energy"] for name in RUNS}
    print(f"{'':30}" + "".join(f"{name.removeprefix('prrr:'):>20}" for name in RUNS))
    for heading, key, unit in FIGURES:
        label = f"{heading} [{unit}]" if unit else heading
        print(f"{label:30}" + "".join(f"{energies[name][key]:>20.3g}" for name in RUNS))


if __name__ == "__main__":
    main()
