#!/usr/bin/python3
"""Tests apps/plot_run.py on the synthetic run of tests/apps/plot_fixture.py.

Run with Debian's interpreter: /usr/bin/python3 tests/apps/test_plot_run.py
Plain asserts; exit status 0 on success, 1 on a failure, 77 (CTest SKIP_RETURN_CODE) when
matplotlib/numpy/PIL are not importable by this interpreter.
"""

import contextlib
import importlib
import importlib.util
import io
import json
import os
import shutil
import subprocess
import sys
import tempfile
import traceback

sys.dont_write_bytecode = True  # no __pycache__ in the source tree

HERE = os.path.dirname(os.path.abspath(__file__))
PLOT_SCRIPT = os.path.join(os.path.dirname(os.path.dirname(HERE)), "apps", "plot_run.py")

try:
    import numpy as np
    from PIL import Image

    importlib.import_module("matplotlib")  # the plotter needs it
except ImportError as error:
    print("SKIP: %s (run with /usr/bin/python3)" % error)
    sys.exit(77)

sys.path.insert(0, HERE)
import plot_fixture  # noqa: E402

FIXTURE_STEPS = 30
MIN_PNG_BYTES = 20000      # a real map figure at 150 dpi is ~100-200 kB; a blank one ~10 kB
MIN_PNG_SIDE_PX = 600      # 6 in at 150 dpi = 900 px
MIN_DISTINCT_COLOURS = 200  # contour fills + antialiasing; a blank or failed plot has few
MIN_GIF_BYTES = 50000
MAX_GIF_BYTES = 5 * 1024 * 1024
GIF_SIDE_PX = (400, 560)    # ~6 in at 80 dpi
FINAL_HOLD_FRAMES = 5


