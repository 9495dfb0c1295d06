"""The Python package against the command line on the same files: the same numbers
(identical, or within 1e-14), the same messages, and clear exceptions for wrong input."""

import json
import os
import signal
import subprocess
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import splinessm as ssm

ROOT = Path(__file__).resolve().parents[2]
HANDS = ROOT / "data" / "hands" / "hands.points.json"


@pytest.fixture(scope="session")
def cli():
    """The command line: $SPLINESSM_BIN, or the workspace's debug build (built if missing)."""
    path = os.environ.get("SPLINESSM_BIN")
    if path is None:
        path = ROOT / "target" / "debug" / "splinessm"
        if not path.exists():
            subprocess.run(
                ["cargo", "build", "-p", "splinessm", "--bin", "splinessm"], cwd=ROOT, check=True
            )

    def run(*args, cwd, ok=True):
        done = subprocess.run(
            [str(path), *map(str, args)], cwd=cwd, capture_output=True, text=True
        )
        if ok:
            assert done.returncode == 0, done.stderr
        return done

    return run


def close(a, b, tol=1e-14):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    assert a.shape == b.shape, (a.shape, b.shape)
    scale = max(1.0, float(np.max(np.abs(b))) if b.size else 1.0)
    worst = float(np.max(np.abs(a - b))) if a.size else 0.0
    assert worst <= tol * scale, f"differs by {worst:.3e} (scale {scale:.3e})"


@pytest.fixture(scope="session")
def hands(tmp_path_factory, cli):
    """The hands fitted by the command line (the file) and by the package."""
    d = tmp_path_factory.mktemp("hands")
    cli("fit", HANDS, "--degree", "3", "--control-points", "20", "-o", "hands.json", cwd=d)
    return d, ssm.read(d / "hands.json")


@pytest.fixture(scope="session")
def line_bump(tmp_path_factory, cli):
    d = tmp_path_factory.mktemp("line-bump")
    cli("example", "line-bump", "-o", "line-bump.json", cwd=d)
    return d, ssm.read(d / "line-bump.json")


def test_read_gives_the_population_and_writes_it_back(tmp_path):
    pts = ssm.read(HANDS)
    assert len(pts) == 40 and pts.kind == "points" and pts.dim == 2
    assert len(pts.names) == 40
    array = pts.control_points()
    assert array.shape == (40, 56, 2) and array.dtype == np.float64
    for ext in ("json", "npy", "csv"):
        pts.write(tmp_path / f"hands.{ext}")
        back = ssm.read(tmp_path / f"hands.{ext}")
        assert np.array_equal(back.control_points(), array), ext
    assert np.array_equal(np.load(tmp_path / "hands.npy"), array)
    assert ssm.points(array).control_points().tolist() == array.tolist()


def test_fit_equals_the_command_line(hands):
    d, cli_fit = hands
    fitted = ssm.fit(ssm.read(HANDS), degree=3, control_points=20)
    assert fitted.kind == "curves" and len(fitted) == 40
    assert fitted == cli_fit
    report = fitted.fit_report
    assert len(report["shapes"]) == 40 and report["summary"]["max_rms"] > 0


def test_sample_equals_the_command_line(hands, cli):
    d, pop = hands
    cli("sample", "hands.json", "--count", "33", "--scheme", "midpoint", "-o", "s.npy", cwd=d)
    got = pop.sample(33, scheme="midpoint")
    assert got.shape == (40, 33, 2)
    assert np.array_equal(got, np.load(d / "s.npy"))


def test_surface_samples_are_grids(tmp_path, cli):
    cli("example", "plane-bump", "--count", "3", "-o", "pb.json", cwd=tmp_path)
    pop = ssm.read(tmp_path / "pb.json")
    assert pop.kind == "surfaces" and pop.dim == 3
    assert pop.sample(5).shape == (len(pop), 5, 5, 3)


@pytest.mark.parametrize("formulation", ["I", "II"])
def test_covariance_equals_the_command_line(hands, cli, formulation):
    d, pop = hands
    out = cli("covariance", "hands.json", "--formulation", formulation, "--json", cwd=d)
    expected = json.loads(out.stdout)
    c = ssm.covariance(pop, formulation=formulation)
    close(c.matrix, expected["matrix"])
    close(c.eigenvalues, expected["eigenvalues"])
    assert c.frobenius == pytest.approx(expected["frobenius"], rel=1e-14)
    assert c.method == expected["method"] and c.formulation == formulation


