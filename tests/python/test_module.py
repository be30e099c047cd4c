"""The demmat Python module against the command line and the engine (docs/python.md).

Run by CTest (tests/CMakeLists.txt: python_module) with DEMMAT_EXE naming the demmat command
and build/python first on sys.path; `pytest tests/python` works the same after the README's
set-up command.
"""
import filecmp
import os
import resource
import signal
import subprocess
import threading
import time

import numpy as np
import pytest

import demmat

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EXE = os.environ.get("DEMMAT_EXE", os.path.join(ROOT, "build", "demmat"))
EXAMPLE = os.path.join(ROOT, "examples", "table1_test1_particle.toml")
KEEL = os.path.join(ROOT, "examples", "keel.toml")
# the keel slab, small and short: 150 spheres, a 0.3 s settle and a 0.05 s penetration
KEEL_SMALL = ["particles.0.count=150", "stages.settle.duration=0.3", "stages.penetrate.duration=0.05",
              "output.vtk_interval=0.02"]


def box(**simulation):
    """A few spheres above a floor, as a dict with the TOML's keys."""
    return {
        "simulation": {"integrator": "verlet", "dt": 1e-5, "duration": 0.02, "gravity": [0.0, 0.0, -9.81],
                       **simulation},
        "materials": {"grain": {"E": 1e7, "nu": 0.3, "gamma_n": 50.0, "mu": 0.3, "density": 2500.0}},
        "particles": [{"kind": "lattice", "material": "grain", "count": 27, "radius": 0.002,
                       "region": {"min": [0.0, 0.0, 0.0], "max": [0.015, 0.015, 0.015]}}],
        "walls": [{"name": "floor", "type": "plane", "point": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 1.0],
                   "material": "grain"}],
    }


def cli(*args):
    return subprocess.run([EXE, *args], capture_output=True, text=True)


def same_outputs(a, b):
    """Every file the two runs wrote, byte for byte, but the two that name the process
    (run.json's wall times and resume.toml's pid)."""
    names = sorted(set(os.listdir(a)) | set(os.listdir(b)))
    compared = [n for n in names if n not in ("run.json", "resume.toml", ".demmat.lock")]
    match, mismatch, errors = filecmp.cmpfiles(a, b, compared, shallow=False)
    assert not mismatch and not errors, f"differ: {mismatch}, missing: {errors}"
    assert len(match) > 3
    return match


# ---- scenarios ------------------------------------------------------------------------------

def test_check_reports_what_the_command_line_prints():
    s = demmat.load_scenario(KEEL, ["materials.grain.E=1e8", "simulation.dt=1e-6"])
    report = s.check()
    printed = cli("check", KEEL, "--set", "materials.grain.E=1e8", "--set", "simulation.dt=1e-6").stdout
    assert report["report"] in printed  # check prints the report, then its warnings and "ok"
    assert report["particles"] == 600 and report["walls"] == 6
    assert f"dt = {report['dt_s']:.4g} s" in printed
    assert report["collision_time_s"] / report["dt_s"] > 30
    assert report["refusals"] == []


def test_a_dict_is_validated_as_a_file_is():
    s = demmat.scenario_from_dict(box(), name="box")
    assert s.check()["particles"] == 27
    bad = box()
    bad["materials"]["grain"]["nu"] = 0.7
    with pytest.raises(demmat.ScenarioError, match=r"materials\.grain\.nu"):
        demmat.scenario_from_dict(bad)
    typo = box()
    typo["simulation"]["dtt"] = 1.0
    with pytest.raises(ValueError, match="dtt"):  # ScenarioError is a ValueError
        demmat.scenario_from_dict(typo)
    with pytest.raises(demmat.ScenarioError, match="simulation.dt"):
        demmat.scenario_from_dict(box(), overrides=["simulation.dt=-1"])


def test_a_bad_file_names_the_file_and_key():
    with pytest.raises(demmat.ScenarioError, match="keel.toml.*materials.grain.E"):
        demmat.load_scenario(KEEL, ["materials.grain.E=-5"])
    with pytest.raises(demmat.ScenarioError, match="no_such_file.toml"):
        demmat.load_scenario("no_such_file.toml")


def test_a_refused_time_step_is_reported():
    report = demmat.load_scenario(KEEL, ["materials.grain.E=1e11"]).check()  # dt = 1e-5 at E = 1e11
    assert report["refusals"] and "T_c/5" in report["refusals"][0]


