"""A flux-density curve (fundamental diagram) of the NaSch model from Python, vmax = 1 and 5 at
p = 0.25, Monte Carlo with error bars, and the exact vmax = 1 line from nasch.theory.

    python examples/python/fundamental_diagram.py [out.png]
"""

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import nasch

out = sys.argv[1] if len(sys.argv) > 1 else "fundamental_diagram.png"
densities = [round(c, 2) for c in np.arange(0.04, 0.97, 0.04)]
s = nasch.sweep(vmax=[1, 5], p=[0.25], density=densities, length=2000, warmup=4000,
                steps=4000, replicas=4)
fig, ax = plt.subplots(figsize=(6, 4))
for v in (1, 5):
    at = s["vmax"] == v
    ax.errorbar(s["density"][at], s["flux"][at], yerr=s["flux_stderr"][at], fmt="o", ms=3,
                label=f"Monte Carlo, vmax = {v}")
cs = np.linspace(0.01, 0.99, 99)
exact = [nasch.theory("two_cluster", "gap", vmax=1, p=0.25, density=c, x_max=0).flux for c in cs]
ax.plot(cs, exact, "k-", lw=1, label="exact, vmax = 1")
ax.set_xlabel("density c (vehicles per site)")
ax.set_ylabel("flux J (vehicles per site per step)")
ax.legend()
fig.tight_layout()
fig.savefig(out, dpi=120)
print(f"wrote {out}")
