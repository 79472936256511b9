"""`skelcsp bench` and its scene generator: behaviour, not timings.

The generator is checked for determinism and for the invariants that keep a cell
feasible (keep-clear zones, free start poses, obstacles on the tables); the grid for its
deduplication; aggregation and ratios on made-up records, timeouts included; and one tiny
real run (1 cell x 2 configurations) through the command line.
"""

import json
import math

import pytest

from skelcsp import evaluation as bench
from skelcsp.evaluation.scenegen import (HAND_CLEARANCE, INFEASIBLE_KINDS, PLACEMENT_GAP, Zone, _base_scene,
                                        footprint_radius, generate_scene, infeasible_scene, keep_clear_zones)
from skelcsp.cli import main


# -- scene generator -------------------------------------------------------------------
def _plane_xy(plane, x, y):
    c, s = math.cos(plane.yaw), math.sin(plane.yaw)
    dx, dy = x - plane.center[0], y - plane.center[1]
    return c * dx + s * dy, -s * dx + c * dy


def test_same_arguments_same_scene_and_seed_changes_it():
    a = generate_scene(6, seed=3, domain="D2")
    assert a == generate_scene(6, seed=3, domain="D2")
    assert a.obstacles != generate_scene(6, seed=4, domain="D2").obstacles
    assert a.sampling.preset == "D2"


def test_fewer_obstacles_are_a_prefix_of_more():
    o2, o3 = generate_scene(3, seed=5), generate_scene(6, seed=5)
    assert all(o3.obstacles[name] == body for name, body in o2.obstacles.items())
    assert len(o2.obstacles) == 6 and len(o3.obstacles) == 12


def test_no_obstacles_is_the_paper_layout():
    base = _base_scene()
    scene = generate_scene(0, seed=0)
    assert scene.obstacles == {}
    assert scene.objects == base.objects and scene.planes == base.planes and scene.robots == base.robots


@pytest.mark.parametrize("seed", range(12))
@pytest.mark.parametrize("n", [3, 6])
def test_obstacles_keep_clear_of_zones_objects_each_other_and_stay_on_their_table(seed, n):
    scene = generate_scene(n, seed=seed)
    zones = keep_clear_zones(scene)
    per_plane = {p: 0 for p in scene.planes}
    obstacles = list(scene.obstacles.values())
    for i, ob in enumerate(obstacles):
        plane = scene.planes[ob.on]
        per_plane[ob.on] += 1
        u, v = _plane_xy(plane, *ob.xy)
        r = footprint_radius(ob)
        assert abs(u) + r <= plane.size[0] / 2 + 1e-6 and abs(v) + r <= plane.size[1] / 2 + 1e-6
        assert not [z.why for z in zones if z.plane == ob.on and z.hits(u, v, r)]
        for name, obj in scene.objects.items():   # start poses stay free
            ox, oy = scene.body_center(name)[:2]
            assert math.hypot(ob.xy[0] - ox, ob.xy[1] - oy) >= r + footprint_radius(obj)
        for other in obstacles[i + 1:]:
            assert math.hypot(ob.xy[0] - other.xy[0], ob.xy[1] - other.xy[1]) >= r + footprint_radius(other)
    assert set(per_plane.values()) == {n}


def test_zones_protect_both_targets_and_two_spread_placement_cells():
    scene = _base_scene()
    zones = keep_clear_zones(scene)
    whys = [z.why for z in zones]
    assert any("pick object03" in w for w in whys) and any("pick object01" in w for w in whys)
    cells = [z for z in zones if z.radius > 0 and z.why.startswith("placement")]
    assert len(cells) == 2 and all(z.plane == "table02" for z in cells)
    # on the side of table02 facing the robot's start (table02 is at x = -1, the robot at 0)
    assert all(z.u0 > 0 for z in cells)
    assert abs(cells[0].v0 - cells[1].v0) >= PLACEMENT_GAP - 1e-9
    # object03 (0.8, 0) on table01 (centre 1.0): its corridor runs to the near edge x = 0.7
    corridor = next(z for z in zones if z.why == "pick object03: approach across the -u edge")
    assert corridor.u0 < -0.3 and corridor.v0 == pytest.approx(-HAND_CLEARANCE)


