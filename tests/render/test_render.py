"""`skelcsp render`: pictures are produced, have the asked size, differ where the scene
or the solution differs, and bad input exits 2 without a traceback. No pixel goldens:
only properties that survive a change of colours or camera."""

import json
import subprocess
import sys

import numpy as np
import pytest

from skelcsp.pictures.render import (keyframes, load_result, render_animation, render_domain, render_frames,
                                     render_result, render_scene, result_poses)
from skelcsp.backends.pybullet.studio import Canvas, Camera, write_gif, write_png
from skelcsp.cli import main
from skelcsp.compiler import check, compile_skeleton, options_from
from skelcsp.schemas.errors import SkelcspError
from skelcsp.plugins import open_backend
from skelcsp.schemas.load import builtin

from tests.render.png import difference, read_gif, read_png
from tests.scenes import too_wide_to_grasp

EXAMPLES = builtin("examples")


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "skelcsp", *args], capture_output=True, text=True,
                          timeout=600, cwd=cwd)


def solve(scene=None):
    """An example (default: the built-in one), compiled and checked on PyBullet."""
    compiled = compile_skeleton(scene=scene)
    with open_backend("pybullet", compiled.scene, compiled.model.robots, seed=0) as backend:
        return compiled, check(compiled, backend, options_from("paper"))


@pytest.fixture(scope="module")
def solved():
    """The built-in example, compiled and solved once (about 3 s)."""
    compiled, result = solve()
    assert result.status == "feasible"
    return compiled, result


# -- image primitives ------------------------------------------------------------------
def test_png_round_trip_and_no_temp_file_left(tmp_path):
    img = np.random.default_rng(0).integers(0, 256, (7, 11, 3), dtype=np.uint8)
    path = write_png(tmp_path / "x.png", img)
    assert (read_png(path) == img).all()
    assert [p.name for p in tmp_path.iterdir()] == ["x.png"]


def test_failed_write_leaves_the_old_file_and_no_temp(tmp_path, monkeypatch):
    target = tmp_path / "x.png"
    target.write_bytes(b"old")

    def broken(src, dst):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr("os.replace", broken)
    with pytest.raises(OSError):
        write_png(target, np.zeros((4, 4, 3), np.uint8))
    assert target.read_bytes() == b"old" and [p.name for p in tmp_path.iterdir()] == ["x.png"]


def test_gif_round_trip_keeps_frames_and_durations(tmp_path):
    frames = [np.full((12, 16, 3), c, np.uint8) for c in ((200, 30, 30), (30, 200, 30), (30, 30, 200))]
    path = write_gif(tmp_path / "a.gif", frames, [0.1, 0.1, 0.5])
    back, durations = read_gif(path)
    assert len(back) == 3 and durations == [100, 100, 500]
    assert all(np.abs(a.astype(int) - b.astype(int)).max() <= 8 for a, b in zip(frames, back))
    assert [p.name for p in tmp_path.iterdir()] == ["a.gif"]


def test_text_is_drawn_and_labels_do_not_overlap():
    canvas = Canvas(np.full((120, 200, 3), 255, np.uint8))
    boxes = [canvas.label((100, 60), name, (200, 0, 0)) for name in ("Hpre", "Hgrasp", "Hpost", "Oinit")]
    assert all(b is not None for b in boxes)
    for i, a in enumerate(boxes):
        for b in boxes[i + 1:]:
            assert not (a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]), (a, b)
    assert (canvas.rgb != 255).any()
    assert canvas.label((500, 60), "off", (0, 0, 0)) is None


def test_camera_framing_keeps_every_point_in_view():
    pts = np.array([[x, y, z] for x in (-1.3, 1.3) for y in (-0.4, 0.4) for z in (0.0, 1.1)])
    cam = Camera.framing(pts, 640, 480, azimuth=-70, elevation=45)
    uv = cam.project(pts)
    assert (uv[:, 2] > 0).all()
    assert (uv[:, 0] >= 0).all() and (uv[:, 0] <= 640).all() and (uv[:, 1] >= 0).all() and (uv[:, 1] <= 480).all()
    # framed tightly: the points span most of one axis
    assert max(np.ptp(uv[:, 0]) / 640, np.ptp(uv[:, 1]) / 480) > 0.8


# -- scenes ----------------------------------------------------------------------------
def test_scene_picture_has_the_asked_size_and_shows_something(tmp_path):
    info = render_scene(None, tmp_path / "a.png", size=(320, 200))
    img = read_png(info.paths[0])
    assert img.shape == (200, 320, 3)
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 50   # not a blank picture


def test_scene_pictures_differ_where_scenes_differ(tmp_path):
    a = read_png(render_scene(None, tmp_path / "a.png").paths[0])
    again = read_png(render_scene(None, tmp_path / "again.png").paths[0])
    o3 = read_png(render_scene(EXAMPLES / "table2-O3.yaml", tmp_path / "o3.png").paths[0])
    legend = read_png(render_scene(None, tmp_path / "legend.png", legend=True).paths[0])
    assert a.shape == o3.shape == (480, 640, 3)
    assert difference(a, again) == 0.0          # deterministic
    assert difference(a, o3) > 0.005            # twelve obstacles show
    assert difference(a, legend) > 0.002        # names are drawn


