"""The paper's Fig. 10 rig (built-in impactor) in both kinematics, through the real FMU.

``kinematics = small_angle`` (the paper's model) and ``kinematics = exact`` (issue 17) are run
with ``simulate_fmu`` (Co-Simulation, the same default experiment 0..1 s); the figure shows the
tip's height in both, the exact tip's horizontal position, and the difference of the heights.

Usage: ``python demo/exact.py [--fmu fmu/sstruct.fmu] [--out out] [--update-docs]``
(``--update-docs`` copies the PNG to docs/figures/fig10_exact.png).
"""

from __future__ import annotations

import argparse
import shutil
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from fmpy import simulate_fmu  # noqa: E402


def run(fmu: str, kinematics: int, interval: float) -> dict:
    names = ["y_tip", "x_tip", "theta_max", "F_d"]
    res = simulate_fmu(
        fmu,
        start_values={"impactor": True, "kinematics": kinematics},
        output=names,
        output_interval=interval,
    )
    return {"time": res["time"], **{n: res[n] for n in names}}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fmu", default="fmu/sstruct.fmu")
    ap.add_argument("--out", default="out")
    ap.add_argument("--interval", type=float, default=1e-3)
    ap.add_argument("--update-docs", action="store_true")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    small, exact = run(args.fmu, 1, args.interval), run(args.fmu, 2, args.interval)
    t = small["time"]
    diff = exact["y_tip"] - small["y_tip"]
    fig, (a, b) = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True)
    a.plot(t, 1e3 * small["y_tip"], label="y_tip, small_angle (the paper's model)")
    a.plot(t, 1e3 * exact["y_tip"], "--", label="y_tip, exact")
    a.plot(t, 1e3 * (exact["x_tip"] - 0.6), ":", label="x_tip − N l, exact")
    a.set_ylabel("mm")
    a.set_title("Fig. 10 rig (impactor 0.22 kg): the tip in both kinematics")
    a.legend(loc="lower right")
    a.grid(alpha=0.3)
    b.plot(t, 1e3 * diff, color="C3")
    b.set_xlabel("time (s)")
    b.set_ylabel("y_tip exact − small_angle (mm)")
    b.grid(alpha=0.3)
    fig.tight_layout()
    png = out / "fig10_exact.png"
    fig.savefig(png, dpi=110)
    i = int(np.argmin(small["y_tip"]))
    print(f"lowest tip: small_angle {1e3 * small['y_tip'][i]:.2f} mm at {t[i]:.3f} s, "
          f"exact {1e3 * exact['y_tip'].min():.2f} mm; largest |difference| "
          f"{1e3 * np.max(np.abs(diff)):.3f} mm; theta_max {small['theta_max'][-1]:.3f} / "
          f"{exact['theta_max'][-1]:.3f} rad; x_tip min {1e3 * exact['x_tip'].min():.2f} mm")
    if args.update_docs:
        dest = Path(__file__).resolve().parents[1] / "docs" / "figures" / "fig10_exact.png"
        shutil.copyfile(png, dest)
        print(f"copied to {dest}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