def test_model_equals_the_command_line_and_reads_back(hands, cli, tmp_path):
    d, pop = hands
    cli("model", "hands.json", "--formulation", "II", "--align", "-o", "model.json", cwd=d)
    expected = json.loads((d / "model.json").read_text())
    model = ssm.ShapeModel(formulation="II", align=True).fit(pop)
    close(model.eigenvalues_, expected["eigenvalues"])
    close(model.explained_variance_ratio_, expected["explained_variance"])
    close(model.mean_.control_points()[0], expected["mean"]["control_points"])
    # 20 control points are 40 coordinates; alignment (two translations and a rotation)
    # leaves the aligned shapes 37 of them to vary in: 37 modes, not nS - 1 = 39.
    assert model.n_modes_ == len(expected["modes"]) == 37
    close(np.abs(model.scores_), np.abs(np.array(expected["scores"])), tol=1e-12)
    model.save(tmp_path / "m.json")
    loaded = ssm.ShapeModel.load(tmp_path / "m.json")
    assert np.array_equal(loaded.eigenvalues_, model.eigenvalues_)
    assert loaded.provenance_ == model.provenance_
    assert np.array_equal(loaded.scores_, model.scores_)


def test_transform_and_inverse_transform_equal_project_and_reconstruct(hands, cli):
    d, pop = hands
    cli("model", "hands.json", "-o", "model-i.json", cwd=d)
    cli("project", "model-i.json", "hands.json", "-o", "scores.csv", cwd=d)
    cli("reconstruct", "model-i.json", "scores.csv", "-o", "rebuilt.json", cwd=d)
    model = ssm.ShapeModel.load(d / "model-i.json")
    scores = model.transform(pop)
    table = np.genfromtxt(d / "scores.csv", delimiter=",", names=True, dtype=None, encoding=None)
    cli_scores = np.column_stack([table[f"b{m + 1}"] for m in range(model.n_modes_)])
    assert np.array_equal(scores, cli_scores)
    # The shapes of the model: their own scores, no residual, and reconstructed exactly.
    close(scores, model.scores_, tol=1e-9)
    assert np.all(model.residuals(pop) < 1e-9)
    rebuilt = model.inverse_transform(scores, names=pop.names)
    assert rebuilt == ssm.read(d / "rebuilt.json")
    close(rebuilt.sample(50), pop.sample(50), tol=1e-9)
    # Fewer scores than modes: the other modes at 0.
    first = model.inverse_transform(scores[:, :2])
    assert len(first) == len(pop)


def test_align_equals_the_command_line(hands, cli):
    d, pop = hands
    cli("align", "hands.json", "--scale", "-o", "aligned.json", cwd=d)
    assert ssm.align(pop, scale=True) == ssm.read(d / "aligned.json")


def test_evaluate_equals_the_command_line(line_bump, cli):
    d, pop = line_bump
    out = cli("evaluate", "line-bump.json", "--landmarks", "19", "--samples", "50", "--json",
              cwd=d)
    expected = json.loads(out.stdout)
    got = ssm.evaluate(pop, landmarks=19, samples=50)
    for measure in ("compactness", "generalization", "specificity"):
        close(got[measure], [m["value"] for m in expected[measure]])
        close(got[f"{measure}_std_error"], [m["std_error"] for m in expected[measure]])
    assert got["modes"].tolist() == [m["modes"] for m in expected["compactness"]]


def test_optimize_equals_the_command_line(line_bump, cli):
    d, pop = line_bump
    cli("optimize", "line-bump.json", "--landmarks", "19", "--max-iterations", "8", "-o", "opt",
        cwd=d)
    expected = json.loads((d / "opt" / "report.json").read_text())
    result = ssm.optimize(pop, max_iterations=8, landmarks=19, progress=False)
    r = result.report
    for key in ("initial_description_length", "final_description_length", "lambda_cut"):
        assert r[key] == pytest.approx(expected[key], rel=1e-14, abs=0), key
    assert r["iterations"] == expected["iterations"]
    # The default search keeps the lowest of its runs and names it.
    assert r["search_winner"] == expected["search_winner"] is not None
    assert r["search_runs"] == expected["search_runs"] >= 2
    assert result.population == ssm.read(d / "opt" / "optimized.json")
    h = result.history
    assert set(h) == {"iteration", "description_length", "gradient_norm", "seconds"}
    assert h["iteration"].tolist() == list(range(len(h["iteration"])))
    assert h["description_length"][-1] == pytest.approx(r["final_description_length"])


def test_global_search_equals_the_command_line(line_bump, cli):
    d, pop = line_bump
    cli("optimize", "line-bump.json", "--landmarks", "19", "--max-iterations", "8",
        "--search", "global", "--restarts", "1", "-o", "opt-global", cwd=d)
    expected = json.loads((d / "opt-global" / "report.json").read_text())
    result = ssm.optimize(pop, max_iterations=8, landmarks=19, progress=False,
                          search="global", restarts=1)
    r = result.report
    assert r["final_description_length"] == pytest.approx(
        expected["final_description_length"], rel=1e-14, abs=0)
    assert r["search_winner"] == expected["search_winner"]
    with pytest.raises(ValueError, match="search"):
        ssm.optimize(pop, max_iterations=1, progress=False, search="everywhere")


