#!/usr/bin/python3
"""The paper's keel E-sweep (section 5, Fig 12): the keel slab at three stiffnesses, and the
filtered vertical keel reaction of each.   /usr/bin/python3 examples/python/keel_sweep.py [--small]"""
import os, sys
import demmat
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "scripts", "post"))
from plot_keel import keel_summary  # noqa: E402  (eq 47's filter, scripts/post)
import matplotlib; matplotlib.use("Agg"); import matplotlib.pyplot as plt  # noqa: E401,E402

small = ["particles.0.count=150", "stages.settle.duration=0.3", "stages.penetrate.duration=0.05"] if "--small" in sys.argv else []
moduli = {1e6: 1e-5, 1e8: 1e-6} if small else {1e6: 1e-5, 1e8: 1e-6, 1e11: 2e-7}  # Table 3's E and dt
for e, dt in moduli.items():
    out = os.path.join(ROOT, "out", "keel_sweep", f"E{e:g}")
    demmat.run(os.path.join(ROOT, "examples", "keel.toml"), out, overrides=small + [
        f"materials.grain.E={e:g}", f"materials.grain.G={0.3 * e:g}", f"simulation.dt={dt:g}"], overwrite=True)
    s = keel_summary(out, group="keel", tau=0.01, stage="penetrate")
    plt.plot(s["t"], s["fy_filtered"], label=f"E = {e:g} Pa (mean {s['mean_fy']:.3g} N)")
plt.xlabel("time since the keel started (s)"); plt.ylabel("filtered F_ky (N)"); plt.legend()
plt.savefig(os.path.join(ROOT, "out", "keel_sweep", "fig12.png"), dpi=120)
print("wrote", os.path.join(ROOT, "out", "keel_sweep", "fig12.png"))
