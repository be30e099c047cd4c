#!/usr/bin/python3
"""The keel penetration study of the paper (section 5), regenerated end to end.

    /usr/bin/python3 scripts/keel_study.py run [--jobs 2] [--seeds 5] [--e11-seeds 10]
    /usr/bin/python3 scripts/keel_study.py report

`run` executes examples/keel.toml for every case below and seed (skipping runs already
completed in out/study/), two at a time by default; `report` reads them and writes
docs/reproduction.md with its figures in docs/img/keel/. Both readings of Table 3's shear
modulus are run: G fixed at 0.3e6 Pa as printed, and G = 0.3 E (identical at E = 1e6).
"""
import argparse
import concurrent.futures as cf
import json
import os
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
STUDY = os.path.join(ROOT, "out", "study")
EXE = os.environ.get('DEMMAT_EXE', os.path.join(ROOT, 'build', 'demmat'))
SCENARIO = os.path.join(ROOT, "examples", "keel.toml")

# name -> (E, dt, G, label)
CASES = {
    "E1e6": (1e6, 1e-5, 0.3e6, "E = 1e6 Pa"),
    "E1e8_Gfixed": (1e8, 1e-6, 0.3e6, "E = 1e8 Pa, G = 0.3e6 Pa"),
    "E1e8_G03E": (1e8, 1e-6, 3e7, "E = 1e8 Pa, G = 0.3 E"),
    "E1e11_Gfixed": (1e11, 2e-7, 0.3e6, "E = 1e11 Pa, G = 0.3e6 Pa"),
    "E1e11_G03E": (1e11, 2e-7, 3e10, "E = 1e11 Pa, G = 0.3 E"),
}


def run_dir(case, seed):
    return os.path.join(STUDY, f"{case}_s{seed}")


def completed(case, seed):
    try:
        with open(os.path.join(run_dir(case, seed), "run.json")) as f:
            return json.load(f)["status"] == "completed"
    except (OSError, ValueError, KeyError):
        return False


def run_one(case, seed):
    e, dt, g, _ = CASES[case]
    out = run_dir(case, seed)
    cmd = [EXE, "run", SCENARIO, "-q", "-o", out, "--threads", "1",
           "--set", f"materials.grain.E={e:g}", "--set", f"simulation.dt={dt:g}",
           "--set", f"materials.grain.G={g:g}", "--set", f"simulation.seed={seed}"]
    start = time.time()
    res = subprocess.run(cmd, capture_output=True, text=True)
    return case, seed, res.returncode, time.time() - start, res.stderr[-2000:]


def cmd_run(args):
    if not os.path.exists(EXE):
        sys.exit("build/demmat not found: run scripts/setup.sh first")
    todo = []
    # E = 1e6 is what the ratios divide by, seed by seed: it runs for every seed of every case
    for seed in range(1, max(args.seeds, args.e11_seeds) + 1):
        todo.append(("E1e6", seed))
    for seed in range(1, args.seeds + 1):
        for case in ("E1e8_Gfixed", "E1e8_G03E"):
            todo.append((case, seed))
    for seed in range(1, args.e11_seeds + 1):
        for case in ("E1e11_Gfixed", "E1e11_G03E"):
            todo.append((case, seed))
    todo = [t for t in todo if not completed(*t)]
    print(f"{len(todo)} runs to do", flush=True)
    with cf.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        for case, seed, rc, secs, err in pool.map(lambda t: run_one(*t), todo):
            print(f"{case} seed {seed}: exit {rc} in {secs:.0f} s", flush=True)
            if rc != 0:
                print(err, flush=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("--jobs", type=int, default=2)
    r.add_argument("--seeds", type=int, default=5)
    r.add_argument("--e11-seeds", type=int, default=10)
    sub.add_parser("report")
    args = ap.parse_args()
    if args.cmd == "run":
        cmd_run(args)
    else:
        from keel_report import write_report  # noqa: E402 (scripts/keel_report.py)
        write_report(ROOT, STUDY, CASES)


if __name__ == "__main__":
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    main()