def test_kept_placement_cells_are_real_candidates():
    from skelcsp.compiler import compile_skeleton
    from skelcsp.schemas.load import builtin

    for domain in ("D1", "D2"):
        scene = generate_scene(6, seed=1, domain=domain)
        compiled = compile_skeleton(builtin("examples/table2.yaml"), scene=scene)
        plane = scene.planes["table02"]
        grid = {(round(c.rel.xyz[0], 6), round(c.rel.xyz[1], 6)) for c in compiled.model.variables["Oplace"].domain}
        for z in keep_clear_zones(scene):
            if z.radius and z.plane == "table02":
                x = plane.center[0] + z.u0
                y = plane.center[1] + z.v0
                assert (round(x, 6), round(y, 6)) in grid


def test_without_keep_clear_obstacles_may_enter_the_zones():
    hits = 0
    for seed in range(20):
        scene = generate_scene(6, seed=seed, keep_clear=False)
        zones = keep_clear_zones(scene)
        for ob in scene.obstacles.values():
            u, v = _plane_xy(scene.planes[ob.on], *ob.xy)
            hits += any(z.plane == ob.on and z.hits(u, v, footprint_radius(ob)) for z in zones)
    assert hits > 0


def test_zone_geometry():
    disc = Zone("t", 0.0, 0.0, radius=0.1)
    assert disc.hits(0.15, 0.0, 0.06) and not disc.hits(0.17, 0.0, 0.06)
    rect = Zone("t", 0.0, 0.0, 1.0, 0.5)
    assert rect.hits(0.5, 0.25, 0.01)            # inside
    assert rect.hits(1.05, 0.25, 0.06) and not rect.hits(1.07, 0.25, 0.06)
    assert not rect.hits(1.05, 0.55, 0.06)       # corner: distance sqrt(2) * 0.05 > 0.06


@pytest.mark.parametrize("kwargs, message", [
    ({"obstacles": -1, "seed": 0}, "non-negative"),
    ({"obstacles": 3, "seed": 0, "domain": "D3"}, "D1 or D2"),
    ({"obstacles": 3, "seed": 0, "targets": ("object99",)}, "object99"),
    ({"obstacles": 3, "seed": 0, "place_on": "table99"}, "table99"),
    ({"obstacles": 200, "seed": 0}, "too full"),
])
def test_bad_generator_arguments_raise_value_error(kwargs, message):
    with pytest.raises(ValueError, match=message):
        generate_scene(**kwargs)


# -- grid and deduplication ------------------------------------------------------------
def test_full_grid_is_twelve_cells_in_paper_order():
    cells = bench.select_cells()
    assert [c.name for c in cells][:4] == ["P1-D1-O1", "P1-D1-O2", "P1-D1-O3", "P1-D2-O1"]
    assert len(cells) == 12 and cells[-1].name == "P2-D2-O3"
    assert [c.n_obstacles for c in cells[:3]] == [0, 3, 6]


def test_infeasible_cells_follow_the_feasible_ones():
    cells = bench.select_cells(("P1", "P2"), ("D1",), ("O1",), infeasible=tuple(bench.INFEASIBLE))
    assert [c.name for c in cells] == ["P1-D1-O1", "P2-D1-O1", "P1-D1-boxed-object", "P2-D1-boxed-object",
                                       "P1-D1-closed-table", "P2-D1-closed-table", "P2-D1-one-place"]
    assert all(c.n_obstacles == 0 for c in cells)
    # The grid's names for the kinds are the generator's.
    assert set(bench.INFEASIBLE) == set(INFEASIBLE_KINDS)


def test_only_skelcsps_figures_run_on_infeasible_cells():
    cells = bench.select_cells(("P1",), ("D1",), ("O1",), infeasible=("boxed-object",))
    configs, _ = bench.dedup_configs((9, 14))
    plan = bench.build_plan(cells, configs, (0,))
    on = {c.name: sorted(s.config.name for s in plan if s.cell == c) for c in cells}
    assert on["P1-D1-O1"] == sorted(["paper", "no-preprocessing", "lozano-perez", "lagriffoul", "skelcsp"])
    assert on["P1-D1-boxed-object"] == sorted(["paper", "lozano-perez", "lagriffoul", "skelcsp"])


