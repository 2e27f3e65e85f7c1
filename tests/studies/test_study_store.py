"""The results store: schema, one row per key, refusals (malformed file, another study
definition), read-only opening, and the runner's resume in process."""

from __future__ import annotations

import sqlite3

import pytest

from nonprehensile.studies import ResultsStore, RunSpec, Study, run_study
from nonprehensile.studies.store import SCHEMA_VERSION, canonical_json
from nonprehensile.studies.demo import demo_run, demo_study


def _row(key="demo:t:-:0", seed=0, **metrics):
    return {"key": key, "study": "demo", "planner": None, "seed": seed, "params": {}, "status": "ok",
            "metrics": metrics or {"square": seed * seed}, "time_s": 0.5, "compile_s": None, "wall_s": 0.6, "cpu_s": 0.55,
            "worker": "w:1", "version": "9.9.9"}


def test_schema_wal_and_one_row_per_key(tmp_path):
    path = tmp_path / "s.sqlite"
    with ResultsStore(path) as store:
        store.open_study("demo", "sweep", {"task": "t"}, "9.9.9")
        assert store.put(_row()) is True
        assert store.put(_row(square=99)) is False  # the stored row is kept
        assert store.put_many([_row("demo:t:-:1", 1), _row("demo:t:-:1", 1)]) == 1
    con = sqlite3.connect(path)
    assert con.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
    assert dict(con.execute("SELECT key, value FROM meta")) == {"schema": SCHEMA_VERSION, "product": "nonprehensile"}
    rows = con.execute("SELECT key, metrics, version, wall_s FROM runs ORDER BY key").fetchall()
    assert rows == [("demo:t:-:0", '{"square":0}', "9.9.9", 0.6), ("demo:t:-:1", '{"square":1}', "9.9.9", 0.6)]
    pk = [r[1] for r in con.execute("PRAGMA table_info(runs)") if r[5]]
    assert pk == ["key"]


def test_rows_decode_and_non_finite_metrics_are_null(tmp_path):
    with ResultsStore(tmp_path / "s.sqlite") as store:
        store.open_study("demo", "sweep", {"task": "t"}, "9.9.9")
        store.put(_row(err=float("nan"), xs=[1.0, float("inf")]))
        (row,) = store.rows()
        assert row["metrics"] == {"err": None, "xs": [1.0, None]} and row["params"] == {}
        assert store.study()["runs"] == 1 and store.study("demo")["definition"] == {"task": "t"}


def test_another_definition_under_the_same_name_is_refused(tmp_path):
    path = tmp_path / "s.sqlite"
    with ResultsStore(path) as store:
        store.open_study("demo", "sweep", {"task": "t", "max_samples": 100}, "1")
        store.open_study("demo", "sweep", {"max_samples": 100, "task": "t"}, "2")  # the same: accepted
        with pytest.raises(ValueError, match=r"^path: .*'demo' with another definition \(max_samples: "
                                             r"stored 100, asked 200\)"):
            store.open_study("demo", "sweep", {"task": "t", "max_samples": 200}, "1")
        with pytest.raises(ValueError, match="of kind sweep, not robustness"):
            store.open_study("demo", "robustness", {"task": "t", "max_samples": 100}, "1")
        store.open_study("other", "sweep", {"task": "u"}, "1")  # another name: another study
        with pytest.raises(ValueError, match="holds 2 studies"):
            store.rows()
        with pytest.raises(ValueError, match="no study 'x'"):
            store.rows("x")


@pytest.mark.parametrize("content", [b"not a database at all" * 10, None])
def test_a_malformed_store_is_one_line(tmp_path, content):
    path = tmp_path / "bad.sqlite"
    if content is None:  # a real SQLite file of someone else's
        con = sqlite3.connect(path)
        con.execute("CREATE TABLE runs (x INTEGER)")
        con.commit()
        con.close()
    else:
        path.write_bytes(content)
    before = path.read_bytes()
    with pytest.raises(ValueError) as exc:
        ResultsStore(path)
    assert str(exc.value).startswith(f"path: {path}: not a") and "\n" not in str(exc.value)
    assert path.read_bytes() == before  # left as it was


def test_paths_that_cannot_hold_a_store(tmp_path):
    with pytest.raises(ValueError, match="does not exist"):
        ResultsStore(tmp_path / "no" / "s.sqlite")
    with pytest.raises(ValueError, match="not a file"):
        ResultsStore(tmp_path)
    with pytest.raises(ValueError, match="no such file"):
        ResultsStore(tmp_path / "missing.sqlite", readonly=True)
    with pytest.raises(ValueError, match="expected a .sqlite file path"):
        ResultsStore("-")


def test_canonical_json_is_order_free():
    assert canonical_json({"b": 1, "a": {"d": 2, "c": 3}}) == '{"a":{"c":3,"d":2},"b":1}'