# ---- whole runs -----------------------------------------------------------------------------

def test_a_run_writes_what_the_command_line_writes(tmp_path):
    demmat.run(KEEL, tmp_path / "py", overrides=KEEL_SMALL)
    args = ["run", KEEL, "-q", "-o", str(tmp_path / "cli")]
    for o in KEEL_SMALL:
        args += ["--set", o]
    assert cli(*args).returncode == 0
    files = same_outputs(tmp_path / "py", tmp_path / "cli")
    assert "series.csv" in files and "particles.pvd" in files


def test_run_errors_become_exceptions(tmp_path):
    with pytest.raises(demmat.ScenarioError, match="materials.grain.nu"):
        demmat.run(KEEL, tmp_path / "bad", overrides=["materials.grain.nu=0.7"])
    assert not (tmp_path / "bad" / "series.csv").exists()
    with pytest.raises(demmat.ScenarioError, match="T_c/5"):
        demmat.run(KEEL, tmp_path / "dt", overrides=["materials.grain.E=1e11"])


def test_an_unstable_run_raises_unstable(tmp_path):
    # a time step far above T_c, forced past the refusal: the overlap guard stops it
    with pytest.raises(demmat.Unstable, match="step"):
        demmat.run(KEEL, tmp_path / "boom", overrides=KEEL_SMALL + ["simulation.dt=2e-3", "stages.settle.dt=2e-3"],
                   force=True)


def test_ctrl_c_stops_cleanly_and_resume_finishes_the_same_run(tmp_path):
    whole = tmp_path / "whole"
    demmat.run(KEEL, whole, overrides=KEEL_SMALL + ["stages.penetrate.duration=2.0"])
    cut = tmp_path / "cut"
    handler = signal.getsignal(signal.SIGINT)
    timer = threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            demmat.run(KEEL, cut, overrides=KEEL_SMALL + ["stages.penetrate.duration=2.0"])
    finally:
        timer.cancel()
    assert (cut / "checkpoint.bin").exists()
    # Python's own Ctrl-C handling is back once the run has ended
    assert signal.getsignal(signal.SIGINT) is handler
    demmat.resume(cut)
    same_outputs(whole, cut)


def test_checkpoint_round_trip(tmp_path):
    whole, cut = tmp_path / "whole", tmp_path / "cut"
    demmat.run(KEEL, whole, overrides=KEEL_SMALL)
    # the command line's test hook kills the run at a step as SIGKILL would, after a checkpoint
    args = ["run", KEEL, "-q", "-o", str(cut), "--checkpoint-every", "5000", "--kill-at-step", "22000"]
    for o in KEEL_SMALL:
        args += ["--set", o]
    assert cli(*args).returncode == 137
    demmat.resume(cut)
    same_outputs(whole, cut)


# ---- worlds and views -----------------------------------------------------------------------

def test_views_are_the_engines_memory():
    w = demmat.scenario_from_dict(box()).build_world()
    p = w.positions
    assert p.shape == (27, 3) and p.dtype == np.float64
    assert not p.flags.writeable and w.velocities.flags.writeable
    with pytest.raises(ValueError):
        p[0, 0] = 1.0
    address = p.__array_interface__["data"][0]
    z0 = p[:, 2].copy()
    w.step(200)
    assert w.positions.__array_interface__["data"][0] == address  # no copy, no reallocation
    assert np.all(p[:, 2] < z0)  # the old view sees the engine move the spheres (falling)
    # writing a velocity changes what the engine integrates
    v = w.velocities
    before = w.positions[:, 0].copy()
    v[:, 0] = 1.0
    w.step(10)
    assert np.allclose(w.positions[:, 0] - before, 10 * w.dt * 1.0, rtol=1e-6)


