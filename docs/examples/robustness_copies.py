# %% [markdown]
# # A design and its perturbed copies, from Python
#
# Designs the letter L, re-simulates copies of it whose cells' softness and magnet force are each
# off by up to 10 % (as fabrication leaves them), and draws the design over the copies' folds
# with matplotlib. Runs as a script (`python docs/examples/robustness_copies.py --out L.png`)
# or cell by cell in Jupyter; CI runs it (scripts/test.sh).

# %%
import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import softfold  # noqa: E402

parser = argparse.ArgumentParser(description=__doc__)
parser.add_argument("--target", default="L")
parser.add_argument("--copies", type=int, default=4)
parser.add_argument("--out", default="robustness_copies.png")
args, _ = parser.parse_known_args()

# %% [markdown]
# The design: the same as `softfold design L --robustness 4` writes to design.json.

# %%
design = softfold.design(args.target, robustness=args.copies)
print(design)
print(f"{design.robustness_fraction:.0%} of {args.copies} fabricated copies fold within tolerance")
print(f"the fold table expects {design.success_estimate:.0%} of them to")
print("softness per cell (m/N):", np.round(design.softness_m_per_n, 4))

# %% [markdown]
# The copies: their perturbed sequences folded again (design.json keeps their scores, not their
# shapes). A fold's centres are in simulation metres from the straight chain; each is placed
# on the design's verified centres by the turn, shift and (as the design's placement may) flip
# that fit best, at the design's scale: a chain turned over is the same chain.


# %%
def placed(centres_m: np.ndarray, onto: np.ndarray, scale: float) -> np.ndarray:
    """`centres_m` scaled by `scale`, then turned, flipped if that fits better, and shifted onto
    `onto` (least squares: orthogonal Procrustes)."""
    p = centres_m * scale
    p0, q0 = p.mean(axis=0), onto.mean(axis=0)
    u, _, vt = np.linalg.svd((p - p0).T @ (onto - q0))
    return (p - p0) @ (u @ vt) + q0


scale = design.report["target"]["scale_target_per_m"]
copies = softfold.simulate_many(design.perturbed_sequences())
shapes = [placed(fold.centers, design.centers_target, scale) for fold in copies]

# %%
fig, ax = plt.subplots(figsize=(6, 6))
radius = design.cell_radius_target
centres = design.centers_target
# The design's cells, shaded by softness (log scale over the calibrated range, 2.4e-3 to 0.8 m/N).
for (x, y), softness in zip(centres, design.softness_m_per_n):
    shade = plt.cm.viridis(np.log(softness / 2.4e-3) / np.log(0.8 / 2.4e-3))
    ax.add_patch(plt.Circle((x, y), radius, color=shade, alpha=0.35))
ax.plot(centres[:, 0], centres[:, 1], "k.-", lw=2, label="design (verified fold)")
# Over them, every copy's cell centres and outline, green within tolerance, red outside.
per_copy = design.report["robustness"]["simulated"]["per_copy"]
for shape, copy in zip(shapes, per_copy):
    colour = "tab:green" if copy["within_tolerance"] else "tab:red"
    ax.plot(shape[:, 0], shape[:, 1], ".-", color=colour, alpha=0.8, lw=1, zorder=3)
    for x, y in shape:
        ax.add_patch(plt.Circle((x, y), radius, fill=False, color=colour, alpha=0.5, lw=0.8))
ax.plot([], [], ".-", color="tab:green", label="copies within tolerance")
ax.plot([], [], ".-", color="tab:red", label="copies outside it")
ax.set_aspect("equal")
ax.autoscale_view()
ax.legend(loc="lower right", fontsize=8)
ax.set_title(
    f"{args.target}: IoU {design.iou:.2f}, Hausdorff {design.hausdorff_pitch:.2f} pitch; "
    f"{design.robustness_fraction:.0%} of {args.copies} copies within tolerance",
    fontsize=9,
)
fig.savefig(args.out, dpi=120, bbox_inches="tight")
print("written to", args.out)