def test_cli_writes_the_scene(tmp_path):
    proc = run("render", "--out", str(tmp_path / "s.png"), "--size", "160x120", "--legend")
    assert proc.returncode == 0, proc.stderr
    assert read_png(tmp_path / "s.png").shape == (120, 160, 3)
    assert proc.stdout.startswith("wrote ") and "pybullet build time" not in proc.stdout


@pytest.mark.parametrize("args, message", [
    (["--size", "12x12"], "out of range"),
    (["--size", "big"], "expected WIDTHxHEIGHT"),
    (["--camera", "0,100"], "elevation"),
    (["--domain-view", "Breech"], "did you mean 'Breach'"),
    (["--scene", "no/such/scene.yaml"], "file not found"),
    (["--result", "no/such/result.json"], "file not found"),
    (["--out", "no/such/dir/x.png"], "cannot write"),
])
def test_bad_input_exits_2(args, message, capsys):
    assert main(["render", *args]) == 2
    assert message in capsys.readouterr().err


def test_bad_result_files_exit_2_with_the_file_named(tmp_path):
    bad = tmp_path / "r.json"
    for text, message in (('{"status": ', "not JSON"), ("[1]", "JSON object"),
                          ('{"status": "feasible", "bindings": {"breach": {"xyz": [0, 0]}}}', "bindings.breach"),
                          ('{"status": "feasible", "bindings": {"x": {"xyz": [0, 0, 0], "quat": [0, 0, 0, 1]}}}',
                           "does not match the skeleton")):
        bad.write_text(text)
        proc = run("render", "--result", str(bad), "--out", str(tmp_path / "r.png"))
        assert proc.returncode == 2 and str(bad) in proc.stderr and message in proc.stderr, proc.stderr
        assert "Traceback" not in proc.stderr
    assert not (tmp_path / "r.png").exists()


# -- solutions -------------------------------------------------------------------------
def test_keyframes_follow_the_skeleton(solved):
    compiled, result = solved
    frames = keyframes(compiled, result_poses(compiled, result.to_dict()))
    assert [f.refs for f in frames] == [
        ["Binit"], ["Breach"], ["Hpre"], ["Hgrasp"], ["Hpost"], ["Hinit"], ["Bplace"],
        ["Hlow"], ["Hplace"], ["Hret", "Oplace"], ["Hinit"]]
    held = [bool(f.held) for f in frames]
    # held from the lift after the grasp until the release at the place pose
    assert held == [False, False, False, False, True, True, True, True, True, False, False]


def test_result_picture_differs_from_the_scene(solved, tmp_path):
    compiled, result = solved
    scene = read_png(render_scene(compiled.scene, tmp_path / "scene.png").paths[0])
    info = render_result(compiled, result, tmp_path / "result.png")
    img = read_png(info.paths[0])
    assert img.shape == scene.shape and info.notes == []
    assert difference(img, scene) > 0.02   # ghosts, markers and labels
    # the saved form renders the same picture as the live one
    saved = tmp_path / "saved.json"
    saved.write_text(json.dumps(result.to_dict()))
    again = render_result(compiled, load_result(saved), tmp_path / "again.png")
    assert difference(read_png(again.paths[0]), img) == 0.0


def test_cli_re_renders_a_saved_result(solved, tmp_path):
    compiled, result = solved
    saved = tmp_path / "saved.json"
    saved.write_text(json.dumps(result.to_dict()))
    proc = run("render", "--result", str(saved), "--out", str(tmp_path / "r.png"), "--size", "320x240")
    assert proc.returncode == 0, proc.stderr
    assert read_png(tmp_path / "r.png").shape == (240, 320, 3)


def test_render_solves_with_the_solver_check_runs(monkeypatch, tmp_path):
    """A solution `render` solves for itself comes from `check`'s solver, switches and all,
    so the picture shows the answer `check` gives."""
    import skelcsp.compiler

    asked, real = [], skelcsp.compiler.check

    def spy(compiled, backend, options, **kwargs):
        asked.append(options)
        return real(compiled, backend, options, **kwargs)

    monkeypatch.setattr(skelcsp.compiler, "check", spy)
    skeleton = str(EXAMPLES / "table2.yaml")
    assert main(["render", skeleton, "--out", str(tmp_path / "a.png"), "--size", "160x120"]) == 0
    assert main(["render", skeleton, "--out", str(tmp_path / "b.png"), "--size", "160x120",
                 "--preset", "lagriffoul", "--seed", "3", "--no-preprocessing"]) == 0
    assert asked == [options_from("skelcsp", seed=0, timeout=None),
                     options_from("lagriffoul", seed=3, timeout=None, preprocessing=False)]