def test_a_world_steps_like_a_run(tmp_path):
    """step(n) on a world built from a scenario is the engine's step: energies and walls read
    back, a stage run stops from the callback."""
    s = demmat.scenario_from_dict(box(duration=0.05))
    w = s.build_world()
    floor = w.walls[0]
    assert floor.name == "floor"
    pressed = 0.0
    for _ in range(3000):  # the bottom layer falls 1.5 mm onto the floor and bounces
        w.step()
        pressed = min(pressed, floor.force[2])
    assert pressed < 0  # the spheres pressed on the floor (the force of the particles on it)
    e = w.energies()
    assert e["kinetic"] > 0 and abs(e["total"] - sum(e[k] for k in ("kinetic", "rotational", "gravitational", "elastic"))) < 1e-12
    o = w.observables()  # the series' pass: the same sums as energies(), bit for bit
    assert o["kinetic"] == e["kinetic"] and o["rotational"] == e["rotational"]
    assert o["particles"] == w.particle_count and o["mass"] > 0
    lo, hi = o["bounds"]
    assert all(lo[a] <= w.positions[:, a].min() and w.positions[:, a].max() <= hi[a] for a in range(3))
    calls = []
    w2 = s.build_world()
    demmat.run_stages(w2, s, callback=lambda name, t: calls.append(t) or len(calls) < 3, every=100)
    assert len(calls) == 3 and w2.step_count == 300


def test_no_leak_over_many_worlds():
    s = demmat.scenario_from_dict(box())
    def rss_kb():
        with open("/proc/self/statm") as f:
            return int(f.read().split()[1]) * resource.getpagesize() // 1024
    for _ in range(500):  # warm-up: allocator pools
        s.build_world().positions
    start = rss_kb()
    for _ in range(10000):
        w = s.build_world()
        w.positions, w.walls
        del w
    grown = rss_kb() - start
    # a world of 27 spheres holds about 100 KB: a leaked world each time would grow by ~1 GB
    assert grown < 20 * 1024, f"resident memory grew by {grown} KB over 10^4 worlds"


def test_contacts_walls_pours_and_checkpoints(tmp_path):
    # Without damping the law reads no velocity but through the spring's history, which
    # contacts() does not advance: its forces are then the step's own (the damping would be
    # evaluated at the end-of-step velocity, not Verlet's half-step one), and the floor's force
    # is minus their sum to round-off (another order of summation).
    elastic = box(duration=0.05)
    elastic["materials"]["grain"]["gamma_n"] = 0.0
    elastic["particles"][0]["velocity_jitter"] = 0.3
    w = demmat.scenario_from_dict(elastic).build_world()
    for _ in range(5000):  # until spheres slide on the floor, their springs stretched
        w.step()
        c = w.contacts()
        on_floor = c["j"] == -1
        if on_floor.sum() > 2 and np.abs(c["tangential_force"][on_floor]).max() > 0:
            break
    assert on_floor.sum() > 2 and c["normal_force"].shape == (len(c["i"]), 3)
    assert np.abs(c["tangential_force"][on_floor]).max() > 0
    total = (c["normal_force"][on_floor] + c["tangential_force"][on_floor]).sum(axis=0)
    assert np.allclose(total, -np.array(w.walls[0].force), rtol=1e-12, atol=1e-15)
    # the contact point at the lever arm R - h/2 of eq 5 from the centre: h/2 into the floor
    assert np.all(c["overlap"] > 0)
    assert np.allclose(c["point"][on_floor][:, 2], -0.5 * c["overlap"][on_floor], rtol=0, atol=1e-15)

    s = demmat.scenario_from_dict(box(duration=0.05))
    w = s.build_world()
    while w.walls[0].force[2] == 0.0:
        w.step()

    w.set_wall_velocity("floor", [0.0, 0.0, 0.01])
    z0 = w.contacts()["point"][:, 2].min()
    w.step(100)
    assert w.walls[0].velocity == (0.0, 0.0, 0.01)
    with pytest.raises(KeyError, match="floor"):
        w.set_wall_velocity("flor", [0, 0, 0])

    n = w.particle_count
    assert w.add_particles([{"position": [0.03, 0.03, 0.03], "radius": 0.002}]) == n + 1
    assert w.ids.max() == n  # a fresh id, above every other

    # a hand-driven world saved, stepped on, and restored: the same bits
    path = str(tmp_path / "world.bin")
    s.save_world(w, path)
    w.step(500)
    again = s.load_world(path)
    again.step(500)
    assert np.array_equal(again.positions, w.positions) and np.array_equal(again.velocities, w.velocities)
    other = demmat.scenario_from_dict(box(duration=0.07))
    with pytest.raises(RuntimeError, match="scenario"):
        other.load_world(path)


