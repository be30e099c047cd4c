"""demmat: discrete element simulation of granular media, from Python (docs/python.md).

    import demmat
    demmat.run("examples/keel.toml", "out/keel_e8", overrides=["materials.grain.E=1e8",
                                                               "simulation.dt=1e-6"])
    s = demmat.load_scenario("examples/keel.toml")
    print(s.check()["dt_s"])
    w = s.build_world()
    w.step(1000)
    print(w.positions[:3], w.walls[0].force)

A whole run (run, resume) is the command line's `demmat run` / `demmat resume`: the same
files in the output directory, bit for bit, for the same inputs and thread count.
"""
import os as _os
import signal as _signal
import sys as _sys

from ._demmat import (ParticleForces, RunError, Scenario, ScenarioError, Unstable, Wall, World, __version__,  # noqa: F401
                      load_scenario, mpi_rank, mpi_size, run_stages, scenario_from_dict,
                      scenario_to_toml)
from ._demmat import _run

__all__ = ["ParticleForces", "RunError", "RunResult", "Scenario", "ScenarioError", "Unstable", "Wall", "World",
           "__version__", "load_scenario", "mpi_rank", "mpi_size", "read_series", "resume", "run", "run_stages",
           "scenario_from_dict", "scenario_to_toml"]


class RunResult:
    """What a finished run() or resume() reports: the output directory, the warnings, and the
    summary the command line prints (empty when quiet)."""

    def __init__(self, output_dir, warnings, summary):
        self.output_dir = output_dir
        self.warnings = warnings
        self.summary = summary

    def __repr__(self):
        return f"<demmat.RunResult {self.output_dir}: {len(self.warnings)} warnings>"


def _finish(status, out, err, output_dir):
    lines = [line for line in err.splitlines() if line]
    warnings = [line[len("warning: "):] for line in lines if line.startswith("warning: ")]
    errors = [line for line in lines if not line.startswith("warning: ")]
    message = "\n".join(line[len("demmat: error: "):] if line.startswith("demmat: error: ") else line
                        for line in errors) or f"exit status {status}"
    if status == 0:
        return RunResult(output_dir, warnings, out)
    if status == 2:
        raise ScenarioError(message)
    if status == 3:
        raise Unstable(message)
    if status == 128 + _signal.SIGINT:
        raise KeyboardInterrupt(message)
    if status == 128 + _signal.SIGTERM:
        _end_as_terminated(message, status)
    raise RunError(message)


def _end_as_terminated(message, status):
    """SIGTERM stopped the run (its checkpoint is written): the script ends as the signal would
    have ended it outside the run. The run has given back the handler it found, so the signal is
    raised again: Python's default ends the process by SIGTERM, and a handler of the script's own
    runs. Should that handler return, SystemExit (a BaseException, not an Exception) ends the
    script all the same, so that a sweep's `except Exception` does not carry on."""
    print(message, file=_sys.stderr, flush=True)
    _sys.stdout.flush()
    _signal.raise_signal(_signal.SIGTERM)
    raise SystemExit(status)


def _scenario_path(scenario):
    if isinstance(scenario, Scenario):
        raise TypeError("scenario: run() takes the path of a scenario file (str or os.PathLike), not a "
                        "demmat.Scenario: pass the file and its overrides (run(path, out, overrides=[...])), "
                        "or write a dict's scenario_to_toml(d) to a file and pass that")
    try:
        return _os.fspath(scenario)
    except TypeError:
        raise TypeError(f"scenario: expected the path of a scenario file (str or os.PathLike), "
                        f"got {type(scenario).__name__}") from None


def run(scenario, output_dir, overrides=(), threads=1, force=False, overwrite=False, quiet=False,
        checkpoint_every=0):
    """Runs a scenario file as `demmat run SCENARIO -o OUTPUT_DIR --set ... --threads N` does.

    Unless quiet, a progress line every few seconds goes to sys.stderr (a notebook shows it).

    Raises ScenarioError (bad input, nothing written), Unstable (the run stopped with its
    diagnostic; the last good checkpoint and frames stay), KeyboardInterrupt (Ctrl-C: the run
    stopped cleanly with a checkpoint; resume(output_dir) continues it) or RunError; SIGTERM
    ends the script after the checkpoint, as it would outside the run. Returns a RunResult. A
    scenario built from a dict runs by writing scenario_to_toml(d) to a file first.
    """
    status, out, err = _run(_scenario_path(scenario), _os.fspath(output_dir), [str(o) for o in overrides], int(threads), bool(force),
                            bool(overwrite), bool(quiet), int(checkpoint_every), "")
    return _finish(status, out, err, str(output_dir))


def resume(output_dir, threads=0, quiet=False, checkpoint_every=0):
    """Continues the run in output_dir from its checkpoint, as `demmat resume OUTPUT_DIR` does
    (threads 0: as many as it was started with)."""
    status, out, err = _run("", "", [], int(threads), False, False, bool(quiet), int(checkpoint_every),
                            _os.fspath(output_dir))
    return _finish(status, out, err, str(output_dir))


def read_series(output_dir):
    """A run's series.csv as columns: a dict of NumPy arrays, float64 for every column but
    'stage' (its names) and 'step' (int64)."""
    import csv
    import os

    import numpy as np
    with open(os.path.join(str(output_dir), "series.csv"), newline="") as f:
        rows = csv.reader(f)
        header = next(rows)
        columns = list(zip(*rows)) or [()] * len(header)
    out = {}
    for name, values in zip(header, columns):
        if name == "stage":
            out[name] = np.array(values, dtype=str)
        elif name == "step":
            out[name] = np.array(values, dtype=np.int64)
        else:
            out[name] = np.array(values, dtype=np.float64)
    return out

