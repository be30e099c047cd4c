#!/bin/bash
# Smoke test of the keel study's scripts (scripts/keel_study.py, scripts/keel_report.py) at a
# small size: 150 spheres, a short penetration. It checks the plumbing, not the physics: every
# reading's overrides give a scenario demmat accepts and runs, the summary CSV gets one row per
# run with the ratio to the E = 1e6 run of the same seed, finished runs are not redone, rows
# outlive their runs, and the report has a row and a verdict per reading. The report's statistics
# (ratio of means, peak ratio) are checked first on synthetic data (tests/cli/keel_metrics_check.py),
# and the peaks recomputed from the runs on disk must be the CSV's at its filter width.
set -euo pipefail
exe=$1
root=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export DEMMAT_EXE=$exe
study=(/usr/bin/python3 "$root/scripts/keel_study.py" --study "$work/study" --csv "$work/study.csv")
small=(--set particles.0.count=150 --set stages.penetrate.duration=0.08 --set stages.settle.duration=0.3)
fail() { echo "FAIL: $*"; exit 1; }

/usr/bin/python3 "$root/tests/cli/keel_metrics_check.py" || fail "the report's statistics on synthetic data"

"${study[@]}" run --E 1e8 --seeds 1-2 "${small[@]}" > "$work/log1"
# every other value of every axis in one reading, at one seed
"${study[@]}" run --rule spring --G printed --grains diameters --bed poured --E 1e8 --seeds 1 "${small[@]}" > "$work/log2"
"${study[@]}" run --bed relaxed --E 1e8 --seeds 1 "${small[@]}" > "$work/log3"
grep -q "^4 runs to do" "$work/log1" || fail "baseline: $(head -1 "$work/log1")"
grep -q "exit 0" "$work/log2" || fail "the other reading did not run: $(cat "$work/log2")"
if grep -q "exit [1-9]" "$work/log1" "$work/log2" "$work/log3"; then fail "a run failed"; fi

/usr/bin/python3 - "$work/study.csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
keys = {(r["rule"], r["G"], r["grains"], r["bed"], r["E"], r["seed"]) for r in rows}
want = {("paper", "any", "radii", "stiffened", "1e6", "1"), ("paper", "any", "radii", "stiffened", "1e6", "2"),
        ("paper", "0.3E", "radii", "stiffened", "1e8", "1"), ("paper", "0.3E", "radii", "stiffened", "1e8", "2"),
        ("spring", "any", "diameters", "poured", "1e6", "1"), ("spring", "printed", "diameters", "poured", "1e8", "1"),
        ("paper", "any", "radii", "relaxed", "1e6", "1"), ("paper", "0.3E", "radii", "relaxed", "1e8", "1")}
assert keys == want, f"rows {sorted(keys)}, expected {sorted(want)}"
for r in rows:
    assert float(r["mean_fy"]) > 0, r
    assert int(r["particles"]) == 150, r
    if r["E"] != "1e6":
        assert float(r["ratio"]) > 0 and float(r["rel_p10"]) <= float(r["rel_p50"]) <= float(r["rel_p90"]), r
print(f"{len(rows)} rows as expected")
PY

# finished runs are skipped; a row outlives its run's directory
"${study[@]}" run --E 1e8 --seeds 1-2 "${small[@]}" | grep -q "^0 runs to do" || fail "finished runs redone"
rm -rf "$work/study/paper_radii_relaxed"
"${study[@]}" collect | grep -q "^8 rows" || fail "rows of removed runs were dropped"

# The peaks of the filtered curves recomputed from the runs on disk at the CSV's filter width are
# the CSV's (its max_fy, 6 digits), seed by seed; a wider filter gives other numbers.
/usr/bin/python3 - "$root" "$work/study" "$work/study.csv" <<'PY'
import csv, math, sys
root, study_dir, path = sys.argv[1:]
sys.path[:0] = [f"{root}/scripts", f"{root}/scripts/post"]
import keel_study
keel_study.STUDY = study_dir
reading = dict(zip(("rule", "G", "grains", "bed"), ("paper", "0.3E", "radii", "stiffened")))
rows = {(r["rule"], r["G"], r["grains"], r["bed"], r["E"], r["seed"]): r for r in csv.DictReader(open(path))}
by_tau = keel_study.peaks_on_disk(reading, 1e8, (0.01, 0.05))
assert len(by_tau[0.01]) == 2, by_tau
for seed, (at_e, at_ref) in zip((1, 2), by_tau[0.01]):
    want_e = float(rows[("paper", "0.3E", "radii", "stiffened", "1e8", str(seed))]["max_fy"])
    want_ref = float(rows[("paper", "any", "radii", "stiffened", "1e6", str(seed))]["max_fy"])
    assert math.isclose(at_e, want_e, rel_tol=1e-5) and math.isclose(at_ref, want_ref, rel_tol=1e-5), \
        (seed, at_e, want_e, at_ref, want_ref)
assert by_tau[0.05] != by_tau[0.01], "the filter width changed nothing"
assert keel_study.peaks_on_disk(dict(reading, bed="poured"), 1e8, (0.01,)) == {}, "runs that are not on disk"
print("peaks on disk match the CSV")
PY
"${study[@]}" peaks --E 1e8 --tau 0.01 0.02 > "$work/peaks" || fail "peaks: $(cat "$work/peaks")"
grep -qE "^ +0.02 +2 " "$work/peaks" || fail "peaks lacks the tau = 0.02 row: $(cat "$work/peaks")"

"${study[@]}" report --out "$work/report.md" --no-figures > /dev/null
for reading in "paper (eq 17), G = 0.3 E, radii, stiffened | 1e8 | 2 |" \
               "spring direction, G = 0.3e6 Pa, diameters, poured | 1e8 | 1 |" \
               "## The answer" "Closest reading" \
               "| mean of per-seed ratios ± sd (95 % CI) | ratio of means (95 % CI) |" \
               "| peak ratio: mean of per-seed ratios ± sd (95 % CI) |" "ratio of the peaks of the filtered curves" \
               "| 1e8 | 0.05 | 2 |" "| LAMMPS | 10 |"; do
  grep -qF "$reading" "$work/report.md" || fail "report lacks '$reading'"
done
echo "keel study smoke test passed"
