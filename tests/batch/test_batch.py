"""`skelcsp batch` and `skelcsp.batch.run`: jobs, results, warm workers, faults, Ray.

Real checks are few and small (Table 2 on its scene, the blocked scene that preprocessing
rejects); the faults come from tests/batch/faults.py, a task that crashes, is killed,
hangs or raises on demand. Ray starts once for the module, with 2 CPUs.
"""

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from skelcsp import batch
from skelcsp.batch import content
from skelcsp.cli import main
from skelcsp.schemas.errors import InputError
from skelcsp.schemas.load import builtin

SKELCSP = [sys.executable, "-m", "skelcsp"]
FAULTS = "tests.batch.faults"


def _task():
    from tests.batch import faults

    return faults.task


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """The shipped examples copied beside a jobs file, and a bad skeleton."""
    d = tmp_path_factory.mktemp("jobs")
    for name in ("table2.yaml", "p2.yaml", "table2-scene.yaml", "table2-blocked.yaml"):
        shutil.copy(builtin(f"examples/{name}"), d / name)
    (d / "bad.yaml").write_text("skeleton:\n  - pick(robot, gripper, object03)\n")
    return d


JOBS = [
    {"id": "a", "skeleton": "table2.yaml", "scene": "table2-scene.yaml"},
    {"id": "b", "skeleton": "table2.yaml", "scene": "table2-scene.yaml", "seed": 1, "ordering": "mrv"},
    {"id": "c", "skeleton": "table2.yaml", "scene": "table2-blocked.yaml", "timeout": 30},
    {"id": "missing", "skeleton": "nowhere.yaml", "scene": "table2-scene.yaml"},
    {"id": "typo", "skeleton": "table2.yaml", "scene": "table2-scene.yaml", "backend": "pybulet"},
    {"id": "bad", "skeleton": "bad.yaml", "scene": "table2-scene.yaml"},
]


def _check_argv(job: dict, d: Path) -> list[str]:
    argv = [*SKELCSP, "check", str(d / job["skeleton"]), "--scene", str(d / job["scene"]), "--json",
            "--seed", str(job.get("seed", 0)), "--backend", job.get("backend", "pybullet")]
    for flag in ("ordering", "propagation", "timeout"):
        if flag in job:
            argv += [f"--{flag}", str(job[flag])]
    return argv


@pytest.fixture(scope="module")
def local_results(files):
    """JOBS on one warm worker: a, b and d share the scene, so the worker reuses it."""
    results = list(batch.run(JOBS, workers=1, base=files))
    return {r["id"]: r for r in results}


# -- jobs files ------------------------------------------------------------------------
def test_a_jobs_file_resolves_paths_against_its_folder(files):
    path = files / "jobs.jsonl"
    path.write_text('{"id": "a", "skeleton": "table2.yaml", "scene": "table2-scene.yaml"}\n'
                    "# a comment, and a blank line\n\n"
                    '{"id": 7, "skeleton": "/abs/p.yaml", "scene": "table2-scene.yaml", "seed": 3}\n')
    a, b = batch.read_jobs(path)
    assert a.skeleton == str(files / "table2.yaml") and b.skeleton == "/abs/p.yaml"
    assert b.id == 7 and b.solver_overrides() == {"seed": 3, "timeout": None}


def test_every_bad_line_is_reported_with_its_line_and_field(files):
    path = files / "bad-jobs.jsonl"
    path.write_text('{"id": "a", "skeleton": "s.yaml", "scene": "x.yaml", "sede": 1}\n'
                    "not json\n"
                    '{"id": "a", "skeleton": "s.yaml", "scene": "x.yaml"}\n'
                    '{"id": "a", "skeleton": "s.yaml", "scene": "x.yaml"}\n'
                    '{"id": "b", "skeleton": "s.yaml"}\n'
                    '{"id": "c", "skeleton": "s.yaml", "scene": "x.yaml", "preset": "papr", "timeout": -1}\n'
                    "[1, 2]\n"
                    '{"id": "d", "skeleton": "s.yaml", "scene": "x.yaml", "ordering": "mvr", "path_budget": 0}\n')
    with pytest.raises(InputError) as err:
        batch.read_jobs(path)
    text = [str(p) for p in err.value.problems]
    assert any(":1: sede: unknown field (did you mean 'seed'?)" in t for t in text)
    assert any(":2:" in t and "not JSON" in t for t in text)
    assert any(":4: id: duplicate id 'a' (first used on line 3)" in t for t in text)
    assert any(":5: scene: required field is missing" in t for t in text)
    assert any(":6: preset:" in t and "did you mean 'paper'" in t for t in text)
    assert any(":6: timeout:" in t for t in text)
    assert any(":7:" in t and "JSON object" in t for t in text)
    assert any(":8: ordering:" in t and "did you mean 'mrv'" in t for t in text)
    assert any(":8: path_budget:" in t for t in text)