def test_paper_preset_runs_once_for_all_figures():
    configs, canonical = bench.dedup_configs(bench.DEFAULT_FIGURES)
    names = [c.name for c in configs]
    assert names.count("paper") == 1 and len(names) == len(set(names)) == 12
    assert len(bench.dedup_configs()[0]) == 18  # Figure 15 adds skelcsp's six ablations
    assert canonical["pose-fc"] == "paper" and "pose-fc" not in names
    assert "pose-fc" in next(c for c in configs if c.name == "paper").aliases
    for f in bench.DEFAULT_FIGURES:
        assert all(canonical[n] in names for _, n in bench.FIGURES[f]["series"])


def test_each_config_resolves_to_the_options_it_names():
    configs, _ = bench.dedup_configs()
    by = {c.name: c.options() for c in configs}
    assert (by["lozano-perez"].ordering, by["lozano-perez"].propagation) == ("mrv", "ac")
    assert (by["lagriffoul"].ordering, by["lagriffoul"].propagation) == ("action", "pose-fc")
    assert by["no-propagation"].propagation == "none" and by["fc"].propagation == "fc"
    assert not by["no-preprocessing"].preprocessing and not by["no-constraint-ordering"].constraint_ordering
    assert by["skelcsp"].path_checks == "pose-complete" and by["skelcsp-group"].path_checks == "group"
    assert not by["skelcsp-no-backjumping"].backjumping and not by["skelcsp-no-nogoods"].nogoods
    assert by["skelcsp"].propagation == "pose-mfc" and by["skelcsp-full-fc"].propagation == "pose-fc"
    # every pair of configurations differs in at least one option
    keys = {(o.ordering, o.propagation, o.preprocessing, o.constraint_ordering, o.path_checks, o.backjumping,
             o.nogoods) for o in by.values()}
    assert len(keys) == len(by)


def test_dedup_merges_whatever_resolves_equal_and_figure_subsets():
    configs, canonical = bench.dedup_configs((9,))
    assert [c.name for c in configs] == ["paper", "no-preprocessing"]
    # a key that sees only the ordering merges every propagation variant into one
    configs, canonical = bench.dedup_configs((12,), key=lambda preset, o: o.get("ordering", preset))
    assert [c.name for c in configs] == ["paper"] and canonical["no-propagation"] == "paper"


def test_plan_is_seed_major_and_complete():
    cells = bench.select_cells(("P1",), ("D1",), ("O1", "O3"))
    configs, _ = bench.dedup_configs((9, 11))
    plan = bench.build_plan(cells, configs, (0, 1))
    assert len(plan) == 2 * 3 * 2
    assert [s.seed for s in plan] == [0] * 6 + [1] * 6
    assert len({(s.cell, s.config.name, s.seed) for s in plan}) == len(plan)


# -- aggregation and ratios ------------------------------------------------------------
def _rec(cell, config, seed, status="feasible", path=10, pose=100, seconds=1.0, **kw):
    stats = {"path_checks": path, "pose_checks": pose, "cache_hits": 0, "nodes": 5, "backtracks": 0,
             "seconds": seconds}
    return {"cell": cell, "config": config, "seed": seed, "status": status, "stats": stats, **kw}


def test_aggregate_median_and_spread():
    recs = [_rec("A", "paper", s, path=p, seconds=t) for s, p, t in ((0, 10, 1.0), (1, 14, 3.0), (2, 12, 2.0))]
    m = bench.aggregate(recs)[("A", "paper")]["metrics"]
    assert m["path_checks"] == {"median": 12, "min": 10, "max": 14, "exact": True, "n": 3, "censored": 0}
    assert m["seconds"]["median"] == 2.0


def test_a_timeout_is_never_fast():
    # The timed-out run stopped with fewer path checks than the others: the median is only
    # a lower bound, and it is flagged so.
    recs = [_rec("A", "x", 0, path=30), _rec("A", "x", 1, path=40),
            _rec("A", "x", 2, status="timeout", path=5, seconds=20.0)]
    agg = bench.aggregate(recs)[("A", "x")]
    assert agg["statuses"] == {"feasible": 2, "timeout": 1}
    assert agg["metrics"]["path_checks"]["median"] == 30 and not agg["metrics"]["path_checks"]["exact"]
    # seconds at the timeout are above the others: that median is exact
    assert agg["metrics"]["seconds"]["exact"] and agg["metrics"]["seconds"]["median"] == 1.0


