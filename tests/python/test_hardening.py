"""The Python module attacked (issue 35, Python items): views that outlive their arrays, signal
handlers, non-finite numbers, unbounded threads, dicts that cannot be TOML, and the smaller
usability defects. Each test failed before its fix.

Run by CTest with the rest of tests/python (PYTHONPATH naming the build's python/ folder).
"""
import ctypes
import math
import os
import pathlib
import signal
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest

import demmat

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
KEEL = os.path.join(ROOT, "examples", "keel.toml")
KEEL_SMALL = ["particles.0.count=150", "stages.settle.duration=0.3", "stages.penetrate.duration=0.05",
              "output.vtk_interval=0.02"]


def box(count=27, **simulation):
    """Spheres on a lattice above a floor, as a dict with the TOML's keys."""
    side = 0.005 * round(count ** (1 / 3) + 1)
    return {
        "simulation": {"integrator": "verlet", "dt": 1e-5, "duration": 0.02, "gravity": [0.0, 0.0, -9.81],
                       **simulation},
        "materials": {"grain": {"E": 1e7, "nu": 0.3, "gamma_n": 50.0, "mu": 0.3, "density": 2500.0}},
        "particles": [{"kind": "lattice", "material": "grain", "count": count, "radius": 0.002,
                       "region": {"min": [0.0, 0.0, 0.0], "max": [side, side, side]}}],
        "walls": [{"name": "floor", "type": "plane", "point": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 1.0],
                   "material": "grain"}],
    }


def pour():
    """A box of 27 spheres that a stage fills on at 20 000 spheres/s."""
    d = box()
    d["simulation"]["domain"] = {"min": [-0.05, -0.05, -0.05], "max": [0.05, 0.05, 0.1]}
    d["stages"] = [{"name": "fill", "duration": 0.01,
                    "insert": [{"material": "grain", "radius": 0.002, "count_per_second": 20000.0,
                                "region": {"min": [-0.04, -0.04, 0.01], "max": [0.04, 0.04, 0.08]}}]}]
    return d


def periodic_box():
    """The lattice in a box periodic along x and y: its steps make ghosts in the arrays."""
    d = box(count=64)
    d["simulation"]["domain"] = {"min": [0.0, 0.0, -0.01], "max": [0.025, 0.025, 0.05]}
    d["simulation"]["periodic"] = ["x", "y"]
    d["particles"][0]["region"] = {"min": [0.0, 0.0, 0.0], "max": [0.025, 0.025, 0.025]}
    return d


def in_a_child(code, timeout=120):
    """Runs code in a fresh interpreter (what kills an interpreter must not kill the test's)."""
    env = dict(os.environ)
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True,
                          timeout=timeout, env=env)


# ---- 10: views never reach freed memory ---------------------------------------------------

def test_a_live_view_refuses_adding_particles():
    w = demmat.scenario_from_dict(box()).build_world()
    positions = w.positions
    before = positions.copy()
    sphere = [{"position": [0.03, 0.03, 0.03], "radius": 0.002}]
    with pytest.raises(BufferError, match="view"):
        w.add_particles(sphere)
    assert w.particle_count == 27
    assert np.array_equal(positions, before)  # the view still reads the engine's live memory
    column = positions[:, 2]  # a view of the view holds the array as well
    del positions
    with pytest.raises(BufferError):
        w.add_particles(sphere)
    del column
    assert w.add_particles(sphere) == 28  # no view left: the arrays may grow
    assert w.positions.shape == (28, 3)
    copied = w.positions.copy()  # a copy is no view
    assert w.add_particles([{"position": [0.04, 0.04, 0.04], "radius": 0.002}]) == 29
    assert copied.shape == (28, 3)


def test_a_live_view_refuses_a_pour_and_a_view_kept_from_the_callback_stops_it():
    s = demmat.scenario_from_dict(pour())
    w = s.build_world()
    ids = w.ids
    with pytest.raises(BufferError, match="view"):
        demmat.run_stages(w, s)
    assert w.step_count == 0
    del ids
    kept = []
    with pytest.raises(BufferError, match="view"):
        demmat.run_stages(w, s, callback=lambda stage, t: kept.append(w.positions), every=10)
    assert len(kept) == 1  # stopped after the callback that kept a view, before the next pour
    kept.clear()
    records = demmat.run_stages(w, s)  # no view: the pour runs to its end
    assert records[-1]["ended_by"] == "duration" and w.particle_count > 100


def test_a_live_view_refuses_the_steps_of_a_world_with_ghosts():
    w = demmat.scenario_from_dict(periodic_box()).build_world()
    v = w.velocities
    with pytest.raises(BufferError, match="view"):
        w.step(10)
    with pytest.raises(BufferError):
        w.contacts()
    del v
    w.step(10)
    assert w.step_count == 10


