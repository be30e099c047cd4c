#!/usr/bin/python3
"""Checks the keel report's statistics (scripts/keel_report.py) on synthetic data, where every
answer is known by hand: the ratio of means and its interval, the per-seed ratios of the means
and of the peaks (max_fy) to the E = 1e6 run of the same seed, the counts inside the paper's
range, the verdicts, the closest reading by each metric, and the readings table's cells.
Run by tests/cli/test_keel_study.sh; exits non-zero on the first wrong answer."""
import math
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import keel_report as kr  # noqa: E402


def close(a, b, tol=1e-9):
    assert math.isclose(a, b, rel_tol=tol, abs_tol=tol), f"{a} != {b}"


# Ratio of means: sum over sum, not the mean of the ratios.
r, lo, hi = kr.ratio_of_means([1.0, 1.0], [0.5, 1.5])
close(r, 1.0)
close(sum(a / b for a, b in zip([1.0, 1.0], [0.5, 1.5])) / 2, 4 / 3)  # what the old column held
# Proportional pairs: no residual, a zero-width interval.
r, lo, hi = kr.ratio_of_means([2.0, 4.0, 6.0], [1.0, 2.0, 3.0])
close(r, 2.0), close(lo, 2.0), close(hi, 2.0)
# By hand: R = 2, residuals a - R b = -1, +1, sd sqrt(2), se = sqrt(2) / (sqrt(2) * mean(b) = 1) = 1,
# t(1 df) = 12.706.
r, lo, hi = kr.ratio_of_means([1.0, 3.0], [1.0, 1.0])
close(r, 2.0), close(lo, 2.0 - 12.706), close(hi, 2.0 + 12.706)
# The LAMMPS figures come from this estimator: check it against a direct computation
# of the same formula on other numbers (n = 4, t(3) = 3.182).
a, b = [1.2, 0.8, 1.9, 1.1], [0.7, 0.6, 0.9, 0.5]
R = sum(a) / sum(b)
d = [x - R * y for x, y in zip(a, b)]
md = sum(d) / 4
sd = math.sqrt(sum((x - md) ** 2 for x in d) / 3)
half = 3.182 * sd / (2 * (sum(b) / 4))
r, lo, hi = kr.ratio_of_means(a, b)
close(r, R), close(lo, R - half), close(hi, R + half)
assert math.isnan(kr.ratio_of_means([1.0], [2.0])[1]), "one seed has no interval"
close(kr.correlation([1, 2, 3], [2, 4, 6]), 1.0)
close(kr.correlation([1, 2, 3], [3, 2, 1]), -1.0)
assert kr.span(-0.5, 2.0) == "-0.5 to 2" and kr.span(0.5, 2.0) == "0.5-2"

# A synthetic study: two readings, E = 1e6 and 1e8, three seeds; seed 4 has no E = 1e6 run and
# must be left out of every ratio.
def row(rule, g, e, seed, mean_fy, max_fy, ratio=""):
    return {"rule": rule, "G": g, "grains": "radii", "bed": "stiffened", "E": e, "seed": str(seed),
            "mean_fy": str(mean_fy), "max_fy": str(max_fy), "ratio": str(ratio), "floor_load": "1",
            "rel_p10": "0.5", "rel_p50": "1.0", "rel_p90": "2.0"}


rows = []
ref = {1: (0.5, 1.0), 2: (0.4, 2.0), 3: (0.6, 1.5)}
for seed, (m, p) in ref.items():
    rows += [row("paper", "any", "1e6", seed, m, p), row("spring", "any", "1e6", seed, m, p)]
# paper: means 1.2 x, peaks 1.3 x (both below 1.9); spring: means 1.2-1.4 x, peaks 2.0, 2.5, 3.0 x
for seed, (m, p) in ref.items():
    rows.append(row("paper", "0.3E", "1e8", seed, 1.2 * m, 1.3 * p, 1.2))
rows.append(row("paper", "0.3E", "1e8", 4, 9.9, 99.0, ""))
for seed, k, kp in ((1, 1.2, 2.0), (2, 1.3, 2.5), (3, 1.4, 3.0)):
    rows.append(row("spring", "0.3E", "1e8", seed, k * ref[seed][0], kp * ref[seed][1], k))
st = kr.Study(rows)
paper, spring = ("paper", "0.3E", "radii", "stiffened"), ("spring", "0.3E", "radii", "stiffened")
peaks = st.ratios(spring, "1e8", "peak")
for x, y in zip(peaks, [2.0, 2.5, 3.0]):
    close(x, y)
assert len(st.ratios(paper, "1e8", "peak")) == 3, "the seed without an E = 1e6 run must be left out"
close(st.of_means(spring, "1e8", "peak")[0], (2.0 * 1.0 + 2.5 * 2.0 + 3.0 * 1.5) / 4.5)
close(st.of_means(spring, "1e8", "mean")[0], (1.2 * 0.5 + 1.3 * 0.4 + 1.4 * 0.6) / 1.5)
assert kr.in_range(peaks, "1e8") == 2, "2.0 and 2.5 lie in 1.9-2.9, 3.0 does not"
assert st.verdict(spring, "1e8", "mean")[0] == "below", st.verdict(spring, "1e8", "mean")
assert st.verdict(spring, "1e8", "peak")[0] == "consistent", st.verdict(spring, "1e8", "peak")
assert st.verdict(paper, "1e8", "peak")[0] == "below", st.verdict(paper, "1e8", "peak")
close(st.verdict(spring, "1e8", "peak")[1], 0.0)  # the mean peak ratio, 2.5, is inside
assert st.closest("peak") == spring and st.closest("mean") == spring
close(st.reference(paper, "1e8")[1], 0.4)

table = kr.readings_table(st)
line = next(x for x in table if x.startswith("| spring direction"))
cells = [c.strip() for c in line.strip("|").split("|")]
header = [c.strip() for c in table[0].strip("|").split("|")]
assert len(cells) == len(header), (cells, header)
cell = dict(zip(header, cells))
assert cell["peak ratio per seed"] == "2.00, 2.50, 3.00", cell
assert cell["peaks: seeds in the paper's range"] == "2 of 3", cell
assert cell["peak ratio: mean of per-seed ratios ± sd (95 % CI)"].startswith("2.5 ± 0.5 ("), cell
assert cell["ratio of means (95 % CI)"].startswith(kr.fnum(1.96 / 1.5) + " ("), cell
assert cell["verdict: means / peaks"] == "below / consistent", cell
findings = "\n".join(kr.FINDINGS(st, st.closest()))
assert "**The peaks come closest.**" in findings and "spring direction" in findings, findings
# Where the mean force comes closer than the peaks, the answer must not say the peaks do.
far = [r for r in rows if not (r["rule"] == "spring" and r["E"] == "1e8")]
for seed, k, kp in ((1, 2.0, 1.0), (2, 2.1, 1.1), (3, 2.2, 1.2)):
    far.append(row("spring", "0.3E", "1e8", seed, k * ref[seed][0], kp * ref[seed][1], k))
st2 = kr.Study(far)
findings = "\n".join(kr.FINDINGS(st2, st2.closest()))
assert "**The peaks come closest.**" not in findings and "**The peaks.**" in findings, findings
print("keel report metrics: all checks passed")