def test_run_specs_and_studies_check_their_fields():
    with pytest.raises(ValueError, match="^seed:"):
        RunSpec("demo", "t", None, -1)
    with pytest.raises(ValueError, match="^study:"):
        RunSpec("a:b", "t", None, 0)
    s = RunSpec("demo", "t", "rrt", 1, (("b", 2), ("a", 1.5)))
    assert s.params == (("a", 1.5), ("b", 2)) and s.key == "demo:t:rrt:1:a=1.5:b=2" and hash(s) == hash(
        RunSpec("demo", "t", "rrt", 1, (("a", 1.5), ("b", 2))))
    with pytest.raises(ValueError, match="^runs: two runs share a key"):
        Study("demo", "sweep", {}, (s, s), demo_run)
    with pytest.raises(ValueError, match="^kind:"):
        Study("demo", "nosuch", {}, (), demo_run)

    def local(context, spec):
        return {}

    with pytest.raises(ValueError, match="^run: expected a module-level function"):
        Study("demo", "sweep", {}, (), local)


def test_resume_in_process_skips_what_is_stored(tmp_path):
    path = tmp_path / "s.sqlite"
    with ResultsStore(path) as store:
        first = run_study(demo_study(3), store, workers=0, progress=False)
        assert (first.done, first.skipped, first.complete) == (3, 0, True)
        again = run_study(demo_study(3), store, workers=0, progress=False)
        assert (again.done, again.skipped, again.workers) == (0, 3, 0)
        more = run_study(demo_study(6), store, workers=0, progress=False, chunk=2)
        assert (more.done, more.skipped) == (3, 3)
        assert [r["seed"] for r in store.rows("demo")] == list(range(6))


def test_bad_runner_arguments(tmp_path):
    with ResultsStore(tmp_path / "s.sqlite") as store:
        with pytest.raises(ValueError, match="^workers:"):
            run_study(demo_study(1), store, workers=-1)
        with pytest.raises(ValueError, match="^chunk:"):
            run_study(demo_study(1), store, chunk=0)
        with pytest.raises(ValueError, match="^study:"):
            run_study("demo", store)


_SCHEMA_1 = """
CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE studies (name TEXT PRIMARY KEY, kind TEXT NOT NULL, definition TEXT NOT NULL,
                      version TEXT NOT NULL, created TEXT NOT NULL);
CREATE TABLE runs (key TEXT PRIMARY KEY, study TEXT NOT NULL REFERENCES studies(name), planner TEXT,
                   seed INTEGER NOT NULL, params TEXT NOT NULL, status TEXT NOT NULL, metrics TEXT NOT NULL,
                   time_s REAL, compile_s REAL, wall_s REAL, worker TEXT, version TEXT NOT NULL, finished TEXT NOT NULL);
INSERT INTO meta VALUES ('schema', '1'), ('product', 'nonprehensile');
INSERT INTO studies VALUES ('demo', 'demo', '{"param":"seed","task":"demo"}', '0.0.9', '2026-01-01T00:00:00+00:00');
INSERT INTO runs VALUES ('demo:t:-:0', 'demo', NULL, 0, '{}', 'ok', '{"square":0}', 0.0, 0.0, 0.1, 'w:1', '0.0.9',
                         '2026-01-01T00:00:00+00:00');
"""


def _old_store(path, with_cpu=False):
    con = sqlite3.connect(path)
    ddl = _SCHEMA_1.replace("wall_s REAL, worker", "wall_s REAL, cpu_s REAL, worker") if with_cpu else _SCHEMA_1
    if with_cpu:
        ddl = ddl.replace("0.1, 'w:1'", "0.1, 0.05, 'w:1'")
    con.executescript(ddl)
    con.close()


def test_a_schema_1_store_reads_read_only_as_it_is(tmp_path):
    path = tmp_path / "old.sqlite"
    _old_store(path)
    before = path.read_bytes()
    with ResultsStore(path, readonly=True) as store:
        (row,) = store.rows()
        assert row["cpu_s"] is None and row["metrics"] == {"square": 0} and row["wall_s"] == 0.1
    assert path.read_bytes() == before


@pytest.mark.parametrize("with_cpu", [False, True])
def test_a_schema_1_store_is_migrated_and_resumes(tmp_path, with_cpu):
    path = tmp_path / "old.sqlite"
    _old_store(path, with_cpu)
    with ResultsStore(path) as store:
        run = run_study(demo_study(3), store, workers=0, progress=False)
        assert (run.skipped, run.done) == (1, 2)
        rows = store.rows("demo")
        assert [r["metrics"]["square"] for r in rows] == [0, 1, 4]
        assert rows[0]["cpu_s"] == (0.05 if with_cpu else None) and all(r["cpu_s"] is not None for r in rows[1:])
    con = sqlite3.connect(path)
    assert dict(con.execute("SELECT key, value FROM meta"))["schema"] == SCHEMA_VERSION == "2"
    con.close()
    with ResultsStore(path) as store:  # migrated once: opens as a current store
        assert len(store.rows("demo")) == 3


def test_a_newer_store_is_refused_in_one_line(tmp_path):
    path = tmp_path / "new.sqlite"
    ResultsStore(path).close()
    con = sqlite3.connect(path)
    con.execute("UPDATE meta SET value = '7' WHERE key = 'schema'")
    con.commit()
    con.close()
    for readonly in (False, True):
        with pytest.raises(ValueError) as exc:
            ResultsStore(path, readonly=readonly)
        assert "made by a newer version of nonprehensile (store schema 7" in str(exc.value)
        assert "\n" not in str(exc.value)