def test_a_force_from_python_and_series_as_columns(tmp_path):
    one = box(gravity=[0.0, 0.0, 0.0])
    one["particles"] = [{"kind": "lattice", "material": "grain", "count": 1, "radius": 0.002,
                         "region": {"min": [0.0, 0.0, 0.01], "max": [0.004, 0.004, 0.014]}}]
    w = demmat.scenario_from_dict(one).build_world()
    push = w.add_particle_forces()
    f = 1e-4  # N along x, on a free sphere: x = x0 + F t^2 / (2 m), exact for velocity Verlet
    push.set(w.ids.copy(), np.array([[f, 0.0, 0.0]]))
    x0, m = w.positions[0, 0], w.masses[0]
    w.step(1000)
    assert len(push) == 1
    assert abs(w.positions[0, 0] - x0 - f * w.time ** 2 / (2 * m)) < 1e-12
    with pytest.raises(ValueError):
        push.set(np.array([0, 1]), np.zeros((1, 3)))
    push.clear()
    v = w.velocities[0, 0]
    w.step(1)  # velocity Verlet's second half-kick is the last step's force's
    assert w.velocities[0, 0] == pytest.approx(v + f * w.dt / (2 * m), rel=1e-12)
    v = w.velocities[0, 0]
    w.step(10)
    assert w.velocities[0, 0] == v  # no force: no change

    demmat.run(KEEL, tmp_path / "run", overrides=KEEL_SMALL)
    series = demmat.read_series(tmp_path / "run")
    assert series["stage"][-1] == "penetrate" and series["time"].dtype == np.float64
    assert len(series["keel_fy"]) == len(series["time"]) > 100


def test_a_material_changed_between_steps(tmp_path):
    elastic = box(duration=0.05)
    elastic["materials"]["grain"]["gamma_n"] = 0.0  # F_n is then Hertz's alone (eq 20)
    s = demmat.scenario_from_dict(elastic)
    w = s.build_world()
    assert w.materials[0]["name"] == "grain" and w.materials[0]["E"] == 1e7 and w.materials[0]["e"] is None
    assert w.materials[0]["G"] == pytest.approx(1e7 / 2.6, rel=1e-15)
    while w.walls[0].force[2] == 0.0:
        w.step()
    w.set_material("grain", E=4e7, mu=0.1)
    assert w.materials[0]["E"] == 4e7 and w.materials[0]["mu"] == 0.1
    assert w.materials[0]["G"] == pytest.approx(4e7 / 2.6, rel=1e-15)  # derived again
    w.step(3)
    # the steps' force pass used the new E: the floor carries minus the sum of contacts whose
    # normal force is 4/3 E* R^(1/2) h^(3/2) with E* = E / (2 (1 - nu^2)) of eq 19
    c = w.contacts()
    on_floor = c["j"] == -1
    assert on_floor.any()
    e_star = 4e7 / (2 * (1 - 0.3 ** 2))
    expected = 4.0 / 3.0 * e_star * np.sqrt(0.002) * c["overlap"][on_floor] ** 1.5
    assert np.allclose(c["normal_force"][on_floor][:, 2], expected, rtol=1e-12, atol=0)
    total = (c["normal_force"][on_floor] + c["tangential_force"][on_floor]).sum(axis=0)
    assert np.allclose(total, -np.array(w.walls[0].force), rtol=1e-12, atol=1e-15)
    # refused, the material unchanged: a density, a key the scenario does not know, a value
    for bad, message in [({"density": 3000.0}, "density"), ({"young": 1e8}, "no key 'young'"),
                         ({"nu": 0.6}, "Poisson"), ({"e": 0.5}, "restitution")]:
        with pytest.raises(ValueError, match=message):
            w.set_material("grain", **bad)
    with pytest.raises(KeyError, match="grain"):
        w.set_material("grian", E=1e8)
    assert w.materials[0]["E"] == 4e7 and w.materials[0]["density"] == 2500.0
    # the checkpoint keeps the change: saved, stepped on, restored, the same bits
    path = str(tmp_path / "world.bin")
    s.save_world(w, path)
    w.step(500)
    again = s.load_world(path)
    assert again.materials[0]["E"] == 4e7
    again.step(500)
    assert np.array_equal(again.positions, w.positions) and np.array_equal(again.velocities, w.velocities)
