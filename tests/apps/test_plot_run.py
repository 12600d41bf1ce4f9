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
import xml.etree.ElementTree as ElementTree

sys.dont_write_bytecode = True  # no __pycache__ in the source tree

HERE = os.path.dirname(os.path.abspath(__file__))
PLOT_SCRIPT = os.path.join(os.path.dirname(os.path.dirname(HERE)), "apps", "plot_run.py")
CAMPAIGN_SCRIPT = os.path.join(os.path.dirname(PLOT_SCRIPT), "plot_campaign.py")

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


def load_plot_module(path=PLOT_SCRIPT, name="plot_run"):
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def run_plotter(directory, *flags):
    result = subprocess.run([sys.executable, PLOT_SCRIPT, directory] + list(flags),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            universal_newlines=True, timeout=600)
    return result.returncode, result.stdout, result.stderr


def expected_figures(snapshots, fmt="png", gp_fields=True, panels=False):
    names = ["initial", "final", "summary"] + ["step_%04d" % s for s in snapshots]
    names += ["gp_fields"] if gp_fields else []
    names += ["panels"] if panels else []
    return ["%s.%s" % (name, fmt) for name in names]


def expected_pngs(snapshots, gp_fields=True):
    return expected_figures(snapshots, "png", gp_fields)


def check_pdf(path):
    assert os.path.isfile(path), "missing %s" % path
    with open(path, "rb") as stream:
        data = stream.read()
    assert data.startswith(b"%PDF-"), "%s does not start with %%PDF" % path
    assert data.rstrip().endswith(b"%%EOF"), "%s is cut short" % path
    assert b"CreationDate" not in data, "%s carries a timestamp" % path


def check_svg(path):
    assert os.path.isfile(path), "missing %s" % path
    root = ElementTree.parse(path).getroot()  # raises on malformed XML
    assert root.tag.endswith("svg"), "%s: root element %s" % (path, root.tag)
    assert len(list(root.iter())) > 100, "%s has almost no elements: blank figure?" % path
    with open(path, "rb") as stream:
        assert b"<dc:date>" not in stream.read(), "%s carries a date" % path


def check_figure(path):
    {"png": check_png, "pdf": check_pdf, "svg": check_svg}[path.rsplit(".", 1)[1]](path)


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


def test_world_edge_is_no_obstacle(module):
    """The bounds make the SDF 0 on the border (negative at the corners): not drawn as an
    obstacle; an obstacle touching the border stays one."""
    xs = np.linspace(0.0, 10.0, 21)
    X, Y = np.meshgrid(xs, xs)
    edge = np.minimum(np.minimum(X, 10.0 - X), np.minimum(Y, 10.0 - Y))
    sdf = np.minimum(edge, np.hypot(X - 5.0, Y - 5.0) - 1.0)
    sdf[0, 0] = sdf[-1, -1] = -0.01
    cleaned = module.obstacles_only(sdf)
    assert np.array_equal(cleaned[1:-1, 1:-1], sdf[1:-1, 1:-1])
    assert np.all(cleaned[[0, -1], :] > 0) and np.all(cleaned[:, [0, -1]] > 0), cleaned
    wall = np.minimum(sdf, X - 2.0)  # a wall along the left border, 2 m thick
    cleaned = module.obstacles_only(wall)
    assert np.all(cleaned[:, 0] < 0), "a real obstacle on the border was removed"


def test_full_run(work):
    directory = os.path.join(work, "bitstar_point")
    info = plot_fixture.make_run(directory, steps=FIXTURE_STEPS)
    code, out, err = run_plotter(directory)
    assert code == 0, "plotter failed (%d): %s" % (code, err)
    total = len(info["snapshots"]) + 4  # initial, snapshots, final, summary, gp_fields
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

    directory = fresh("bad_gp_field")
    path = os.path.join(directory, "fields", "sigma_step_%04d.csv" % FIXTURE_STEPS)
    with open(path) as stream:
        lines = stream.readlines()
    with open(path, "w") as stream:
        stream.writelines(lines[:-1])
    expect_failure(directory, ["sigma_step_%04d.csv" % FIXTURE_STEPS, "ny = 100"], module)


def run_options(module, directory, *flags):
    """main() in process; argparse's exit (bad options) is returned as its status."""
    stderr = io.StringIO()
    with contextlib.redirect_stderr(stderr):
        try:
            code = module.main([directory, "--quiet", "--no-animation"] + list(flags))
        except SystemExit as exit_:
            code = exit_.code
    return code, stderr.getvalue()


