"""Run folders: provenance recorded, finished results reused, nothing overwritten."""
from __future__ import annotations

import io
import json
from dataclasses import dataclass

import pytest

from tbcrun import Config, RunSpec, Study, param, run_study
from tbcrun.runs import DONE, FAILED, RUNNING, RunFolder, RunInProgress

CALLS: list[float] = []


@dataclass(frozen=True)
class Point(Config):
    x: float = param(1.0, gt=0.0)
    crash: bool = param(False)


@dataclass(frozen=True)
class Toy(Config):
    xs: tuple[float, ...] = param((1.0, 2.0, 3.0), gt=0.0)
    crash_at: float = param(-1.0)


def design(cfg: Toy):
    return [RunSpec(f"x{x:g}", Point(x=x, crash=(x == cfg.crash_at)), seed=7) for x in cfg.xs]


def execute(cfg: Point, ctx):
    CALLS.append(cfg.x)
    if cfg.crash:
        raise RuntimeError(f"solver blew up at x={cfg.x}")
    (ctx.outdir / "data.txt").write_text(str(cfg.x**2))
    ctx.log("squared")
    ctx.progress(1.0, "done")
    return {"square": cfg.x**2, "seed": ctx.seed}


def report(cfg, outcomes, page):
    page.table("squares", ["x", "x^2"], [[o.spec.config.x, o.metrics["square"]] for o in outcomes])
    page.metrics["sum"] = sum(o.metrics["square"] for o in outcomes)


TOY = Study("toy", "Toy study", Toy, design, execute, report)


def _run(tmp_path, cfg, **kw):
    return run_study(TOY, cfg, results_root=tmp_path / "results", reports_root=tmp_path / "reports",
                     executor="inline", stream=io.StringIO(), **kw)


def test_run_folder_contents_and_reuse(tmp_path):
    CALLS.clear()
    out = _run(tmp_path, Toy())
    assert [o.status for o in out] == [DONE] * 3 and CALLS == [1.0, 2.0, 3.0]
    folder = out[1].folder.path
    assert folder.parent == tmp_path / "results" / "toy"
    meta = json.loads((folder / "meta.json").read_text())
    assert meta["status"] == DONE and meta["seed"] == 7 and meta["wall_time_s"] >= 0
    assert set(meta["versions"]) >= {"yade", "liggghts", "tbc-removal", "git", "numpy"}
    assert json.loads((folder / "config.json").read_text())["config"] == {"x": 2.0, "crash": False}
    assert json.loads((folder / "metrics.json").read_text()) == {"square": 4.0, "seed": 7}
    metrics = json.loads((tmp_path / "reports" / "toy" / "metrics.json").read_text())
    assert metrics["sum"] == 14.0
    assert "Toy study" in (tmp_path / "reports" / "index.html").read_text()

    CALLS.clear()
    again = _run(tmp_path, Toy())  # identical configuration: nothing recomputed
    assert CALLS == [] and all(o.reused for o in again)
    changed = _run(tmp_path, Toy(xs=(1.0, 2.5)))  # a new point gets a new folder
    assert CALLS == [2.5]
    assert len(list((tmp_path / "results" / "toy").iterdir())) == 4
    assert changed[0].reused and not changed[1].reused


def test_failure_recorded_and_resumed_without_overwrite(tmp_path):
    CALLS.clear()
    out = _run(tmp_path, Toy(crash_at=2.0))
    assert [o.status for o in out] == [DONE, FAILED, DONE]
    meta = json.loads((out[1].folder.path / "meta.json").read_text())
    assert "solver blew up at x=2.0" in meta["error"] and "Traceback" in meta["traceback"]
    page = (tmp_path / "reports" / "toy" / "index.html").read_text()
    assert "solver blew up" in page

    # The design point with the same configuration is rerun; its failed attempt is kept.
    CALLS.clear()
    out2 = _run(tmp_path, Toy(crash_at=2.0))
    assert CALLS == [2.0]
    attempts = sorted((out2[1].folder.path / "attempts").iterdir())
    assert [a.name for a in attempts] == ["001-failed"]
    assert "solver blew up" in (attempts[0] / "meta.json").read_text()


def test_interrupted_run_is_archived_and_redone(tmp_path):
    spec = design(Toy())[0]
    folder = RunFolder(tmp_path / "results", "toy", spec)
    meta = folder.begin()  # as if killed right after starting
    (folder.path / "partial.dat").write_text("half")
    meta["pid"] = 2**22 + 12345  # a process that does not exist
    folder._write("meta.json", meta)
    assert folder.state() == RUNNING and not folder.is_live()
    CALLS.clear()
    out = _run(tmp_path, Toy(xs=(1.0,)))
    assert CALLS == [1.0] and out[0].status == DONE
    kept = folder.path / "attempts" / "001-running" / "partial.dat"
    assert kept.read_text() == "half"