def test_a_world_without_ghosts_keeps_its_views_across_steps():
    w = demmat.scenario_from_dict(box()).build_world()
    p = w.positions
    address = p.__array_interface__["data"][0]
    z0 = p[:, 2].copy()
    w.step(200)  # a serial world without periodic axes never moves its arrays in a step
    assert w.positions.__array_interface__["data"][0] == address and np.all(p[:, 2] < z0)


# ---- 11: the handlers given back as they were, taken in the main thread only ---------------

class _Sigaction(ctypes.Structure):  # glibc's struct sigaction on Linux
    _fields_ = [("handler", ctypes.c_void_p), ("mask", ctypes.c_ulong * 16), ("flags", ctypes.c_int),
                ("restorer", ctypes.c_void_p)]


SA_RESTORER = 0x04000000  # glibc adds it to every action it installs: no difference to the handling


def os_handler(sig):
    """The handler and flags the kernel has for sig (signal.getsignal only knows Python's record)."""
    libc = ctypes.CDLL(None, use_errno=True)
    action = _Sigaction()
    assert libc.sigaction(sig, None, ctypes.byref(action)) == 0
    return action.handler, action.flags & ~SA_RESTORER


def test_a_run_gives_the_handlers_back_with_their_flags(tmp_path):
    before = {sig: os_handler(sig) for sig in (signal.SIGINT, signal.SIGTERM)}
    demmat.run(KEEL, tmp_path / "run", overrides=KEEL_SMALL)
    assert {sig: os_handler(sig) for sig in (signal.SIGINT, signal.SIGTERM)} == before
    # what that means: Ctrl-C breaks a blocking read (SA_RESTART would restart it)
    read_end, write_end = os.pipe()
    unblock = threading.Timer(5.0, lambda: os.write(write_end, b"x"))
    interrupt = threading.Timer(0.2, lambda: signal.pthread_kill(threading.main_thread().ident, signal.SIGINT))
    unblock.start()
    interrupt.start()
    start = time.monotonic()
    try:
        with pytest.raises(KeyboardInterrupt):
            os.read(read_end, 1)
        assert time.monotonic() - start < 2.0, "Ctrl-C did not break the read"
    finally:
        unblock.cancel()
        interrupt.cancel()
        os.close(read_end)
        os.close(write_end)


def test_runs_in_other_threads_leave_ctrl_c_to_python(tmp_path):
    before = os_handler(signal.SIGINT)
    long = KEEL_SMALL + ["stages.penetrate.duration=0.6"]
    errors = []

    def run(name, overrides):
        try:
            demmat.run(KEEL, tmp_path / name, overrides=overrides)
        except BaseException as e:  # noqa: B902 (reported below)
            errors.append(e)

    first = threading.Thread(target=run, args=("first", KEEL_SMALL))
    second = threading.Thread(target=run, args=("second", long))
    first.start()
    time.sleep(0.3)
    second.start()
    # while they run, Ctrl-C is Python's: the main thread gets KeyboardInterrupt
    time.sleep(0.3)
    with pytest.raises(KeyboardInterrupt):
        signal.pthread_kill(threading.main_thread().ident, signal.SIGINT)
        time.sleep(3)
    first.join()
    second.join()
    assert not errors, errors
    assert os_handler(signal.SIGINT) == before
    with pytest.raises(KeyboardInterrupt):
        signal.pthread_kill(threading.main_thread().ident, signal.SIGINT)
        time.sleep(3)


# ---- 12: SIGTERM ends the script ------------------------------------------------------------

