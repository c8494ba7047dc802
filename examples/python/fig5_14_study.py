"""Study of thesis Fig. 5.14 and experiment E2 with the Python package `mm`.

1. Fig. 5.14: the integral decay K_d of the PI force law swept against K_I on the sinusoid
   against the wall y = 1.5 (`scenarios/fig5_14_kd01.toml`): the free-space EE error after
   leaving the wall (the integral remainder) against K_d, one line per K_I. With matplotlib
   installed (optional) the plot is written to `fig5_14_study.png`.
2. E2 (`scenarios/e2_robust_observer.toml`): the robust observer over 100 drift seeds of the
   ±1 N sensor: the distribution of the free-space error.

Run from the repository root after `pip install ./crates/mm-py`:
    python examples/python/fig5_14_study.py
"""

import pathlib
import sys

import numpy as np

import mm

ROOT = pathlib.Path(__file__).resolve().parents[2]


def main() -> None:
    k_d = [0.0, 0.001, 0.003, 0.01, 0.03, 0.1]
    k_i = [0.005, 0.01, 0.02]
    fig = mm.load_scenario(ROOT / "scenarios" / "fig5_14_kd01.toml")
    table = mm.sweep(fig, {"controller.force_law.k_i": k_i, "controller.force_law.k_d": k_d})
    err = table.column("ee_rms_error_free_m").reshape(len(k_i), len(k_d))
    print("Fig. 5.14: free-space EE error RMS (m), rows K_I, columns K_d")
    print("K_I \\ K_d " + " ".join(f"{x:>9}" for x in k_d))
    for i, ki in enumerate(k_i):
        print(f"{ki:<9} " + " ".join(f"{e:9.2e}" for e in err[i]))
    e2 = mm.load_scenario(ROOT / "scenarios" / "e2_robust_observer.toml")
    seeds = mm.sweep(e2, {}, seeds=range(100))
    rms = seeds.column("ee_rms_error_free_m")
    worst = seeds.column("ee_max_error_free_m")
    print(
        f"E2, robust observer, 100 drift seeds: free-space error RMS median {np.median(rms) * 1e3:.3f} mm "
        f"(5-95 %: {np.percentile(rms, 5) * 1e3:.3f}-{np.percentile(rms, 95) * 1e3:.3f} mm), "
        f"max over all seeds {worst.max() * 1e3:.2f} mm, failed runs {len(seeds.failed)}"
    )
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("(matplotlib not installed: no plot)", file=sys.stderr)
        return
    for i, ki in enumerate(k_i):
        plt.semilogy(k_d, err[i], marker="o", label=f"K_I = {ki} m/(N s)")
    plt.xlabel("integral decay K_d per step")
    plt.ylabel("free-space EE error RMS (m)")
    plt.title("Fig. 5.14: the integral remainder against its decay")
    plt.legend()
    plt.savefig("fig5_14_study.png", dpi=120)
    print("wrote fig5_14_study.png")


if __name__ == "__main__":
    main()