def test_formats(work):
    """--format png,pdf,svg writes every figure in each, valid, and the same bytes twice."""
    directory = os.path.join(work, "formats")
    info = plot_fixture.make_run(directory, steps=8)
    flags = ["--no-animation", "--quiet", "--format", "png,pdf,svg", "--panels",
             "triggers=0,1,2,end"]
    code, _, err = run_plotter(directory, *flags)
    assert code == 0, "plotter failed (%d): %s" % (code, err)
    for fmt in ("png", "pdf", "svg"):
        for name in expected_figures(info["snapshots"], fmt, panels=True):
            check_figure(os.path.join(directory, "figures", name))
    copy = os.path.join(work, "formats_again")
    shutil.copytree(directory, copy, ignore=shutil.ignore_patterns("figures"))
    code, _, err = run_plotter(copy, *flags)
    assert code == 0, err
    for fmt in ("pdf", "svg"):
        for name in expected_figures(info["snapshots"], fmt, panels=True):
            with open(os.path.join(directory, "figures", name), "rb") as a, \
                    open(os.path.join(copy, "figures", name), "rb") as b:
                assert a.read() == b.read(), "%s differs between identical runs" % name
    code, _, err = run_plotter(copy, "--format", "png,tiff")
    assert code == 2 and "tiff" in err, (code, err)


def test_colour_range(module, work):
    """--color-range LO HI is the colour scale of every map: snapshot figures and panels."""
    import matplotlib.pyplot as plt

    directory = os.path.join(work, "colour_range")
    plot_fixture.make_run(directory, steps=8)
    code, err = run_options(module, directory, "--color-range", "5", "45", "--panels",
                            "steps=0,4,end")
    assert code == 0, err
    assert os.path.isfile(os.path.join(directory, "figures", "panels.png"))
    run = module.Run(directory)
    for colour_range in ((5.0, 45.0), (-2.5, 120.0)):
        scene = module.Scene(run, (0.0, 80.0), colour_range)
        assert scene.levels[0] == colour_range[0] and scene.levels[-1] == colour_range[1], (
            scene.levels)
        for step in (0, 4, 8):
            fig = plt.figure()
            belief, _ = run.belief(step)
            _, cbar = module.draw_state(fig, scene, step, "snapshot", belief, step)
            low, high = cbar.ax.get_ylim()
            assert abs(low - colour_range[0]) < 1e-9 and abs(high - colour_range[1]) < 1e-9, (
                "step %d: colour bar %s, expected %s" % (step, (low, high), colour_range))
            plt.close(fig)
        panels = module.select_panels(run, "steps", [0, 4, "end"])
        fig, axes, cbar = module.draw_panels(scene, panels, run.belief)
        assert len(axes) == 3
        assert np.allclose(cbar.ax.get_ylim(), colour_range), cbar.ax.get_ylim()
        plt.close(fig)
    # Default: the run's own range, which covers every belief drawn.
    scene = module.Scene(run, (0.0, 80.0))
    assert scene.levels[0] <= 0.0 and scene.levels[-1] >= 80.0, scene.levels
    for flags, fragment in ((["--color-range", "40", "10"], "less than"),
                            (["--color-range", "40,10"], "less than"),
                            (["--color-range", "1"], "two numbers"),
                            (["--color-range", "a", "b"], "two numbers")):
        code, err = run_options(module, directory, *flags)
        assert code == 2 and fragment in err, (flags, code, err)
    code, err = run_options(module, directory, "--color-range=0,50")
    assert code == 0, err