def test_sigterm_ends_a_sweep_after_the_checkpoint(tmp_path):
    out = tmp_path / "run"
    script = f"""
        import demmat
        for E in (1e7, 1e8):
            try:
                demmat.run({KEEL!r}, {str(out)!r}, overrides={KEEL_SMALL!r} + ["stages.penetrate.duration=5.0"],
                           overwrite=True)
            except Exception as e:
                print("went on after", type(e).__name__, e, flush=True)
        print("sweep finished", flush=True)
    """
    child = subprocess.Popen([sys.executable, "-c", textwrap.dedent(script)], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60
        while not (out / "run.json").exists() and time.monotonic() < deadline:  # the run has its handlers
            time.sleep(0.05)
        time.sleep(0.5)
        child.send_signal(signal.SIGTERM)
        stdout, stderr = child.communicate(timeout=60)
    finally:
        child.kill()
    assert "went on" not in stdout and "sweep finished" not in stdout, stdout
    assert child.returncode == -signal.SIGTERM, (child.returncode, stderr)
    assert (out / "checkpoint.bin").exists()
    assert "resume" in stderr  # the command line's word on how to continue


# ---- 15: non-finite numbers refused, the argument named ------------------------------------

def test_non_finite_numbers_are_refused_naming_the_argument():
    w = demmat.scenario_from_dict(box()).build_world()
    with pytest.raises(ValueError, match="velocity"):
        w.set_wall_velocity("floor", [0.0, 0.0, math.nan])
    with pytest.raises(ValueError, match="angular_velocity"):
        w.set_wall_velocity("floor", [0.0, 0.0, 0.0], angular_velocity=[math.inf, 0.0, 0.0])
    assert w.walls[0].velocity == (0.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="E"):
        w.set_material("grain", E=math.nan)
    with pytest.raises(ValueError, match="mu"):
        w.set_material("grain", mu=math.inf)
    assert w.materials[0]["E"] == 1e7
    for key in ("position", "velocity", "angular_velocity"):
        sphere = {"position": [0.03, 0.03, 0.03], "radius": 0.002, key: [0.0, math.nan, 0.0]}
        with pytest.raises(ValueError, match=key):
            w.add_particles([sphere])
    with pytest.raises(ValueError, match="radius"):
        w.add_particles([{"position": [0.03, 0.03, 0.03], "radius": math.nan}])
    forces = w.add_particle_forces()
    with pytest.raises(ValueError, match="forces"):
        forces.set(w.ids.copy(), np.full((27, 3), math.nan))
    with pytest.raises(ValueError, match="dt"):
        w.dt = math.nan
    assert w.particle_count == 27


# ---- 16: dicts that cannot be TOML ----------------------------------------------------------

def test_a_dict_that_contains_itself_or_nests_too_deep_raises():
    child = in_a_child("""
        import demmat
        d = {"simulation": {}}
        d["simulation"]["again"] = d
        try:
            demmat.scenario_from_dict(d)
        except (ValueError, RecursionError) as e:
            print("refused:", e)
        deep = inner = {}
        for _ in range(100000):
            inner["a"] = {}
            inner = inner["a"]
        try:
            demmat.scenario_from_dict(deep)
        except (ValueError, RecursionError) as e:
            print("refused:", str(e)[:200])
        looped = [1]
        looped.append(looped)
        try:
            demmat.scenario_to_toml({"simulation": {"x": looped}})
        except (ValueError, RecursionError) as e:
            print("refused:", e)
    """)
    assert child.returncode == 0, (child.returncode, child.stderr[-2000:])
    lines = child.stdout.splitlines()
    assert len(lines) == 3 and all(line.startswith("refused:") for line in lines), child.stdout
    assert "simulation.again" in lines[0] and "simulation.x.1" in lines[2]


# ---- 14: thread counts bounded as the command line bounds them ------------------------------

def test_thread_counts_are_bounded():
    most = 4 * os.cpu_count()
    child = in_a_child(f"""
        import demmat
        s = demmat.load_scenario({KEEL!r}, {KEEL_SMALL!r})
        for threads in (-1, {most + 1}, 100000):
            for call in (lambda: s.build_world(threads=threads),
                         lambda: demmat.run({KEEL!r}, "/nonexistent/out", threads=threads)):
                try:
                    call()
                    print("accepted", threads)
                except ValueError as e:
                    print("refused:", e)
    """)
    assert child.returncode == 0, (child.returncode, child.stderr[-2000:])
    lines = child.stdout.splitlines()
    assert len(lines) == 6 and all(line.startswith("refused: threads") for line in lines), child.stdout
    assert str(most) in lines[0]
    w = demmat.load_scenario(KEEL, KEEL_SMALL).build_world(threads=0)  # 0: one thread, as the CLI
    assert w.particle_count == 150


# ---- 13: Ctrl-C in World.step within a tenth of a second ------------------------------------

def test_ctrl_c_stops_a_long_step_soon():
    w = demmat.scenario_from_dict(box(count=30000)).build_world()
    w.step(5)
    start = time.monotonic()
    w.step(20)
    per_step = (time.monotonic() - start) / 20
    assert per_step * 2000 > 0.5, "the bed is too small to show a 2000-step chunk"
    sent = []
    timer = threading.Timer(0.3, lambda: sent.append(time.monotonic()) or
                            signal.pthread_kill(threading.main_thread().ident, signal.SIGINT))
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            w.step(10 ** 7)
        waited = time.monotonic() - sent[0]
    finally:
        timer.cancel()
    assert waited < 0.2 + per_step, f"Ctrl-C waited {waited:.2f} s ({per_step * 1e3:.2f} ms a step)"


# ---- 17: the smaller ones -------------------------------------------------------------------

def test_add_particles_refuses_unknown_keys():
    w = demmat.scenario_from_dict(box()).build_world()
    with pytest.raises(ValueError, match="velocty"):
        w.add_particles([{"position": [0.03, 0.03, 0.03], "radius": 0.002, "velocty": [0, 0, 1]}])
    with pytest.raises(ValueError, match="radius"):
        w.add_particles([{"position": [0.03, 0.03, 0.03]}])
    assert w.particle_count == 27


def test_a_callback_without_every_is_called():
    s = demmat.scenario_from_dict(box())
    calls = []
    demmat.run_stages(s.build_world(), s, callback=lambda stage, t: calls.append(t))
    assert len(calls) > 1


def test_paths_and_scenario_objects(tmp_path):
    s = demmat.load_scenario(pathlib.Path(KEEL), KEEL_SMALL)
    assert s.file == KEEL
    with pytest.raises(TypeError, match="path"):
        demmat.run(s, tmp_path / "run")
    w = s.build_world()
    s.save_world(w, tmp_path / "world.bin")
    assert s.load_world(tmp_path / "world.bin").particle_count == 150


def test_a_wall_has_a_repr():
    w = demmat.scenario_from_dict(box()).build_world()
    assert "floor" in repr(w.walls[0]) and "Wall" in repr(w.walls[0])


def test_errors_of_a_dict_cite_the_key_path_without_a_line():
    bad = box()
    bad["materials"]["grain"]["nu"] = 0.7
    with pytest.raises(demmat.ScenarioError) as e:
        demmat.scenario_from_dict(bad, name="my_bed")
    assert str(e.value).startswith("my_bed: materials.grain.nu: "), str(e.value)
    with pytest.raises(demmat.ScenarioError) as e:
        demmat.load_scenario(KEEL, ["materials.grain.E=-5"])
    assert "keel.toml:" in str(e.value)  # a file's errors keep their line


def test_particle_forces_refuse_unknown_and_repeated_ids():
    w = demmat.scenario_from_dict(box()).build_world()
    forces = w.add_particle_forces()
    with pytest.raises(ValueError, match="1000"):
        forces.set(np.array([0, 1000]), np.zeros((2, 3)))
    with pytest.raises(ValueError, match="more than once"):
        forces.set(np.array([3, 3]), np.zeros((2, 3)))
    forces.set(np.array([3, 4]), np.ones((2, 3)))
    assert len(forces) == 2


def test_the_examples_are_executable():
    folder = os.path.join(ROOT, "examples", "python")
    scripts = [f for f in os.listdir(folder) if f.endswith(".py")]
    assert scripts
    for name in scripts:
        path = os.path.join(folder, name)
        assert os.access(path, os.X_OK), f"{name} is not executable"
        with open(path) as f:
            assert f.readline().startswith("#!"), f"{name} has no #! line"


def test_a_lattice_count_that_does_not_fit_is_refused():
    crowded = box()
    crowded["particles"][0]["region"]["max"] = [0.015, 0.015, 0.015]  # 3 x 3 x 3 sites
    crowded["particles"][0]["count"] = 28
    with pytest.raises(demmat.ScenarioError, match=r"particles\[0\]\.region: count = 28 does not fit.* 27 "):
        demmat.scenario_from_dict(crowded)
    assert demmat.scenario_from_dict(box()).check()["particles"] == 27


def test_progress_goes_through_sys_stderr(tmp_path, capsys):
    """A run shows its progress by default, through sys.stderr (a notebook sees nothing that goes
    to the C stream; the default was quiet)."""
    import demmat
    scenario = tmp_path / "long.toml"
    scenario.write_text(_progress_scenario())
    demmat.run(scenario, tmp_path / "out")
    assert "progress: stage" in capsys.readouterr().err
    demmat.run(scenario, tmp_path / "quiet", quiet=True, overrides=["simulation.duration=0.01"])
    assert "progress" not in capsys.readouterr().err


def _progress_scenario():
    # three to four seconds of stepping: a progress line is due every two
    return """
[simulation]
integrator = "verlet"
dt = 1e-6
duration = 0.8
gravity = [0.0, 0.0, -9.81]
[materials.grain]
E = 1e7
nu = 0.3
gamma_n = 20.0
mu = 0.5
density = 2500.0
[[particles]]
kind = "lattice"
material = "grain"
region = { min = [0.0, 0.0, 0.0], max = [0.03, 0.03, 0.03] }
radius = 0.0024
[[walls]]
name = "floor"
type = "plane"
point = [0.0, 0.0, -0.001]
normal = [0.0, 0.0, 1.0]
material = "grain"
"""