def test_errors_and_killed_runs_do_not_count_as_figures():
    recs = [_rec("A", "x", 0), {"cell": "A", "config": "x", "seed": 1, "status": "error", "stats": {}},
            {"cell": "A", "config": "x", "seed": 2, "status": "timeout", "stats": {"seconds": 30.0}}]
    m = bench.aggregate(recs)[("A", "x")]["metrics"]
    assert m["path_checks"]["n"] == 1 and m["seconds"]["n"] == 2 and m["seconds"]["exact"] is False


def test_ratios_exact_bounded_and_range():
    recs = []
    for s in range(3):
        recs += [_rec("A", "paper", s, path=10, seconds=1.0), _rec("A", "mrv", s, path=30, seconds=2.0),
                 _rec("B", "paper", s, path=20, seconds=4.0), _rec("B", "mrv", s, path=10, seconds=1.0)]
    recs += [_rec("C", "paper", s, path=10) for s in range(3)]
    recs += [_rec("C", "mrv", s, status="timeout", path=50, seconds=30.0) for s in range(3)]
    rats = bench.ratios(bench.aggregate(recs), ["A", "B", "C"], ["paper", "mrv"])
    r = rats["mrv"]["path_checks"]
    assert r["cells"]["A"] == {"value": 3.0, "bound": "="}
    assert r["cells"]["B"] == {"value": 0.5, "bound": "="}
    assert r["cells"]["C"]["bound"] == ">=" and r["at_least"] == [5.0]
    assert (r["min"], r["max"], r["exact_cells"]) == (0.5, 3.0, 2)
    assert r["gmean"] == pytest.approx(math.sqrt(1.5))
    # counting the timed-out cell at its lower bound, rather than dropping it
    assert r["gmean_at_least"] == pytest.approx(7.5 ** (1 / 3))
    assert (r["wins"], r["ties"], r["losses"]) == (2, 0, 1)
    assert "paper" not in rats


def test_a_reference_without_path_checks_counts_as_one():
    # skelcsp proving a cell infeasible without planning a motion: the ratio is a lower
    # bound (the reference counted as one check), and 1 when the other made none either.
    recs = [_rec("A", "skelcsp", 0, status="infeasible", path=0), _rec("A", "paper", 0, status="infeasible", path=9),
            _rec("B", "skelcsp", 0, status="infeasible", path=0), _rec("B", "paper", 0, status="infeasible", path=0)]
    r = bench.ratios(bench.aggregate(recs), ["A", "B"], ["skelcsp", "paper"], reference="skelcsp")["paper"]
    assert r["path_checks"]["cells"] == {"A": {"value": 9.0, "bound": ">="}, "B": {"value": 1.0, "bound": "="}}
    assert r["path_checks"]["gmean_at_least"] == pytest.approx(3.0)


def test_path_checks_per_path_constraint():
    from skelcsp.evaluation.report import path_checks_per_constraint

    recs = [_rec("A", "skelcsp", s, path=p) for s, p in ((0, 10), (1, 12), (2, 10))]
    recs += [_rec("A", "paper", 0, path=30), _rec("B", "skelcsp", 0, status="timeout", path=3)]
    for r in recs:
        r["stats"]["path_constraints"] = 10
    assert path_checks_per_constraint(recs) == {"A": {"median": 1.0, "max": 1.2, "n": 3}}


def test_ratio_when_the_paper_times_out_is_an_upper_bound():
    recs = [_rec("A", "paper", 0, status="timeout", path=8), _rec("A", "fc", 0, path=40)]
    r = bench.ratios(bench.aggregate(recs), ["A"], ["paper", "fc"])["fc"]["path_checks"]
    assert r["cells"]["A"] == {"value": 5.0, "bound": "<="} and r["min"] is None