def test_domain_view_numbers_candidates_like_the_result(solved, tmp_path):
    compiled, result = solved
    info = render_domain(compiled, result, "Breach", tmp_path / "d.png")
    rows = result.domains["Breach"]
    assert [r["number"] for r in info.rows] == list(range(1, len(rows) + 1))
    assert [r["status"] for r in info.rows] == [r["status"] for r in rows]
    removed = [r for r in info.rows if r["status"] == "removed"]
    assert removed and all(r["reason"].startswith("reachableBasePose") for r in removed)
    assert read_png(info.paths[0]).shape == (480, 640, 3)
    other = render_domain(compiled, result, "Oplace", tmp_path / "o.png")
    assert difference(read_png(other.paths[0]), read_png(info.paths[0])) > 0.05


def test_cli_domain_view_lists_reasons(solved, tmp_path):
    compiled, result = solved
    saved = tmp_path / "saved.json"
    saved.write_text(json.dumps(result.to_dict(domains=True)))
    proc = run("render", "--result", str(saved), "--domain-view", "BREACH", "--out", str(tmp_path / "d.png"))
    assert proc.returncode == 0, proc.stderr
    lines = [l for l in proc.stdout.splitlines() if l.strip()[:1].isdigit()]
    assert len(lines) == 16
    assert any("removed" in l and "collides with table01" in l for l in lines)
    assert (tmp_path / "d.png").exists()


def test_domain_view_of_a_domain_sampling_left_empty_says_why(tmp_path, capsys):
    scene = too_wide_to_grasp(tmp_path)
    out = tmp_path / "d.png"
    assert main(["render", "--scene", str(scene), "--domain-view", "Hgrasp", "--out", str(out), "--size", "160x120"]) == 0
    first = capsys.readouterr().out.splitlines()[0]
    assert first.startswith("domain of Hgrasp (hand_pose), 0 candidates (no pair of faces of object03")
    assert out.exists()


def test_frames_one_per_key_pose(solved, tmp_path):
    compiled, result = solved
    info = render_frames(compiled, result, tmp_path / "frames", size=(320, 240))
    names = [p.name for p in info.paths]
    assert names[0] == "000-initial.png" and names[1] == "001-Breach.png" and len(names) == 11
    imgs = [read_png(p) for p in info.paths]
    assert all(i.shape == (240, 320, 3) for i in imgs)
    # every move changes the picture
    assert all(difference(a, b) > 0.001 for a, b in zip(imgs, imgs[1:]))


def test_frames_trace_each_motion_from_the_trajectories(solved, tmp_path):
    compiled, result = solved
    traced = render_frames(compiled, result, tmp_path / "traced", size=(320, 240))
    plain = render_frames(compiled, result.to_dict(), tmp_path / "plain", size=(320, 240))
    assert traced.notes == [] and any("no trajectories" in n for n in plain.notes)
    from skelcsp.backends.pybullet.studio import PALETTE

    def hand_ink(path) -> int:     # pixels in the colour of hand traces
        img = read_png(path).astype(int)
        return int((np.abs(img - PALETTE["ghosts"][1]).max(axis=2) < 40).sum())

    # Frame 2 ends the first arm motion (to Hpre): its trace is drawn.
    assert traced.frames[2].endswith("Hpre")
    assert hand_ink(traced.paths[2]) > hand_ink(plain.paths[2]) + 20


def test_animation_plays_the_whole_plan(solved, tmp_path):
    compiled, result = solved
    info = render_animation(compiled, result, tmp_path / "plan.gif", size=(160, 120), fps=2)
    frames, durations = read_gif(info.paths[0])
    total = sum(t.duration for t in result.trajectories)
    # Every half second of motion and each motion's last state.
    assert len(frames) == len(info.frames) >= total * 2 + len(result.trajectories) - 1
    assert all(f.shape == (120, 160, 3) for f in frames) and all(d >= 20 for d in durations)
    assert difference(frames[0], frames[len(frames) // 2]) > 0.005
    with pytest.raises(SkelcspError, match="no trajectories"):
        render_animation(compiled, result.to_dict(), tmp_path / "none.gif", size=(160, 120))


def test_domain_view_shows_candidates_rejected_in_search(solved, tmp_path):
    compiled, result = solved
    var = next(v for v, rows in result.domains.items() if any(r["status"] == "rejected" for r in rows))
    info = render_domain(compiled, result, var, tmp_path / "d.png")
    rejected = [r for r in info.rows if r["status"] == "rejected"]
    assert rejected and all(": " in r["reason"] for r in rejected)


def test_infeasible_result_shows_the_failing_domain(tmp_path):
    compiled, result = solve(EXAMPLES / "table2-blocked.yaml")
    assert result.status == "infeasible"
    info = render_result(compiled, result, tmp_path / "r.png")
    assert len(info.rows) == len(result.domains[result.failure["variable"]])
    with pytest.raises(SkelcspError, match="no bound poses"):
        render_frames(compiled, result, tmp_path / "frames")
