"""``admitgym quickstart``: the main job on built-in defaults."""

from __future__ import annotations

import argparse
from pathlib import Path

COMMAND = "quickstart"
HELP = "run the main flow on built-in defaults and print where the results are"
DESCRIPTION = """\
The main job on built-in defaults, for a first look:
  1. the controller of eq. (28): step and contact-like responses of cP, cN and linear (plot);
  2. the describing function (eq. 34) and the predicted contact limit cycle (eq. 37).
Results go to --out (default runs/quickstart).
"""


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", default="runs/quickstart", help="output folder (default %(default)s)")


def controller_demo(out: Path) -> Path:
    """Plot q, v, a, j of the three variants under a force step, a hold and a release; return the PNG path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from admitgym.control import AdmittanceController, LimiterParams

    p = LimiterParams.paper()
    t = np.arange(0, 3.0, p.T)
    force = np.where((t > 0.2) & (t < 1.2), 20.0, 0.0) + np.where((t > 1.8) & (t < 2.0), -40.0, 0.0)
    fig, axes = plt.subplots(4, 1, figsize=(8, 8), sharex=True)
    print(f"{'variant':8s} {'max |v| rad/s':>14s} {'max |a| rad/s^2':>16s} {'max |j| rad/s^3':>16s}")
    for variant in ("linear", "cN", "cP"):
        c = AdmittanceController(p, variant)
        sig = np.array([[*c.step([f], [0.0]), *c.velocity, *c.acceleration, *c.jerk] for f in force])
        for ax, col in zip(axes, sig.T):
            ax.plot(t, col, label=variant)
        print(f"{variant:8s} {abs(sig[:, 1]).max():14.3f} {abs(sig[:, 2]).max():16.3f} {abs(sig[:, 3]).max():16.1f}")
    for ax, name in zip(axes, ["q (rad)", "v (rad/s)", "a (rad/s^2)", "j (rad/s^3)"]):
        ax.set_ylabel(name)
        ax.grid(alpha=0.3)
    axes[0].legend()
    axes[0].set_title("Eq. (28) under a 20 Nm push and a -40 Nm tap (Table 1)")
    axes[-1].set_xlabel("t (s)")
    axes[3].set_yscale("symlog", linthresh=10)
    fig.tight_layout()
    png = out / "controller_response.png"
    fig.savefig(png, dpi=110)
    plt.close(fig)
    return png


def run(args: argparse.Namespace) -> int:
    from admitgym.cli import describe

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    print("== 1. the controller of eq. (28)")
    png = controller_demo(out)
    print(f"wrote {png}")
    print("== 2. describing function and harmonic balance")
    ns = argparse.Namespace(
        variant="cP", params=None, out=str(out), ke=2000.0, dead_time=0.006, bandwidth=15.0, omegas="6.28,31.4,94.2"
    )
    describe.run(ns)
    print(f"results in {out}/")
    return 0