def test_live_run_is_not_touched(tmp_path):
    import os

    spec = design(Toy())[0]
    folder = RunFolder(tmp_path / "results", "toy", spec)
    meta = folder.begin()
    meta["pid"] = os.getppid()  # alive, and not this process
    folder._write("meta.json", meta)
    with pytest.raises(RunInProgress, match="live process"):
        folder.archive()


def test_forced_rerun_keeps_old_result(tmp_path):
    _run(tmp_path, Toy(xs=(3.0,)))
    CALLS.clear()
    out = _run(tmp_path, Toy(xs=(3.0,)), force=True)
    assert CALLS == [3.0]
    assert (out[0].folder.path / "attempts" / "001-done" / "metrics.json").is_file()


def test_rerun_pattern_reruns_only_matching_runs(tmp_path):
    from tbcrun.config import ConfigError

    _run(tmp_path, Toy(xs=(1.0, 2.0, 3.0)))
    CALLS.clear()
    out = _run(tmp_path, Toy(xs=(1.0, 2.0, 3.0)), rerun=("x2", "x3*"))
    assert sorted(CALLS) == [2.0, 3.0]
    assert [o.reused for o in out] == [True, False, False]
    assert (out[2].folder.path / "attempts" / "001-done" / "metrics.json").is_file()
    assert not (out[0].folder.path / "attempts").exists()
    with pytest.raises(ConfigError, match="'y\\*' matches no run"):
        _run(tmp_path, Toy(xs=(1.0,)), rerun=("y*",))


def test_pending_runs_start_most_expensive_first(tmp_path):
    from tbcrun.study import run_specs

    specs = [RunSpec("a", Point(x=1.0)), RunSpec("b", Point(x=2.0), cost=8.0),
             RunSpec("c", Point(x=3.0)), RunSpec("d", Point(x=4.0), cost=0.5)]
    CALLS.clear()
    run_specs("toy", execute, specs, tmp_path, executor="inline", progress=None)
    assert CALLS == [2.0, 1.0, 3.0, 4.0]   # by cost, design order among equals
    assert specs[1].run_id == RunSpec("b", Point(x=2.0)).run_id   # cost is not in the hash
    for bad in (0.0, -1.0, float("nan")):
        with pytest.raises(ValueError, match="cost"):
            RunSpec("e", Point(), cost=bad)


def test_edited_config_is_detected(tmp_path):
    out = _run(tmp_path, Toy(xs=(1.0,)))
    cfg_file = out[0].folder.path / "config.json"
    rec = json.loads(cfg_file.read_text())
    rec["config"]["x"] = 9.0
    cfg_file.write_text(json.dumps(rec))
    with pytest.raises(RuntimeError, match="differs from the configuration"):
        _run(tmp_path, Toy(xs=(1.0,)))


def test_duplicate_runs_and_bad_names_refused(tmp_path):
    with pytest.raises(ValueError, match="duplicate"):
        _run(tmp_path, Toy(xs=(1.0, 1.0)))
    with pytest.raises(ValueError, match="without slashes"):
        RunSpec("a/b", Point())


def test_index_links_folders_even_when_renamed(tmp_path):
    from tbcrun.report import ReportPage, write_index

    ReportPage(tmp_path, "alpha", "Alpha study").write()
    (tmp_path / "alpha").rename(tmp_path / "alpha-old")
    ReportPage(tmp_path, "alpha", "Alpha study").write()
    html = write_index(tmp_path).read_text()
    assert "href='alpha/index.html'" in html and "href='alpha-old/index.html'" in html


_FILE_DATA = {"value": 1.0}


@dataclass(frozen=True)
class ReadsAFile(Config):
    name: str = param("set", doc="which data")

    def inputs(self) -> dict:
        return {f"file:{self.name}": dict(_FILE_DATA)}


@dataclass(frozen=True)
class Holder(Config):
    inner: ReadsAFile = param(ReadsAFile())
    x: float = param(1.0)


def test_run_identity_includes_the_data_of_files_nested_configs_read():
    global _FILE_DATA
    spec = RunSpec("r", Holder())
    assert spec.record()["inputs"] == {"file:set": {"value": 1.0}}
    first = spec.run_id
    _FILE_DATA = {"value": 2.0}
    try:
        assert spec.run_id == first  # computed once per spec: parent and worker agree
        assert RunSpec("r", Holder()).run_id != first  # a new spec sees the changed file
    finally:
        _FILE_DATA = {"value": 1.0}
    assert RunSpec("r", Holder()).run_id == first
    assert "inputs" not in RunSpec("r", Point()).record()