def test_panels(module, work):
    """--panels picks snapshots by trigger count, step or time, and names what exists."""
    directory = os.path.join(work, "panels_bitstar")
    info = plot_fixture.make_run(directory, steps=30)
    assert info["triggers"] == [7, 17], info["triggers"]
    old = os.path.join(work, "panels_bitstar_old")  # steps.csv without trigger_count
    plot_fixture.make_run(old, steps=30, trigger_columns=False, gp_fields=False)
    for source in (directory, old):
        run = module.Run(source)
        assert run.trigger_steps == [7, 17], (source, run.trigger_steps)
        panels = module.select_panels(run, "triggers", [0, 1, 2, "end"])
        assert [p["step"] for p in panels] == [0, 7, 17, 30], panels
        assert [p["kind"] for p in panels] == ["initial", "snapshot", "snapshot", "final"]
        assert panels[2]["title"].startswith("After 2 replanning triggers"), panels[2]
    run = module.Run(directory)
    assert [p["step"] for p in module.select_panels(run, "steps", [3, 12])] == [3, 12]
    assert [p["step"] for p in module.select_panels(run, "times", [7.5, 30.0])] == [7, 30]
    assert module.parse_panel_spec("triggers=0, 2,end") == ("triggers", [0, 2, "end"])
    assert module.parse_panel_spec("times=1.5") == ("times", [1.5])

    code, err = run_options(module, old, "--panels", "triggers=0,2,end")
    assert code == 0, err
    assert os.path.isfile(os.path.join(old, "figures", "panels.png"))
    assert not os.path.exists(os.path.join(old, "figures", "gp_fields.png")), (
        "gp_fields drawn without mean/sigma files")

    fresh = os.path.join(work, "panels_unknown")
    shutil.copytree(directory, fresh)
    code, err = run_options(module, fresh, "--panels", "triggers=0,3")
    assert code == 2, (code, err)
    for fragment in ("triggers=0,3", "2 replanning triggers", "not 3",
                     "0 (initial plan, step 0), 1 (step 7), 2 (step 17), end"):
        assert fragment in err, "stderr %r lacks %r" % (err, fragment)
    assert not os.path.exists(os.path.join(fresh, "figures")), "figures written anyway"
    for flags, fragment in ((["--panels", "steps=99"], "step 99 is not a step"),
                            (["--panels", "times=31"], "outside the run"),
                            (["--panels", "frames=1"], "expected triggers="),
                            (["--panels", "steps=1.5"], "neither an integer"),
                            (["--panels", "steps=-1"], ">= 0")):
        code, err = run_options(module, fresh, *flags)
        assert code == 2 and fragment in err, (flags, code, err)

    igpmp2 = os.path.join(work, "panels_igpmp2")
    plot_fixture.make_run(igpmp2, steps=12, robot="car", planner="igpmp2")
    code, err = run_options(module, igpmp2, "--panels", "triggers=1")
    assert code == 2 and "no replanning triggers" in err and "steps=" in err, (code, err)
    code, err = run_options(module, igpmp2, "--panels", "times=0,6,end")
    assert code == 0, err
    check_png(os.path.join(igpmp2, "figures", "panels.png"))


def test_campaign_legend(work):
    """plot_campaign.py's planning-time figure names every variant, also those without timed
    replans; --format writes each figure in each format."""
    import matplotlib.pyplot as plt

    module = load_plot_module(CAMPAIGN_SCRIPT, "plot_campaign")
    directory = os.path.join(work, "campaign")
    variants = plot_fixture.make_campaign(directory)
    campaign = module.Campaign(directory)
    fig = module.plot_timing(campaign)
    labels = [text.get_text() for text in fig.axes[0].get_legend().get_texts()]
    # One bin of GP sizes: a median line of one point, visible only by its marker.
    short = [line for line in fig.axes[0].get_lines() if line.get_label() == "short"]
    assert len(short) == 1 and len(short[0].get_xdata()) == 1, short
    assert short[0].get_marker() == "o", short[0].get_marker()
    plt.close(fig)
    for variant in variants:
        assert any(label == variant or label.startswith(variant + " (") for label in labels), (
            "variant %s missing from the legend %s" % (variant, labels))
    assert "never (no replans)" in labels, labels
    assert "broken (no completed runs)" in labels, labels
    result = subprocess.run([sys.executable, CAMPAIGN_SCRIPT, directory, "--quiet", "--format",
                             "svg,pdf"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            universal_newlines=True, timeout=600)
    assert result.returncode == 0, result.stderr
    for name in ("exposure", "path_length_ratio", "planning_time_vs_samples",
                 "safety_vs_length"):
        check_svg(os.path.join(directory, "figures", name + ".svg"))
        check_pdf(os.path.join(directory, "figures", name + ".pdf"))
        assert not os.path.exists(os.path.join(directory, "figures", name + ".png"))
    result = subprocess.run([sys.executable, CAMPAIGN_SCRIPT, directory, "--format", "jpg"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            universal_newlines=True, timeout=600)
    assert result.returncode == 2 and "jpg" in result.stderr, result.stderr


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
        tests.append(("the world's edge is no obstacle",
                      lambda: test_world_edge_is_no_obstacle(module)))
        state = {}

        def full():
            state["dir"], state["info"] = test_full_run(work)

        tests.append(("full run: every figure and the animation", full))
        tests.append(("deterministic output, --quiet, --no-animation",
                      lambda: test_deterministic_and_flags(state["dir"], state["info"], work)))
        tests.append(("car robot with iGPMP2", lambda: test_car_igpmp2(work)))
        tests.append(("bad inputs exit 2 naming the file",
                      lambda: test_bad_inputs(state["dir"], work, module)))
        tests.append(("--format png,pdf,svg: valid, deterministic files",
                      lambda: test_formats(work)))
        tests.append(("--color-range: one colour scale on every map",
                      lambda: test_colour_range(module, work)))
        tests.append(("--panels by trigger, step and time; unknown ones named",
                      lambda: test_panels(module, work)))
        tests.append(("campaign planning-time legend names every variant; --format",
                      lambda: test_campaign_legend(work)))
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
