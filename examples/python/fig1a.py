"""Fig. 1(a) of Chowdhury et al. (1997) from Python: the distance-headway (gap) distribution of
the NaSch model, vmax = 5, p = 0.5, at four densities, with error bars from 16 replicas.

    python examples/python/fig1a.py [out.png]
"""

import sys

import matplotlib

matplotlib.use("Agg")  # no display needed
import matplotlib.pyplot as plt

import nasch

out = sys.argv[1] if len(sys.argv) > 1 else "fig1a.png"
fig, ax = plt.subplots(figsize=(6, 4))
for c in (0.05, 0.08, 0.10, 0.20):
    r = nasch.simulate(vmax=5, p=0.5, density=c, length=10_000, warmup=40_000, steps=20_000,
                       replicas=16, observables=["gap"], x_max=30)
    ax.errorbar(r.gap.x, r.gap.pmf, yerr=r.gap.stderr, marker="o", ms=3, capsize=2, label=f"c = {c}")
ax.set_xlabel("gap j (empty sites in front of a vehicle)")
ax.set_ylabel("P(j)")
ax.set_title("NaSch vmax = 5, p = 0.5 (Fig. 1(a))")
ax.legend()
fig.tight_layout()
fig.savefig(out, dpi=120)
print(f"wrote {out}")