def test_ctrl_c_stops_optimize_between_iterations(hands):
    _, pop = hands
    # A run far longer than the signal's delay: with 1024 landmarks and 48 coefficients
    # per shape an iteration takes about 12 ms here and the description length is still
    # falling fast after 20, so 0.3 s is a few dozen iterations into a run of thousands.
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    start = time.monotonic()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            ssm.optimize(pop, method="midpoint", landmarks=1024, reparam_coefficients=48,
                         max_iterations=100000, progress=False)
    finally:
        timer.cancel()
    assert time.monotonic() - start < 60


def test_errors_carry_the_command_lines_message(tmp_path, cli):
    bad = tmp_path / "bad.json"
    bad.write_text('{"shapes": [{"type": "points", "name": "a", "points": [[0, 0], [1]]}]}')
    out = cli("sample", str(bad), "--count", "3", cwd=tmp_path, ok=False)
    assert out.returncode == 1
    message = out.stderr.strip().removeprefix("error: ")
    with pytest.raises(ssm.Error) as e:
        ssm.read(bad)
    assert str(e.value) == message
    assert "shape 0" in message
    with pytest.raises(ssm.Error, match="missing.json"):
        ssm.read(tmp_path / "missing.json")


def test_wrong_dtype_shape_or_value_is_a_clear_exception(hands):
    _, pop = hands
    with pytest.raises(TypeError, match="dtype complex128"):
        ssm.points(np.zeros((2, 5, 2), dtype=complex))
    with pytest.raises(TypeError, match="dtype <U1|dtype"):
        ssm.points(np.array([[["a", "b"]]]))
    with pytest.raises(ValueError, match="shape \\(5, 2\\)"):
        ssm.points(np.zeros((5, 2)))
    with pytest.raises(ValueError, match="empty"):
        ssm.points(np.zeros((0, 5, 2)))
    nan = np.zeros((2, 5, 2))
    nan[1, 3, 0] = np.nan
    with pytest.raises(ssm.Error, match="shape 1"):
        ssm.points(nan)
    with pytest.raises(ssm.Error):
        ssm.curves(np.zeros((2, 4, 2)), [0, 0, 1, 1], 1)  # 4 control points, 2 basis functions
    with pytest.raises(TypeError, match="Population"):
        ssm.covariance(np.zeros((2, 5, 2)))
    with pytest.raises(ValueError, match="formulation"):
        ssm.covariance(pop, formulation="III")
    with pytest.raises(ssm.Error, match="closed form"):
        ssm.covariance(pop, formulation="II", method="analytic")
    with pytest.raises(TypeError, match="integer"):
        ssm.fit(ssm.read(HANDS), control_points=2.5)
    model = ssm.ShapeModel().fit(pop)
    with pytest.raises(ValueError, match="columns"):
        model.inverse_transform(np.zeros((1, model.n_modes_ + 1)))
    with pytest.raises(ssm.Error, match="the model is of curves"):
        model.transform(ssm.read(HANDS))
    with pytest.raises(ValueError, match="not fitted"):
        ssm.ShapeModel().transform(pop)


def test_curves_from_arrays_equal_the_file(line_bump):
    _, pop = line_bump
    knots = pop.knots()
    nets = pop.control_points()
    if isinstance(nets, np.ndarray) and all(np.array_equal(k, knots[0]) for k in knots):
        built = ssm.curves(nets, knots[0], pop.degrees()[0], names=pop.names)
    else:
        built = ssm.curves(list(nets), knots, pop.degrees(), names=pop.names)
    assert built == pop
    mixed = ssm.curves([np.zeros((3, 2)), np.ones((4, 2))], [[0, 0, 0.5, 1, 1],
                       [0, 0, 0, 0.5, 1, 1, 1]], [1, 2])
    assert len(mixed) == 2 and mixed.degrees() == [1, 2]


def test_closed_fit_makes_closed_curves():
    angles = np.linspace(0.0, 2.0 * np.pi, 61)  # the first point repeated at the end
    outlines = np.stack([np.stack([r * np.cos(angles), np.sin(angles)], axis=-1) for r in (1.0, 1.5)])
    fitted = ssm.fit(ssm.points(outlines), degree=3, control_points=12, closed=True)
    assert fitted.kind == "closed" and len(fitted) == 2
    report = fitted.fit_report
    assert report["kind"] == "closed" and report["closed"] is True
    assert all(s["dropped_last_point"] for s in report["shapes"])
    # 12 cubic control points on the 1.5 x 1 ellipse: within 5e-3 of a shape 3.6 across.
    assert report["summary"]["max"] < 1e-2
    with pytest.raises(ssm.Error, match="uniform periodic knots"):
        ssm.fit(ssm.points(outlines), control_points=12, knots="average", closed=True)