def load_plot_module():
    spec = importlib.util.spec_from_file_location("plot_run", PLOT_SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def run_plotter(directory, *flags):
    result = subprocess.run([sys.executable, PLOT_SCRIPT, directory] + list(flags),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            universal_newlines=True, timeout=600)
    return result.returncode, result.stdout, result.stderr


def expected_pngs(snapshots):
    return ["initial.png", "final.png", "summary.png"] + ["step_%04d.png" % s for s in snapshots]


def check_png(path):
    assert os.path.isfile(path), "missing %s" % path
    assert os.path.getsize(path) >= MIN_PNG_BYTES, "%s is only %d bytes" % (
        path, os.path.getsize(path))
    with Image.open(path) as image:
        image.verify()
    with Image.open(path) as image:
        assert image.format == "PNG", path
        assert min(image.size) >= MIN_PNG_SIDE_PX, "%s is %s px" % (path, image.size)
        colours = image.convert("RGB").getcolors(maxcolors=1 << 20)
        assert colours is not None and len(colours) >= MIN_DISTINCT_COLOURS, (
            "%s has %d colours: blank figure?" % (path, len(colours or [])))
        assert "Software" not in image.info, "%s carries a Software tag" % path


def check_gif(path, frames):
    assert os.path.isfile(path), "missing %s" % path
    size = os.path.getsize(path)
    assert MIN_GIF_BYTES <= size <= MAX_GIF_BYTES, "%s is %d bytes" % (path, size)
    with Image.open(path) as image:
        assert image.format == "GIF", path
        assert GIF_SIDE_PX[0] <= image.size[0] <= GIF_SIDE_PX[1], image.size
        assert GIF_SIDE_PX[0] <= image.size[1] <= GIF_SIDE_PX[1], image.size
        # Pillow may merge the identical hold frames at the end into one longer frame.
        assert frames <= image.n_frames <= frames + FINAL_HOLD_FRAMES, (
            "%s has %d frames, expected %d" % (path, image.n_frames, frames))
        first = np.asarray(image.convert("RGB"))
        image.seek(image.n_frames - 1)
        last = np.asarray(image.convert("RGB"))
        assert np.any(first != last), "animation frames do not change"


def test_frame_selection(module):
    steps = list(range(400))
    chosen = module.select_frames(steps, 150)
    assert len(chosen) <= 150, len(chosen)
    assert chosen[0] == 0 and chosen[-1] == 399, (chosen[0], chosen[-1])
    assert chosen == sorted(set(chosen)), "frames not strictly increasing"
    assert module.select_frames(list(range(150)), 150) == list(range(150))
    chosen = module.select_frames(list(range(151)), 150)
    assert chosen == list(range(0, 151, 2)), chosen
    assert module.select_frames([3, 9], 1) == [9]
    assert module.latest_at_or_before({0: "a", 7: "b", 17: "c"}, 16) == 7
    assert module.latest_at_or_before({5: "a"}, 4) is None


def test_full_run(work):
    directory = os.path.join(work, "bitstar_point")
    info = plot_fixture.make_run(directory, steps=FIXTURE_STEPS)
    code, out, err = run_plotter(directory)
    assert code == 0, "plotter failed (%d): %s" % (code, err)
    total = len(info["snapshots"]) + 3
    assert "figures: %d/%d" % (total, total) in out, out
    assert "animation: wrote" in out, out
    for name in expected_pngs(info["snapshots"]):
        check_png(os.path.join(directory, "figures", name))
    check_gif(os.path.join(directory, "animation.gif"), FIXTURE_STEPS + 1)
    return directory, info


def test_deterministic_and_flags(directory, info, work):
    copy = os.path.join(work, "rerun")
    shutil.copytree(directory, copy, ignore=shutil.ignore_patterns("figures", "animation.gif"))
    code, out, err = run_plotter(copy, "--no-animation", "--quiet")
    assert code == 0, err
    assert out == "", "--quiet printed: %r" % out
    assert not os.path.exists(os.path.join(copy, "animation.gif")), "--no-animation ignored"
    for name in expected_pngs(info["snapshots"]):
        with open(os.path.join(directory, "figures", name), "rb") as a, \
                open(os.path.join(copy, "figures", name), "rb") as b:
            assert a.read() == b.read(), "%s differs between identical runs" % name



def test_car_igpmp2(work):
    directory = os.path.join(work, "igpmp2_car")
    info = plot_fixture.make_run(directory, steps=12, robot="car", planner="igpmp2")
    assert info["triggers"] == []
    # run.json "animation": false must have the effect of --no-animation.
    path = os.path.join(directory, "run.json")
    with open(path) as stream:
        run = json.load(stream)
    run["animation"] = False
    with open(path, "w") as stream:
        json.dump(run, stream)
    code, _, err = run_plotter(directory, "--quiet")
    assert code == 0, "plotter failed (%d): %s" % (code, err)
    for name in expected_pngs(info["snapshots"]):
        check_png(os.path.join(directory, "figures", name))
    assert not os.path.exists(os.path.join(directory, "animation.gif")), "animation: false ignored"


def run_in_process(module, directory, *flags):
    """module.main() with captured stderr: the same code path without interpreter start-up."""
    stderr = io.StringIO()
    with contextlib.redirect_stderr(stderr):
        code = module.main([directory, "--quiet"] + list(flags))
    return code, "", stderr.getvalue()


def expect_failure(directory, fragments, module=None):
    if module is None:
        code, _, err = run_plotter(directory)
    else:
        code, _, err = run_in_process(module, directory)
    assert code == 2, "expected exit 2, got %d; stderr: %s" % (code, err)
    for fragment in fragments:
        assert fragment in err, "stderr %r does not name %r" % (err, fragment)
    assert not os.path.exists(os.path.join(directory, "figures")), (
        "figures written for a bad run directory")


def test_bad_inputs(source, work, module):
    # The first cases run the script as a process (exit status), the rest call main().
    def fresh(name):
        target = os.path.join(work, name)
        shutil.copytree(source, target,
                        ignore=shutil.ignore_patterns("figures", "animation.gif"))
        return target

    expect_failure(os.path.join(work, "does_not_exist"), ["does_not_exist", "does not exist"])

    directory = fresh("no_sdf")
    os.remove(os.path.join(directory, "fields", "sdf.csv"))
    expect_failure(directory, [os.path.join("fields", "sdf.csv"), "missing file"])

    directory = fresh("no_run_json")
    os.remove(os.path.join(directory, "run.json"))
    expect_failure(directory, ["run.json", "missing file"])

    directory = fresh("short_row")
    path = os.path.join(directory, "fields", "true_hazard.csv")
    with open(path) as stream:
        lines = stream.readlines()
    lines[2] = ",".join(lines[2].strip().split(",")[:-1]) + "\n"
    with open(path, "w") as stream:
        stream.writelines(lines)
    expect_failure(directory, ["true_hazard.csv:3", "nx = 100"], module)

    directory = fresh("bad_header")
    path = os.path.join(directory, "steps.csv")
    with open(path) as stream:
        text = stream.read()
    with open(path, "w") as stream:
        stream.write(text.replace("planning_time_ms", "planning_ms", 1))
    expect_failure(directory, ["steps.csv", "planning_time_ms"], module)

    directory = fresh("not_a_number")
    path = os.path.join(directory, "executed.csv")
    with open(path) as stream:
        lines = stream.readlines()
    fields = lines[4].split(",")
    fields[2] = "abc"
    lines[4] = ",".join(fields)
    with open(path, "w") as stream:
        stream.writelines(lines)
    expect_failure(directory, ["executed.csv:5", "abc"], module)

    directory = fresh("no_alpha")
    path = os.path.join(directory, "run.json")
    with open(path) as stream:
        run = json.load(stream)
    del run["alpha"]
    with open(path, "w") as stream:
        json.dump(run, stream)
    expect_failure(directory, ["run.json", "\"alpha\""], module)

    directory = fresh("bad_snapshot")
    path = os.path.join(directory, "run.json")
    with open(path) as stream:
        run = json.load(stream)
    run["snapshot_steps"] = [999]
    with open(path, "w") as stream:
        json.dump(run, stream)
    expect_failure(directory, ["run.json", "999"], module)

    directory = fresh("no_snapshot_belief")
    snapshot = plot_fixture_snapshot(source)
    os.remove(os.path.join(directory, "fields", "belief_step_%04d.csv" % snapshot))
    expect_failure(directory, ["belief_step_%04d.csv" % snapshot], module)

    directory = fresh("no_initial_plan")
    os.remove(os.path.join(directory, "plans", "plan_step_0000.csv"))
    expect_failure(directory, ["plan_step_0000.csv"], module)

    directory = fresh("bad_json")
    with open(os.path.join(directory, "fields", "grid.json"), "w") as stream:
        stream.write("{\"x0\": 0.05,\n \"y0\": }")
    expect_failure(directory, ["grid.json:2", "invalid JSON"], module)


def plot_fixture_snapshot(directory):
    with open(os.path.join(directory, "run.json")) as stream:
        snapshots = json.load(stream)["snapshot_steps"]
    return [s for s in snapshots if s != 0][0]


def main():
    work = tempfile.mkdtemp(prefix="riskplan_plot_test_")
    tests = []
    try:
        module = load_plot_module()
        tests.append(("frame selection", lambda: test_frame_selection(module)))
        state = {}

        def full():
            state["dir"], state["info"] = test_full_run(work)

        tests.append(("full run: every figure and the animation", full))
        tests.append(("deterministic output, --quiet, --no-animation",
                      lambda: test_deterministic_and_flags(state["dir"], state["info"], work)))
        tests.append(("car robot with iGPMP2", lambda: test_car_igpmp2(work)))
        tests.append(("bad inputs exit 2 naming the file",
                      lambda: test_bad_inputs(state["dir"], work, module)))
        failures = 0
        for name, test in tests:
            try:
                test()
                print("PASS %s" % name)
            except Exception:  # report every failing test, not only the first
                failures += 1
                print("FAIL %s" % name)
                traceback.print_exc()
        print("%d/%d passed" % (len(tests) - failures, len(tests)))
        return 1 if failures else 0
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