def test_the_command_exits_2_on_a_bad_jobs_file_and_runs_nothing(files, tmp_path, capsys):
    path = tmp_path / "jobs.jsonl"
    path.write_text('{"id": "a", "skeleton": "s.yaml", "scene": "x.yaml", "sede": 1}\n')
    assert main(["batch", str(path), "--out", str(tmp_path / "out.jsonl")]) == 2
    err = capsys.readouterr().err
    assert "sede" in err and "Traceback" not in err and not (tmp_path / "out.jsonl").exists()
    assert main(["batch", str(tmp_path / "none.jsonl"), "--out", str(tmp_path / "o.jsonl")]) == 2
    assert main(["batch", str(path), "--out", "o.jsonl", "--address", "1.2.3.4:6379"]) == 2


def test_results_file_refuses_to_overwrite_and_resumes_past_a_torn_line(tmp_path):
    path = tmp_path / "out.jsonl"
    path.write_text('{"id": "a", "status": "feasible"}\n{"id": "b", "stat')
    with pytest.raises(InputError, match="--resume"):
        batch.ResultsFile(path)
    with batch.ResultsFile(path, resume=True) as out:
        assert out.done == {"a": "feasible"}
        out.write({"id": "b", "status": "error"})
    assert [json.loads(x)["id"] for x in path.read_text().splitlines()] == ["a", "b"]


# -- results: what `check --json` says -------------------------------------------------
def test_every_job_gets_one_result(local_results):
    assert sorted(local_results) == sorted(j["id"] for j in JOBS)
    assert {i: r["status"] for i, r in local_results.items() if i in "abc"} == {
        "a": "feasible", "b": "feasible", "c": "infeasible"}
    assert len({local_results[i]["worker"] for i in "abc"}) == 1   # one warm worker did them all


def test_results_are_what_a_fresh_check_prints(files, local_results):
    """The warm worker's verdicts, bindings, counts and reasons equal `skelcsp check --json`
    in a fresh process, job by job; a bad input gets check's own message."""
    procs = {j["id"]: subprocess.Popen(_check_argv(j, files), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                       text=True) for j in JOBS}
    for job_id, proc in procs.items():
        out, err = proc.communicate(timeout=120)
        got = local_results[job_id]
        if got["status"] == "error":
            assert proc.returncode == 2 and got["error"] == "input"
            assert f"skelcsp: {got['reason']}\n" in err, (got["reason"], err)
        else:
            assert content(got) == {"id": job_id, **content(json.loads(out))}


def test_bad_inputs_say_what_check_says(local_results):
    assert local_results["missing"]["reason"].endswith("nowhere.yaml: file not found")
    assert "did you mean 'pybullet'" in local_results["typo"]["reason"]
    assert "bad.yaml:2:5: step 1: unknown action 'pick'" in local_results["bad"]["reason"]


def test_a_worker_keeps_a_backend_per_scene_and_seed(files):
    worker = batch.Worker()
    try:
        a, b, c = (batch.as_jobs([j], files)[0] for j in JOBS[:3])
        same_seed = a.model_copy(update={"id": "a2", "ordering": "mrv"})
        assert worker.backend(a, worker.compiled(a)) is worker.backend(same_seed, worker.compiled(same_seed))
        assert worker.compiled(a) is worker.compiled(same_seed)
        assert worker.backend(b, worker.compiled(b)) is not worker.backend(a, worker.compiled(a))
        assert worker.compiled(c) is not worker.compiled(a)
    finally:
        worker.close()


# -- nothing lost ----------------------------------------------------------------------
def test_crashes_kills_hangs_and_bugs_cost_one_job_each(files):
    jobs = [{"id": "crash", "skeleton": "x", "scene": "x"}, {"id": "oom", "skeleton": "x", "scene": "x"},
            {"id": "hang", "skeleton": "x", "scene": "x", "timeout": 0.5},
            {"id": "raise", "skeleton": "x", "scene": "x"},
            *({"id": f"slow{i}", "skeleton": "x", "scene": "x"} for i in range(3)), JOBS[2]]
    results = list(batch.run(jobs, workers=2, grace=1.0, task=_task(), base=files))
    by = {r["id"]: r for r in results}
    assert sorted(by) == sorted(j["id"] for j in jobs) and len(results) == len(jobs)
    assert (by["crash"]["status"], by["crash"]["error"]) == ("error", "worker-died")
    assert "SIGSEGV" in by["crash"]["reason"]
    assert "SIGKILL" in by["oom"]["reason"] and "out-of-memory" in by["oom"]["reason"]
    assert by["hang"]["error"] == "worker-timeout" and "timeout 0.5 s + grace 1 s" in by["hang"]["reason"]
    assert by["raise"]["error"] == "exception" and "a bug in the task" in by["raise"]["reason"]
    assert [by[f"slow{i}"]["status"] for i in range(3)] + [by["c"]["status"]] == ["feasible"] * 3 + ["infeasible"]


@pytest.mark.skipif(not os.path.isdir("/proc/self/task") or (os.cpu_count() or 1) < 2,
                    reason="counts threads in /proc; OpenBLAS starts none on one core")