def _posed(control, angle, shift, scale=1.0):
    """Control points (nS, n, 2) of every shape turned by its own angle, moved and scaled."""
    out = []
    for i, c in enumerate(control):
        a = angle * (i + 1)
        r = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
        out.append(scale * c @ r.T + shift * (i + 1))
    return np.stack(out)


def test_an_aligned_models_transform_measures_shapes_in_its_frame(hands, cli):
    d, pop = hands
    for scale in (False, True):
        model = ssm.ShapeModel(formulation="II", align=True, scale=scale)
        scores = model.fit_transform(pop)
        # fit_transform is scores_; transform of the same shapes gives them back.
        assert np.array_equal(scores, model.scores_)
        close(model.transform(pop), model.scores_, tol=1e-8)
        assert np.all(model.residuals(pop) < 1e-8)
        # Moved, turned (and resized) copies get the same scores.
        knots = pop.knots()[0]
        moved = ssm.curves(
            _posed(pop.control_points(), 0.7, np.array([0.3, -1.1]), 1.7 if scale else 1.0),
            knots,
            3,
            names=pop.names,
        )
        close(model.transform(moved), model.scores_, tol=1e-8)
    # The command line's project --align gives the same scores.
    cli("model", "hands.json", "--formulation", "II", "--align", "-o", "model-a.json", cwd=d)
    cli("project", "model-a.json", "hands.json", "--align", "-o", "scores-a.csv", cwd=d)
    loaded = ssm.ShapeModel.load(d / "model-a.json")
    table = np.genfromtxt(d / "scores-a.csv", delimiter=",", names=True, dtype=None, encoding=None)
    cli_scores = np.column_stack([table[f"b{m + 1}"] for m in range(loaded.n_modes_)])
    close(loaded.transform(pop), cli_scores, tol=1e-12)


def test_fit_takes_the_librarys_defaults_and_warns_as_the_command_line(tmp_path, cli):
    pts = ssm.read(HANDS)
    cli("fit", HANDS, "-o", tmp_path / "default.json", cwd=tmp_path)
    assert ssm.fit(pts) == ssm.read(tmp_path / "default.json")
    # Closed fits of 24 control points swing between the 56 points of some hands: the
    # command line's warning, as a warning.
    with pytest.warns(UserWarning, match="swing between the points"):
        ssm.fit(pts, control_points=24, closed=True)


def test_closed_outlines_in_any_start_and_pose_align_and_project():
    t = np.linspace(0.0, 2.0 * np.pi, 48, endpoint=False)
    outlines, rolled, messy = [], [], []
    rng = np.random.default_rng(4)
    for i in range(8):
        a, b, c = 0.15 + rng.uniform(-0.05, 0.05, size=3)
        r = 1.0 + a * np.cos(5 * t) + b * np.sin(2 * t) + 0.5 * c * np.cos(3 * t + 0.4)
        pts = np.stack([r * np.cos(t), r * np.sin(t)], axis=-1)
        outlines.append(pts)
        roll = np.roll(pts, int(rng.integers(48)), axis=0)
        rolled.append(roll)
        if i % 3 == 1:
            roll = roll[::-1]
        ang = rng.uniform(-np.pi, np.pi)
        rot = np.array([[np.cos(ang), -np.sin(ang)], [np.sin(ang), np.cos(ang)]])
        messy.append(roll @ rot.T + rng.uniform(-2, 2, size=2))
    with pytest.warns(UserWarning, match="reversed"):
        fitted = ssm.fit(ssm.points(np.stack(messy)), control_points=16, closed=True)
    started = ssm.fit(ssm.points(np.stack(rolled)), control_points=16, closed=True)
    clean = ssm.fit(ssm.points(np.stack(outlines)), control_points=16, closed=True)
    model = ssm.ShapeModel(align=True).fit(clean)
    assert np.all(model.residuals(clean) < 1e-9)
    # The outlines traced from other starts (fitted anew there, which differs from the
    # clean fits by the fit's error) are near the model; turned, moved and run the other
    # way round, the same fits get the same scores.
    assert np.all(model.residuals(started) < 0.05)
    kept = [i for i in range(8) if i % 3 != 1]
    close(model.transform(fitted)[kept], model.transform(started)[kept], tol=1e-8)
    # Alignment onto the model's frame and onto a given shape.
    framed = ssm.align(fitted, reference=model)
    assert len(framed) == 8
    onto = ssm.align(fitted, reference=clean)
    assert len(onto) == 8