def _alive(pid: int) -> bool:
    """Running (not gone, not a zombie left for a PID 1 that does not reap)."""
    import os

    try:
        with open(f"/proc/{pid}/status") as f:
            return not any(line.startswith("State:") and "Z" in line.split()[1] for line in f)
    except FileNotFoundError:
        return False
    except OSError:
        return os.path.exists(f"/proc/{pid}")


@pytest.mark.skipif(not __import__("sys").platform.startswith("linux"), reason="prctl is Linux")
def test_process_workers_end_with_their_runner(tmp_path):
    """A runner killed outright (no clean-up) takes its spawned workers with it."""
    import os
    import signal
    import subprocess
    import sys
    import time
    from pathlib import Path

    repo = Path(__file__).resolve().parents[1]
    pidfile = tmp_path / "worker.pid"
    script = (
        "import sys, time\n"
        f"sys.path.insert(0, {str(repo)!r})\n"
        "from tbcrun.study import make_executor\n"
        "ex, close = make_executor('processes', 1)\n"
        "ex.submit(time.sleep, 120)\n"
        "while not ex._processes: time.sleep(0.05)\n"
        # written then renamed: the test never reads a created but still empty file
        f"open({str(pidfile) + '.tmp'!r}, 'w').write(' '.join(map(str, ex._processes)))\n"
        f"import os; os.replace({str(pidfile) + '.tmp'!r}, {str(pidfile)!r})\n"
        "time.sleep(120)\n")
    runner = subprocess.Popen([sys.executable, "-c", script])
    try:
        t0 = time.time()
        while not pidfile.exists() and time.time() - t0 < 60:
            time.sleep(0.1)
        (worker,) = map(int, pidfile.read_text().split())
        time.sleep(1.0)  # the worker has run its initializer and started the task
        assert _alive(worker)
        os.kill(runner.pid, signal.SIGKILL)
        runner.wait()
        t0 = time.time()
        while _alive(worker) and time.time() - t0 < 10:
            time.sleep(0.1)
        alive = _alive(worker)
        if alive:
            os.kill(worker, signal.SIGKILL)
        assert not alive, "the worker outlived its runner"
    finally:
        if runner.poll() is None:
            runner.kill()


@dataclass(frozen=True)
class PointLater(Config):
    """``Point`` after a release added a field: runs made before keep their identity."""
    x: float = param(1.0, gt=0.0)
    crash: bool = param(False)
    dim: int = param(2, choices=(2, 3), record_default=False)


def test_a_field_added_with_record_default_false_keeps_earlier_runs():
    old, new = RunSpec("p", Point(x=2.0)), RunSpec("p", PointLater(x=2.0))
    rec = new.record()
    assert rec["config"] == old.record()["config"] and "dim" not in rec["config"]
    assert new.config_hash != RunSpec("p", PointLater(x=2.0, dim=3)).config_hash   # a set value counts
    assert RunSpec("p", PointLater(x=2.0, dim=3)).record()["config"]["dim"] == 3
    # the type name still differs here; a field added to the same class keeps the whole hash
    assert {k: v for k, v in rec.items() if k != "config_type"} == \
        {k: v for k, v in old.record().items() if k != "config_type"}


def test_the_resolved_configuration_is_kept_in_meta(tmp_path):
    spec = RunSpec("p", PointLater(x=2.0))
    folder = RunFolder(tmp_path, "toy", spec)
    folder.end(folder.begin(), DONE, 0.0)
    assert json.loads((folder.path / "config.json").read_text())["config"] == {"x": 2.0, "crash": False}
    assert json.loads((folder.path / "meta.json").read_text())["config_resolved"] == {"x": 2.0, "crash": False, "dim": 2}


def test_eta_weighs_runs_by_cost():
    """The most expensive run finishes first: a count-based ETA would call the rest of the
    batch as long again per run; the cost-weighted one is worker-seconds per cost × cost left
    / workers, here 80 s / 8 × (1 + 1 + 2) / 2 = 20 s."""
    from tbcrun.study import Progress

    out = io.StringIO()
    p = Progress("s", 4, out)
    p.plan({"big": 8.0, "a": 1.0, "b": 1.0, "c": 2.0}, workers=2)
    p.update("big", DONE, 80.0)
    assert p.eta_s() == pytest.approx(20.0)
    assert "ETA ~20s" in out.getvalue()
    p.update("c", DONE, 30.0)              # 110 s over cost 10 → 11 s per unit; 2 left on 2 workers
    assert p.eta_s() == pytest.approx(11.0)
    p.update("a", FAILED, None)             # no wall time: leaves the rate alone
    assert p.eta_s() == pytest.approx(110.0 / 10.0 * 1.0 / 1)
    p.update("b", DONE, 9.0)
    assert "ETA" not in out.getvalue().splitlines()[-1]


