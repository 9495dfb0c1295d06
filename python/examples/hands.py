"""The hands from landmarks to a shape model of their optimized correspondence:
fit -> align -> optimize -> model, plotted with matplotlib when it is installed.

Run from the repository root:  python python/examples/hands.py  [--max-iterations N]
"""

import argparse
from pathlib import Path

import numpy as np

import splinessm as ssm

ROOT = Path(__file__).resolve().parents[2]

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--max-iterations", type=int, default=200)
parser.add_argument("--plot", default="hands.png", help="where the figure goes")
args = parser.parse_args()

points = ssm.read(ROOT / "data" / "hands" / "hands.points.json")
hands = ssm.fit(points, degree=3, control_points=20)
print(f"fitted {len(hands)} hands: worst RMS {hands.fit_report['summary']['max_rms']:.3g}")

aligned = ssm.align(hands)
before = ssm.ShapeModel(formulation="II").fit(aligned)

result = ssm.optimize(aligned, method="midpoint", landmarks=128,
                      max_iterations=args.max_iterations)
r = result.report
print(f"description length {r['initial_description_length']:.6g} -> "
      f"{r['final_description_length']:.6g} in {r['iterations']} iterations")

# The model of the optimized correspondence, on its landmarks.
landmarks = result.population.sample_population(128, scheme="midpoint")
after = ssm.ShapeModel(formulation="II").fit(landmarks)
for name, model in (("before", before), ("after", after)):
    share = np.cumsum(model.explained_variance_ratio_)[:3]
    print(f"{name}: first three modes explain " + ", ".join(f"{100 * s:.1f} %" for s in share))

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib is not installed: no figure")
else:
    fig, axes = plt.subplots(1, 3, figsize=(15, 5))
    curves = aligned.sample(200)
    for c in curves:
        axes[0].plot(c[:, 0], c[:, 1], lw=0.6)
    axes[0].set_title(f"{len(aligned)} aligned hands")
    h = result.history
    axes[1].plot(h["iteration"], h["description_length"])
    axes[1].set(title="description length", xlabel="iteration")
    mean = after.mean_.control_points()[0]
    for k, style in ((0, "k-"), (2, "r--"), (-2, "b--")):
        shape = after.inverse_transform(np.array([[k]])).control_points()[0]
        axes[2].plot(shape[:, 0], shape[:, 1], style, lw=1, label=f"mean {k:+d} sd")
    axes[2].set_title("first mode after optimization")
    axes[2].legend()
    for ax in (axes[0], axes[2]):
        ax.set_aspect("equal")
        ax.invert_yaxis()
    fig.tight_layout()
    fig.savefig(args.plot, dpi=100)
    print(f"wrote {args.plot}")