def test_workers_start_with_one_blas_thread(files, monkeypatch):
    # numpy's OpenBLAS would start a thread per further core; a worker runs with none.
    from skelcsp.batch.worker import BLAS_THREAD_VARIABLES

    for var in BLAS_THREAD_VARIABLES:
        monkeypatch.delenv(var, raising=False)
    [result] = batch.run([{"id": "threads", "skeleton": "x", "scene": "x"}], workers=1, task=_task(), base=files)
    assert result["stats"]["native"] == result["stats"]["python"]
    assert all(var not in os.environ for var in BLAS_THREAD_VARIABLES)   # as it was, after the run


def test_isolate_gives_each_job_its_own_process(files):
    jobs = [{"id": f"slow{i}", "skeleton": "x", "scene": "x"} for i in range(2)]
    workers = {r["worker"] for r in batch.run(jobs, workers=1, isolate=True, task=_task(), base=files)}
    assert len(workers) == 2


def _group_alive(pgid: int) -> list[int]:
    alive = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                stat = Path(f"/proc/{entry}/stat").read_text()
            except OSError:
                continue
            fields = stat.rsplit(")", 1)[1].split()
            if int(fields[2]) == pgid and fields[0] != "Z":
                alive.append(int(entry))
    return alive


def test_ctrl_c_leaves_no_worker_and_the_run_resumes(files, tmp_path):
    jobs = tmp_path / "jobs.jsonl"
    with open(jobs, "w") as fh:
        for seed in range(5):
            job = {"id": f"s{seed}", "skeleton": str(files / "table2.yaml"),
                   "scene": str(files / "table2-scene.yaml"), "seed": seed}
            fh.write(json.dumps(job) + "\n")
    out = tmp_path / "out.jsonl"
    proc = subprocess.Popen([*SKELCSP, "batch", str(jobs), "--out", str(out), "--workers", "2"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        for _ in range(1200):             # until the first result is written
            if out.exists() and out.read_text().count("\n") >= 1 or proc.poll() is not None:
                break
            time.sleep(0.05)
        os.killpg(proc.pid, signal.SIGINT)  # as a terminal's Ctrl-C: the whole process group
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    for _ in range(100):
        if not _group_alive(proc.pid):
            break
        time.sleep(0.1)
    assert _group_alive(proc.pid) == []
    first = [json.loads(x)["id"] for x in out.read_text().splitlines()]
    if proc.returncode == 130:           # else every job had finished before the signal came
        assert "--resume" in err and len(first) < 5
    again = subprocess.run([*SKELCSP, "batch", str(jobs), "--out", str(out), "--resume"],
                           capture_output=True, text=True, timeout=120)
    assert again.returncode == 0, again.stderr
    ids = [json.loads(x)["id"] for x in out.read_text().splitlines()]
    assert sorted(ids) == sorted(f"s{s}" for s in range(5))
    assert f"{len(first)} done before" in again.stdout


# -- Ray -------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def ray_started():
    ray = pytest.importorskip("ray")
    root = str(Path(__file__).resolve().parents[2])   # so that actors import tests.batch.faults
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False,
             runtime_env={"env_vars": {"PYTHONPATH": root}})
    yield ray
    ray.shutdown()


def test_ray_gives_the_local_results(ray_started, files, local_results):
    results = list(batch.run(JOBS, engine="ray", workers=2, base=files))
    assert len(results) == len(JOBS)
    assert {r["id"]: content(r) for r in results} == {i: content(r) for i, r in local_results.items()}


def test_ray_replaces_a_crashed_or_hung_actor(ray_started, files):
    jobs = [{"id": "crash", "skeleton": "x", "scene": "x"},
            {"id": "hang", "skeleton": "x", "scene": "x", "timeout": 0.5},
            *({"id": f"slow{i}", "skeleton": "x", "scene": "x"} for i in range(2))]
    by = {r["id"]: r for r in batch.run(jobs, engine="ray", workers=2, grace=2.0, task=_task(), base=files)}
    assert sorted(by) == sorted(j["id"] for j in jobs)
    assert by["crash"]["error"] == "worker-died" and by["hang"]["error"] == "worker-timeout"
    assert by["slow0"]["status"] == by["slow1"]["status"] == "feasible"


def test_progress_counts_each_status():
    import io

    out = io.StringIO()
    with batch.Progress(2, stream=out) as p:
        p.update({"id": "a", "status": "feasible"})
        p.update({"id": "b", "status": "timeout"})
    assert "2/2" in out.getvalue() and "feasible 1 timeout 1" in out.getvalue() and "last b timeout" in out.getvalue()


def test_a_job_takes_skelcsps_search_switches_and_defaults_to_its_preset():
    from skelcsp.batch import Job
    from skelcsp.compiler import options_from

    job = Job(id=1, skeleton="s.yaml", scene="c.yaml", path_checks="group", backjumping=False, nogoods=False)
    assert job.preset == "skelcsp"
    options = options_from(job.preset, **job.solver_overrides())
    assert (options.path_checks, options.backjumping, options.nogoods) == ("group", False, False)
    with pytest.raises(ValueError, match="path_checks"):
        Job(id=1, skeleton="s.yaml", scene="c.yaml", path_checks="later")