def test_an_unreaped_dead_worker_holds_no_run_folder():
    """A killed worker whose parent died first stays a zombie where nothing reaps orphans;
    `kill(pid, 0)` still succeeds on it, but it is not running the folder any more."""
    import subprocess
    import time

    from tbcrun.runs import _is_zombie

    child = subprocess.Popen(["true"])
    deadline = time.time() + 10
    while not _is_zombie(child.pid):
        assert time.time() < deadline, "the exited child never showed as a zombie"
        time.sleep(0.01)
    child.wait()
    assert not _is_zombie(child.pid)   # reaped: gone
    live = subprocess.Popen(["sleep", "5"])
    try:
        assert not _is_zombie(live.pid)
    finally:
        live.kill()
        live.wait()


def test_report_only_runs_nothing_and_reports_the_finished_runs(tmp_path):
    """A partial report of a long study: finished runs reported, a live one left alone and
    listed as unfinished, a missing one listed, nothing executed or archived."""
    import os

    _run(tmp_path, Toy(xs=(1.0, 2.0)))
    live = RunFolder(tmp_path / "results", "toy", design(Toy(xs=(4.0,)))[0])
    meta = live.begin()
    meta["pid"] = os.getppid()   # a live process (not this one) is running x4
    live._write("meta.json", meta)
    CALLS.clear()
    out = _run(tmp_path, Toy(xs=(1.0, 2.0, 4.0, 5.0)), report_only=True)
    assert CALLS == []
    assert [o.status for o in out] == [DONE, DONE, RUNNING, "missing"]
    assert live.state() == RUNNING and not (live.path / "attempts").exists()
    metrics = json.loads((tmp_path / "reports" / "toy" / "metrics.json").read_text())
    assert metrics["sum"] == 1.0 + 4.0                      # the finished runs only
    page = (tmp_path / "reports" / "toy" / "index.html").read_text()
    assert "Partial report" in page and "x4 running" in page and "x5 missing" in page
    with pytest.raises(Exception, match="runs nothing"):
        _run(tmp_path, Toy(), report_only=True, force=True)


def test_archived_runs_are_restored_into_a_fresh_results_root(tmp_path):
    """A run kept in the study's archive is not executed again where its folder is missing (a
    fresh checkout): its files come back and the report has its metrics; a run whose
    configuration changed (another id) is executed; an existing folder is never overwritten."""
    import dataclasses

    from tbcrun.runs import RunArchive

    CALLS.clear()
    first = _run(tmp_path / "a", Toy(xs=(1.0, 2.0)))
    arch = RunArchive(tmp_path / "archive.json")
    ids = [arch.add(o.folder.path) for o in first]
    assert ids == [o.spec.run_id for o in first] and sorted(arch.runs()) == sorted(ids)
    with pytest.raises(FileNotFoundError, match="no config.json, so not a finished run"):
        arch.add(tmp_path / "a" / "results" / "toy" / "nothing")
    study = dataclasses.replace(TOY, archive=tmp_path / "archive.json")
    CALLS.clear()
    stream = io.StringIO()
    out = run_study(study, Toy(xs=(1.0, 2.0, 5.0)), results_root=tmp_path / "b" / "results",
                    reports_root=tmp_path / "b" / "reports", executor="inline", stream=stream)
    assert CALLS == [5.0]                      # only the run the archive does not hold
    assert [o.status for o in out] == [DONE] * 3
    assert [o.metrics["square"] for o in out] == [1.0, 4.0, 25.0]
    assert "restored 2 finished run(s)" in stream.getvalue()
    meta = json.loads((out[0].folder.path / "meta.json").read_text())
    assert meta["restored_from"] == str(tmp_path / "archive.json")
    assert not (out[0].folder.path / "data.txt").exists()   # data files are not archived
    page = json.loads((tmp_path / "b" / "reports" / "toy" / "metrics.json").read_text())
    assert page["sum"] == 30.0
    # an existing folder is left as it is: a failed one is rerun, not replaced by the archive
    f = out[1].folder.path
    (f / "metrics.json").unlink()
    json.dump(dict(meta, status=FAILED), (f / "meta.json").open("w"))
    CALLS.clear()
    run_study(study, Toy(xs=(1.0, 2.0)), results_root=tmp_path / "b" / "results",
              reports_root=tmp_path / "b" / "reports", executor="inline", stream=io.StringIO())
    assert CALLS == [2.0]
    # only finished runs are archived
    with pytest.raises(ValueError, match="only finished runs"):
        bad = tmp_path / "c"
        bad.mkdir()
        for name in ("config.json", "metrics.json"):
            (bad / name).write_text("{}")
        (bad / "meta.json").write_text(json.dumps({"status": RUNNING, "run_id": "c"}))
        arch.add(bad)


def test_archive_command_refuses_a_study_without_an_archive(capsys):
    from tbcrun.cli import main

    assert main(["archive", "ch8", "some-run-id"]) == 2
    assert "keeps no archive of runs" in capsys.readouterr().err
