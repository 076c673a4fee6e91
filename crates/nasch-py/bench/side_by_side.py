"""The Python path against the CLI, side by side: car-updates per second of ``nasch.simulate``
and of ``cargo xtask figures`` on the same config (NaSch vmax = 5, p = 0.5, c = 0.1,
L = 10^6, no warm-up, 10 000 steps with a sample every 10, 2 replicas on one thread), in
alternating rounds, best of each. Compare with the engine's one-thread row of
``cargo xtask bench`` (same case).

    python crates/nasch-py/bench/side_by_side.py [path/to/xtask] [rounds]
"""

import pathlib
import subprocess
import sys
import tempfile
import time

import nasch

xtask = sys.argv[1] if len(sys.argv) > 1 else "target/release/xtask"
rounds = int(sys.argv[2]) if len(sys.argv) > 2 else 5
case = dict(vmax=5, p=0.5, density=0.1, length=10**6, warmup=0, steps=10_000,
            sample_every=10, replicas=2, seed=2024, observables=["gap"], x_max=40, threads=1)
probe = nasch.simulate(**dict(case, steps=10, sample_every=10))
config = probe.configs["gap"].replace("steps = 10\n", "steps = 10000\n")
work = pathlib.Path(tempfile.mkdtemp())
(work / "bench.toml").write_text(config)
updates = (case["warmup"] + case["steps"]) * round(case["density"] * case["length"]) * case["replicas"]
best = {"nasch.simulate": float("inf"), "cargo xtask figures": float("inf")}
for r in range(rounds):
    t = time.perf_counter()
    res = nasch.simulate(**case)
    best["nasch.simulate"] = min(best["nasch.simulate"], time.perf_counter() - t)
    assert res.car_updates == updates
    t = time.perf_counter()
    subprocess.run([xtask, "figures", "--config", str(work / "bench.toml"), "--threads", "1",
                    "--out", str(work / "out")], check=True, capture_output=True)
    best["cargo xtask figures"] = min(best["cargo xtask figures"], time.perf_counter() - t)
for name, s in best.items():
    print(f"{name:22s} {updates:.3e} car-updates in {s:.3f} s: {updates / s:.3e} car-updates/s")
print(f"nasch.simulate / CLI time: {best['nasch.simulate'] / best['cargo xtask figures']:.3f}")
