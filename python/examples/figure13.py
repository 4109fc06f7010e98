"""Figure 13 of Li et al. (2026) redrawn from Python: the pitch of both units and the link
angle against the common stroke change of the cylinders (docs/figures/fig13-unit-pitch.svg
is the same figure drawn by `cargo xtask figures`).

    pip install ./python matplotlib
    python python/examples/figure13.py fig13.png
"""

import sys

import matplotlib

matplotlib.use("Agg")  # files only: no display needed
import matplotlib.pyplot as plt  # noqa: E402

import atv  # noqa: E402


def main(out="fig13-unit-pitch.png"):
    sweep = atv.Vehicle.paper().sweep(step_mm=0.5)
    stroke = sweep["stroke_change_mm"]
    figure, axes = plt.subplots(figsize=(6.4, 4.2))
    axes.plot(stroke, sweep["eta1_deg"], label="η1 (front)")
    axes.plot(stroke, sweep["eta2_deg"], label="η2 (rear)")
    axes.plot(stroke, sweep["link_angle_deg"], label="η_A (link)")
    axes.set_xlabel("stroke change / mm")
    axes.set_ylabel("angle / deg")
    axes.set_title("Figure 13: unit pitch and link angle")
    axes.grid(True, linewidth=0.3)
    axes.legend()
    figure.tight_layout()
    figure.savefig(out, dpi=120)
    print(f"wrote {out}")


if __name__ == "__main__":
    main(*sys.argv[1:2])