def test_cell_labels_and_disagreements():
    recs = [_rec("A", "paper", 0), _rec("A", "mrv", 0, status="timeout"),
            _rec("B", "paper", 0, status="infeasible"), _rec("B", "mrv", 0, status="timeout"),
            _rec("C", "paper", 0, status="timeout"),
            _rec("D", "paper", 0), _rec("D", "mrv", 0, status="infeasible"), _rec("D", "paper", 1)]
    labels = bench.cell_labels(recs)
    assert labels["A"]["label"] == "feasible" and labels["B"]["label"] == "infeasible"
    assert labels["C"]["label"] == "unknown"
    assert labels["D"]["label"] == "feasible" and labels["D"]["disagreements"] == [
        {"seed": 0, "infeasible": ["mrv"], "feasible": ["paper"]}]
    mixed = bench.cell_labels([_rec("E", "paper", 0), _rec("E", "paper", 1, status="infeasible")])
    assert mixed["E"]["label"] == "1 feasible, 1 infeasible"


def test_summary_orders_series_against_the_paper():
    recs = []
    for s in range(2):
        recs += [_rec("A", "paper", s, path=10), _rec("A", "lagriffoul", s, path=20),
                 _rec("A", "lozano-perez", s, path=40)]
    agg = bench.aggregate(recs)
    _, canonical = bench.dedup_configs()
    rats = bench.ratios(agg, ["A"], ["paper", "lagriffoul", "lozano-perez"])
    (fig,) = bench.summary(agg, {"paper": rats}, (13,), canonical)
    assert fig["observed_order"]["path_checks"] == ["ours", "Lagriffoul (action order + pose FC)", "Lozano-Perez (MRV + AC)"]
    assert fig["paper_order"] == fig["observed_order"]["path_checks"] and fig["agrees"]["path_checks"]
    assert [x["path_checks"] for x in fig["series"]] == [1.0, 4.0, 2.0]