def test_a_schema_1_runs_table_of_other_columns_is_malformed(tmp_path):
    path = tmp_path / "odd.sqlite"
    con = sqlite3.connect(path)
    con.executescript(_SCHEMA_1.replace("wall_s REAL, worker", "wall_s REAL, extra REAL, worker").replace(
        "0.1, 'w:1'", "0.1, 1.0, 'w:1'"))
    con.close()
    with pytest.raises(ValueError, match="malformed runs table for schema 1"):
        ResultsStore(path)


def test_the_demo_study_summarises_from_its_rows(tmp_path, capsys):
    # once raised KeyError: 'seed' (it was summarised as a sweep of a parameter it has not)
    from nonprehensile.cli import main
    from nonprehensile.studies import plot_study, summary_lines

    path = tmp_path / "demo.sqlite"
    with ResultsStore(path) as store:
        run_study(demo_study(4), store, workers=0, progress=False)
        s = store.summary("demo")
        assert (s["kind"], s["runs"], s["seeds"], s["sum_of_squares"]) == ("demo", 4, [0, 1, 2, 3], 14)
        entry, rows = store.study("demo"), store.rows("demo")
        assert summary_lines(entry, rows) == ["demo: 4 runs (seeds 0-3), sum of the squares 14"]
        assert plot_study(entry, rows).axes[0].lines[0].get_ydata().tolist() == [0, 1, 4, 9]
    assert main(["experiment", "summary", str(path), "--plot", str(tmp_path / "d.png")]) == 0
    assert "sum of the squares 14" in capsys.readouterr().out and (tmp_path / "d.png").stat().st_size > 0


# ------------------------------------------------------------------ full disks (issue 17 item 7)
def _disk_full(*_a, **_k):
    exc = sqlite3.OperationalError("database or disk is full")
    exc.sqlite_errorcode = 13  # SQLITE_FULL, as sqlite3 sets it
    raise exc


def test_a_store_is_created_whole_or_not_at_all(tmp_path, monkeypatch):
    import errno

    from nonprehensile.output import OutputWriteError
    from nonprehensile.studies import store as store_module

    path = tmp_path / "s.sqlite"
    real = store_module._make_schema

    def half(con):  # a full disk after the first table
        con.execute("CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL)")
        _disk_full()

    for failing in (half, _disk_full):
        monkeypatch.setattr(store_module, "_make_schema", failing)
        with pytest.raises(OutputWriteError) as exc:
            ResultsStore(path)
        assert exc.value.errno == errno.ENOSPC and str(exc.value) == (
            f"path: {path}: cannot write the results store (disk full)")
        assert list(tmp_path.iterdir()) == []  # no half-made store, no temporary file
    monkeypatch.setattr(store_module, "_make_schema", real)
    with ResultsStore(path) as store:  # the next run makes it
        assert store.studies() == []
    assert sorted(p.name for p in tmp_path.iterdir() if not p.name.endswith(("-wal", "-shm"))) == ["s.sqlite"]


def test_a_store_an_older_version_left_half_made_is_completed(tmp_path):
    path = tmp_path / "s.sqlite"
    con = sqlite3.connect(path)  # what a full disk left: our first table, empty
    con.execute("CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL)")
    con.commit()
    con.close()
    with ResultsStore(path) as store:
        store.open_study("demo", "sweep", {"task": "t"}, "1")
        assert store.put(_row())
    with ResultsStore(path, readonly=True) as store:
        assert [r["key"] for r in store.rows("demo")] == ["demo:t:-:0"]


def test_a_full_disk_while_storing_is_a_write_error_and_keeps_the_rows(tmp_path, monkeypatch):
    import errno

    from nonprehensile.output import OutputWriteError

    path = tmp_path / "s.sqlite"
    with ResultsStore(path) as store:
        store.open_study("demo", "sweep", {"task": "t"}, "1")
        assert store.put(_row())

        class Full:  # the connection, but its writes find the disk full
            def __init__(self, con):
                self._con = con

            def __getattr__(self, name):
                return getattr(self._con, name)

            def __enter__(self):
                return self._con.__enter__()

            def __exit__(self, *exc):
                return self._con.__exit__(*exc)

            def execute(self, sql, *args):
                if sql.lstrip().upper().startswith("INSERT"):
                    _disk_full()
                return self._con.execute(sql, *args)

        real = store._con
        store._con = Full(real)
        with pytest.raises(OutputWriteError) as exc:
            store.put(_row("demo:t:-:1", seed=1))
        assert exc.value.errno == errno.ENOSPC and "\n" not in str(exc.value)
        with pytest.raises(OutputWriteError):
            store.open_study("other", "sweep", {"task": "u"}, "1")
        store._con = real
    with ResultsStore(path, readonly=True) as store:
        assert [r["key"] for r in store.rows("demo")] == ["demo:t:-:0"]