# -- the command -----------------------------------------------------------------------
@pytest.mark.parametrize("argv, message", [
    (["--seeds", "0,x"], "--seeds"),
    (["--seeds", "-1"], "--seeds"),
    (["--obstacles", "O4"], "'O1', 'O2', 'O3'"),
    (["--skeletons", "P3"], "--skeletons"),
    (["--figures", "16"], "--figures"),
    (["--infeasible", "open-table"], "--infeasible"),
    (["--timeout", "-5"], "--timeout"),
    (["--timeout", "nan"], "--timeout"),
    (["--jobs", "0"], "--jobs"),
])
def test_bad_input_exits_2_with_a_message(argv, message, capsys):
    assert main(["bench", *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_unknown_backend_exits_2(capsys):
    assert main(["bench", "--quick", "--backend", "pybulet"]) == 2
    assert "did you mean 'pybullet'" in capsys.readouterr().err


def test_plots_without_matplotlib_say_how_to_install(monkeypatch, capsys, tmp_path):
    import sys

    monkeypatch.setitem(sys.modules, "matplotlib", None)   # import matplotlib -> ModuleNotFoundError
    assert main(["bench", "--quick", "--plots", str(tmp_path)]) == 2
    assert "pip install 'skelcsp[plots]'" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


# -- infeasible scenes ------------------------------------------------------------------
def test_infeasible_scenes_are_built_as_described():
    boxed = infeasible_scene("boxed-object")
    assert sorted(boxed.obstacles) == ["post1", "post2", "post3", "post4"]
    closed = infeasible_scene("closed-table", domain="D2")
    assert sorted(closed.obstacles) == ["lid", "wall_u_minus", "wall_u_plus", "wall_v_minus", "wall_v_plus"]
    assert closed.sampling.preset == "D2"
    one = infeasible_scene("one-place")
    assert len(one.obstacles) == 9  # the D1 grid is 2 x 5: all cells but one
    for scene in (boxed, closed, one):
        assert scene.objects == _base_scene().objects and scene.robots == _base_scene().robots
    with pytest.raises(ValueError, match="unknown infeasible kind"):
        infeasible_scene("open-table")


def _verdict(kind, skeleton):
    from skelcsp.compiler import check, compile_skeleton
    from skelcsp.plugins import open_backend
    from skelcsp.schemas.load import builtin

    compiled = compile_skeleton(builtin(bench.SKELETONS[skeleton]), scene=infeasible_scene(kind))
    with open_backend("pybullet", compiled.scene, compiled.model.robots) as backend:
        return check(compiled, backend)


@pytest.mark.parametrize("kind, skeleton, variable", [("boxed-object", "P1", "Hgrasp"),
                                                      ("one-place", "P2", "Oplace2")])
def test_infeasible_scenes_are_infeasible(kind, skeleton, variable):
    # closed-table is infeasible too, but its proof takes a thousand IK queries: the
    # bench shows it.
    result = _verdict(kind, skeleton)
    assert result.status == "infeasible" and result.stats["path_checks"] == 0
    assert result.failure["variable"] == variable


def test_one_place_leaves_room_for_one_object():
    assert _verdict("one-place", "P1").status == "feasible"


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    """One cell x two configurations (Figure 9) x one seed, on the real backend."""
    out = tmp_path_factory.mktemp("bench") / "report.json"
    import contextlib
    import io

    stdout = io.StringIO()
    with contextlib.redirect_stdout(stdout):
        code = main(["bench", "--skeletons", "P1", "--domains", "D1", "--obstacles", "O2", "--figures", "9",
                     "--seeds", "0", "--timeout", "60", "--json", "--save", str(out)])
    return code, stdout.getvalue(), out


def test_tiny_real_run(tiny_run):
    code, stdout, saved = tiny_run
    assert code == 0
    report = json.loads(stdout)
    assert json.loads(saved.read_text()) == report
    assert [c["name"] for c in report["cells"]] == ["P1-D1-O2"]
    assert sorted(r["config"] for r in report["runs"]) == ["no-preprocessing", "paper"]
    for r in report["runs"]:
        assert r["status"] in ("feasible", "infeasible", "timeout"), r.get("error")
        assert r["stats"]["path_checks"] >= 0 and r["stats"]["seconds"] >= 0
    assert report["labels"]["P1-D1-O2"]["label"] in ("feasible", "infeasible", "unknown")
    assert set(report["ratios"]) == {"no-preprocessing"}
    assert report["machine"]["cores"] >= 1 and report["settings"]["seeds"] == [0]
    assert report["summary"][0]["figure"] == 9


def test_saved_report_renders_as_a_table(tiny_run, capsys):
    _, _, saved = tiny_run
    assert main(["bench", "--load", str(saved)]) == 0
    out = capsys.readouterr().out
    assert "P1-D1-O2" in out and "no-preprocessing" in out and "path checks" in out
    assert "Figure 9" in out and "speed-up" in out


def test_plots_one_png_per_figure(tiny_run, tmp_path, capsys):
    pytest.importorskip("matplotlib")
    _, _, saved = tiny_run
    assert main(["bench", "--load", str(saved), "--plots", str(tmp_path)]) == 0
    files = sorted(p.name for p in tmp_path.iterdir())
    assert files == ["figure9.png"]
    assert (tmp_path / "figure9.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_load_of_a_bad_file_exits_2(tmp_path, capsys):
    bad = tmp_path / "x.json"
    bad.write_text("{not json")
    assert main(["bench", "--load", str(bad)]) == 2
    assert "--load" in capsys.readouterr().err


def test_a_run_is_a_function_of_its_seed():
    # Two fresh worker processes on the same spec make the same search. P1 on the empty
    # scene: every path query there succeeds, so no planner time limit can flip one.
    (cell,) = bench.select_cells(("P1",), ("D1",), ("O1",))
    configs, _ = bench.dedup_configs((9,))
    spec = bench.RunSpec(cell, configs[0], 1)
    a, b = bench.run_plan([spec, spec], "pybullet", 60.0, jobs=2)
    assert a["status"] == b["status"] == "feasible", (a.get("error"), b.get("error"))
    assert a["process_seconds"] > 0 and a["setup_seconds"] > 0
    keys = ("path_checks", "pose_checks", "nodes", "backtracks", "cache_hits")
    assert {k: a["stats"][k] for k in keys} == {k: b["stats"][k] for k in keys}


def test_a_run_is_a_batch_job_on_the_written_scene(tmp_path):
    cells = bench.select_cells(("P2",), ("D2",), ("O3",))
    configs, _ = bench.dedup_configs((13,))
    plan = bench.build_plan(cells, configs, (4,))
    scenes = bench.write_scenes(str(tmp_path), cells, (4,))
    assert list(scenes) == [("D2", "O3", 4)]
    jobs = bench.plan_jobs(plan, "dart", 9.0, scenes)
    by = {plan[j.id].config.name: j for j in jobs}
    assert by["lozano-perez"].preset == "lozano-perez" and by["paper"].ordering is None
    assert all(j.scene == scenes[("D2", "O3", 4)] and j.seed == 4 and j.timeout == 9.0 and j.backend == "dart"
               and j.skeleton.endswith("p2.yaml") for j in jobs)


def test_a_killed_run_is_a_timeout_and_a_crash_an_error():
    (cell,) = bench.select_cells(("P1",), ("D1",), ("O1",))
    spec = bench.RunSpec(cell, bench.dedup_configs((9,))[0][0], 0)
    from skelcsp.batch.worker import error_result

    from skelcsp.evaluation.runner import _record

    killed = _record(spec, error_result(0, "no result", "worker-timeout", seconds=80.0), 20.0)
    assert (killed["status"], killed["killed"], killed["stats"]) == ("timeout", True, {"seconds": 20.0})
    crashed = _record(spec, error_result(0, "the worker died of SIGSEGV", "worker-died"), 20.0)
    assert crashed["status"] == "error" and "SIGSEGV" in crashed["error"]


def test_the_dataset_is_scenes_times_skeletons_as_batch_jobs(tmp_path):
    from skelcsp.batch import read_jobs
    from skelcsp.evaluation.dataset import write_dataset
    from skelcsp.schemas.load import load_scene

    jobs = read_jobs(write_dataset(str(tmp_path), 4, skeletons=("P1", "P1-object02"), timeout=7.0))
    assert [j.id for j in jobs[:3]] == ["s0000-P1", "s0000-P1-object02", "s0001-P1"] and len(jobs) == 8
    assert all(j.timeout == 7.0 and j.seed == int(j.id[1:5]) for j in jobs)
    assert "object02" in (tmp_path / "skeletons" / "P1-object02.yaml").read_text()
    crowded = load_scene(jobs[-1].scene)         # scene 3: no keep-clear zones, 11 obstacles a table
    assert len(crowded.obstacles) == 22 and len(load_scene(jobs[0].scene).obstacles) == 0


def test_report_sets_skelcsp_against_every_configuration():
    feasible = bench.select_cells(("P1",), ("D1",), ("O1",))
    cells = feasible + bench.select_cells(("P1",), ("D1",), (), infeasible=("boxed-object",))
    configs, canonical = bench.dedup_configs((13, 14))
    recs = []
    for s in range(2):
        for c, path, secs in (("skelcsp", 10, 1.0), ("paper", 19, 2.0), ("lagriffoul", 28, 3.0),
                              ("lozano-perez", 10, 4.0)):
            recs.append(_rec("P1-D1-O1", c, s, path=path, seconds=secs))
            recs.append(_rec("P1-D1-boxed-object", c, s, status="infeasible", path=0 if c in ("skelcsp", "lozano-perez")
                             else 9, seconds=secs))
    for r in recs:
        r["stats"]["path_constraints"] = 10
    report = bench.make_report(recs, cells, configs, canonical, (13, 14), {"backend": "pybullet", "seeds": [0, 1],
                               "timeout": 60, "jobs": 2}, 1.0)
    assert set(report["ratios"]) == {"lozano-perez", "lagriffoul"}   # the paper's own figures
    feasible_rats = report["skelcsp"]["feasible"]
    assert feasible_rats["lozano-perez"]["seconds"]["cells"]["P1-D1-O1"] == {"value": 4.0, "bound": "="}
    infeasible_rats = report["skelcsp"]["infeasible"]
    assert infeasible_rats["paper"]["path_checks"]["cells"]["P1-D1-boxed-object"] == {"value": 9.0, "bound": ">="}
    assert report["skelcsp"]["path_checks_per_constraint"] == {"P1-D1-O1": {"median": 1.0, "max": 1.0, "n": 2}}
    (fig14,) = [f for f in report["summary"] if f["figure"] == 14]
    assert fig14["reference"] == "skelcsp" and fig14["agrees"]["seconds"]
    text = bench.render_table(report)
    assert "infeasible by construction: boxed-object" in text and "a configuration found a solution" not in text
    assert "skelcsp on infeasible cells" in text and ">=9.00x" in text
