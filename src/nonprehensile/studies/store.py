"""The results store of studies: one SQLite file (stdlib :mod:`sqlite3`, WAL mode).

Schema (``SCHEMA_VERSION`` 2)::

    meta(key TEXT PRIMARY KEY, value TEXT)          -- 'schema' -> '2', 'product' -> 'nonprehensile'
    studies(name TEXT PRIMARY KEY, kind TEXT, definition TEXT,   -- definition: canonical JSON
            version TEXT, created TEXT)
    runs(key TEXT PRIMARY KEY, study TEXT, planner TEXT, seed INTEGER, params TEXT,
         status TEXT, metrics TEXT, time_s REAL, compile_s REAL, wall_s REAL, cpu_s REAL,
         worker TEXT, version TEXT, finished TEXT)

``runs.key`` is the run description's stable key (:attr:`.study.RunSpec.key`, which names the
study); ``params`` and ``metrics`` are JSON.  Every finished run is one ``INSERT`` in its own
transaction, written by the client process only; a key already stored is kept (never a
duplicate), so a study killed at any moment resumes from what the file holds.  A store whose
study of the same name was made with another definition is refused (one line).

A new store is made whole or not at all: its schema is written into a temporary file beside
it, which is then linked into place; a full disk leaves nothing (and is reported as an
``OutputWriteError`` with errno ENOSPC: output not written, exit status 1, as is a full disk
while runs are stored).  A store an older version left half-made (some of these tables only,
all empty) is completed when opened for writing.

Schema 1 (before ``runs.cpu_s``; also the stores made with ``cpu_s`` before the version was
raised) is migrated when the store is opened for writing: ``cpu_s`` is added (NULL in the old
rows) and ``meta.schema`` set to 2.  Opened read-only, such a store is read as it is (``cpu_s``
None where it has none).  A store of a newer schema is refused in one line saying so.
"""

from __future__ import annotations

import errno
import json
import math
import os
import sqlite3
import tempfile
from collections.abc import Iterable, Iterator, Mapping
from contextlib import contextmanager
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

from nonprehensile.studies.canonical import canonical_json

__all__ = ["ResultsStore", "SCHEMA_VERSION", "canonical_json"]

SCHEMA_VERSION = "2"
#: schemas this version migrates (opened for writing) or reads as they are (read-only)
_OLDER_SCHEMAS = ("1",)
_PRODUCT = "nonprehensile"

_SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS studies (
    name TEXT PRIMARY KEY, kind TEXT NOT NULL, definition TEXT NOT NULL,
    version TEXT NOT NULL, created TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS runs (
    key TEXT PRIMARY KEY, study TEXT NOT NULL REFERENCES studies(name), planner TEXT, seed INTEGER NOT NULL,
    params TEXT NOT NULL, status TEXT NOT NULL, metrics TEXT NOT NULL,
    time_s REAL, compile_s REAL, wall_s REAL, cpu_s REAL, worker TEXT, version TEXT NOT NULL,
    finished TEXT NOT NULL);
CREATE INDEX IF NOT EXISTS runs_by_study ON runs(study);
"""
_OUR_TABLES = frozenset({"meta", "studies", "runs"})
_RUN_COLUMNS = ("key", "study", "planner", "seed", "params", "status", "metrics", "time_s", "compile_s",
                "wall_s", "cpu_s", "worker", "version", "finished")


def _now() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="seconds")


class ResultsStore:
    """A study's results in one SQLite file.

    Opening checks the file (one-line ``ValueError`` naming it when it is not a results store
    or cannot be written) and creates it with its schema when missing.

    Parameters
    ----------
    path : str or path-like
        The ``.sqlite`` file; its folder must exist.
    readonly : bool
        Open an existing store for reading only (``summary``): nothing is created.

    Examples
    --------
    >>> import tempfile, os
    >>> d = tempfile.mkdtemp()
    >>> store = ResultsStore(os.path.join(d, "s.sqlite"))
    >>> store.studies()
    []
    >>> store.close()
    """

    def __init__(self, path: str | os.PathLike[str], *, readonly: bool = False) -> None:
        self.path = Path(path)
        self._con: sqlite3.Connection | None = None
        self._select = ", ".join(_RUN_COLUMNS)  # what rows() selects (an old store read-only: NULL for a new column)
        where = f"path: {self.path}"
        if str(path) in ("", "-") or "\0" in str(path):
            raise ValueError(f"path: expected a .sqlite file path (got {str(path)!r})")
        exists = self.path.exists()
        if exists and not self.path.is_file():
            raise ValueError(f"{where}: not a file")
        if readonly and not exists:
            raise ValueError(f"{where}: no such file")
        if not exists:
            parent = self.path.parent
            if not parent.is_dir():
                raise ValueError(f"{where}: its folder {parent} does not exist")
            if not os.access(parent, os.W_OK | os.X_OK):
                raise ValueError(f"{where}: its folder {parent} is not writable")
        elif not readonly and not os.access(self.path, os.W_OK):
            raise ValueError(f"{where}: not writable")
        try:
            if not exists and not readonly:
                _create(self.path, where)  # whole or not at all: never a half-made store
            if readonly:
                con = sqlite3.connect(f"{self.path.resolve().as_uri()}?mode=ro", uri=True, timeout=30.0)
            else:
                con = sqlite3.connect(self.path, timeout=30.0)
            self._con = con
            con.execute("PRAGMA foreign_keys=ON")
            tables = {r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type='table'")}
            if tables and not _OUR_TABLES <= tables and not (not readonly and _half_made(con, tables)):
                raise ValueError(f"{where}: not a nonprehensile results store (tables: {', '.join(sorted(tables))})")
            if _OUR_TABLES <= tables:
                self._check_schema(con, where, readonly)
            elif readonly:
                raise ValueError(f"{where}: an empty database, not a results store")
            if not readonly:
                # WAL: a reader (summary, a test) never blocks the writer; NORMAL sync is
                # durable against a killed process (a power cut may lose the last commits)
                con.execute("PRAGMA journal_mode=WAL")
                con.execute("PRAGMA synchronous=NORMAL")
                if not _OUR_TABLES <= tables:  # an empty file (or one a crash left half-made): made here
                    _make_schema(con)
        except sqlite3.OperationalError as exc:  # cannot be opened or created (a read-only file system, ...)
            self.close()
            _raise_if_full(exc, where)
            raise ValueError(f"{where}: cannot be opened as a results store ({exc})") from None
        except sqlite3.DatabaseError as exc:  # not a database at all, or a damaged one
            self.close()
            raise ValueError(f"{where}: not a results store ({exc})") from None
        except BaseException:
            self.close()
            raise

    def _check_schema(self, con: sqlite3.Connection, where: str, readonly: bool) -> None:
        """Check an existing store's schema; migrate an older one (writable) or read it as it is."""
        meta = dict(con.execute("SELECT key, value FROM meta"))
        schema = meta.get("schema")
        if meta.get("product") != _PRODUCT:
            raise ValueError(f"{where}: not a nonprehensile results store (meta {meta})")
        if schema != SCHEMA_VERSION and schema not in _OLDER_SCHEMAS:
            if isinstance(schema, str) and schema.isdigit() and int(schema) > int(SCHEMA_VERSION):
                raise ValueError(f"{where}: made by a newer version of nonprehensile (store schema {schema}; this "
                                 f"version reads schemas up to {SCHEMA_VERSION}): upgrade nonprehensile to read it")
            raise ValueError(f"{where}: not a nonprehensile results store of schema {SCHEMA_VERSION} (meta {meta})")
        cols = [r[1] for r in con.execute("PRAGMA table_info(runs)")]
        # schema 1 stores lack cpu_s, or have it (made between the column and the version bump)
        allowed = [set(_RUN_COLUMNS)] + ([set(_RUN_COLUMNS) - {"cpu_s"}] if schema in _OLDER_SCHEMAS else [])
        if len(cols) != len(set(cols)) or set(cols) not in allowed:
            raise ValueError(f"{where}: malformed runs table for schema {schema} (columns {', '.join(cols)})")
        if schema == SCHEMA_VERSION:
            return
        if readonly:  # read as it is: a column it lacks reads as NULL
            self._select = ", ".join(c if c in cols else f"NULL AS {c}" for c in _RUN_COLUMNS)
            return
        with con:  # one transaction: the column and the version together
            if "cpu_s" not in cols:
                con.execute("ALTER TABLE runs ADD COLUMN cpu_s REAL")
            con.execute("UPDATE meta SET value = ? WHERE key = 'schema'", (SCHEMA_VERSION,))

    # ------------------------------------------------------------------------------ life
    @property
    def connection(self) -> sqlite3.Connection:
        if self._con is None:
            raise ValueError(f"path: {self.path}: the store is closed")
        return self._con

    def close(self) -> None:
        """Close the file (idempotent)."""
        if self._con is not None:
            self._con.close()
            self._con = None

    @contextmanager
    def _writing(self) -> Iterator[sqlite3.Connection]:
        """One write transaction; a full disk is an ``OutputWriteError`` (errno ENOSPC, exit
        status 1), the transaction rolled back (the store keeps what it held)."""
        try:
            with self.connection as con:
                yield con
        except sqlite3.OperationalError as exc:
            _raise_if_full(exc, f"path: {self.path}")
            raise

    def __enter__(self) -> ResultsStore:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    # ------------------------------------------------------------------------------ studies
    def studies(self) -> list[dict[str, Any]]:
        """Every study in the store: ``name``, ``kind``, ``definition`` (a dict), ``version``,
        ``created``, ``runs`` (rows stored), by name."""
        out = []
        for name, kind, definition, version, created in self.connection.execute(
                "SELECT name, kind, definition, version, created FROM studies ORDER BY name"):
            n = self.connection.execute("SELECT COUNT(*) FROM runs WHERE study = ?", (name,)).fetchone()[0]
            out.append({"name": name, "kind": kind, "definition": json.loads(definition), "version": version,
                        "created": created, "runs": int(n)})
        return out

    def study(self, name: str | None = None) -> dict[str, Any]:
        """One study's entry (:meth:`studies`); ``name`` may be left out when the store holds
        exactly one. One-line ``ValueError`` otherwise."""
        found = self.studies()
        if name is None:
            if len(found) != 1:
                names = ", ".join(s["name"] for s in found) or "none"
                raise ValueError(f"name: {self.path} holds {len(found)} studies ({names}); name one")
            return found[0]
        for s in found:
            if s["name"] == name:
                return s
        raise ValueError(f"name: no study {name!r} in {self.path} (it holds: "
                         f"{', '.join(s['name'] for s in found) or 'none'})")

    def open_study(self, name: str, kind: str, definition: Mapping[str, Any], version: str) -> None:
        """Register a study, or check that the stored one of that name has the same kind and
        definition (one-line ``ValueError`` naming the first differing field)."""
        text = canonical_json(definition)
        row = self.connection.execute("SELECT kind, definition FROM studies WHERE name = ?", (name,)).fetchone()
        if row is None:
            with self._writing():
                self.connection.execute("INSERT INTO studies VALUES (?, ?, ?, ?, ?)",
                                        (name, kind, text, version, _now()))
            return
        old_kind, old_text = row
        if old_kind != kind:
            raise ValueError(f"path: {self.path} holds study {name!r} of kind {old_kind}, not {kind} "
                             "(use another file or study name)")
        if old_text != text:
            old, new = json.loads(old_text), json.loads(text)
            diff = sorted(k for k in set(old) | set(new) if old.get(k) != new.get(k))
            first = diff[0] if diff else "definition"
            raise ValueError(f"path: {self.path} holds study {name!r} with another definition ({first}: "
                             f"stored {_short(old.get(first))}, asked {_short(new.get(first))}); use another file "
                             "or study name")

    # ------------------------------------------------------------------------------ runs
    def keys(self, study: str) -> set[str]:
        """The keys of the runs stored for ``study``."""
        return {r[0] for r in self.connection.execute("SELECT key FROM runs WHERE study = ?", (study,))}

    def put(self, row: Mapping[str, Any]) -> bool:
        """Write one finished run in its own transaction; False when its key was already
        stored (the stored row is kept)."""
        values = (row["key"], row["study"], row.get("planner"), int(row["seed"]), canonical_json(row["params"]),
                  str(row["status"]), canonical_json(row["metrics"]), _real(row.get("time_s")),
                  _real(row.get("compile_s")), _real(row.get("wall_s")), _real(row.get("cpu_s")), row.get("worker"),
                  str(row["version"]),
                  row.get("finished") or _now())
        with self._writing():
            # columns by name: a migrated store holds them in another order
            cur = self.connection.execute(f"INSERT OR IGNORE INTO runs ({', '.join(_RUN_COLUMNS)}) "
                                          f"VALUES ({', '.join('?' * len(values))})", values)
        return cur.rowcount == 1

    def put_many(self, rows: Iterable[Mapping[str, Any]]) -> int:
        """:meth:`put` each row (each its own transaction); how many were new."""
        return sum(self.put(r) for r in rows)

    def rows(self, study: str | None = None) -> list[dict[str, Any]]:
        """A study's runs as dicts (``params`` and ``metrics`` decoded), ordered by key; ``study``
        may be left out when the store holds one study.

        Examples
        --------
        >>> import tempfile, os
        >>> store = ResultsStore(os.path.join(tempfile.mkdtemp(), "s.sqlite"))
        >>> store.open_study("demo", "sweep", {"task": "grasp-8.2"}, "0.1.0")
        >>> store.put({"key": "demo:rrt:0", "study": "demo", "planner": "rrt", "seed": 0, "params": {},
        ...            "status": "solved", "metrics": {"samples": 12}, "version": "0.1.0"})
        True
        >>> [(r["key"], r["metrics"]["samples"]) for r in store.rows()]
        [('demo:rrt:0', 12)]
        """
        name = self.study(study)["name"]
        cur = self.connection.execute(f"SELECT {self._select} FROM runs WHERE study = ? ORDER BY key",
                                      (name,))
        out = []
        for values in cur:
            row = dict(zip(_RUN_COLUMNS, values))
            row["params"], row["metrics"] = json.loads(row["params"]), json.loads(row["metrics"])
            out.append(row)
        return out

    def summary(self, study: str | None = None) -> dict[str, Any]:
        """The study's summary computed from the stored rows alone (by its kind:
        :func:`nonprehensile.studies.study.summarize`)."""
        from nonprehensile.studies.study import summarize

        entry = self.study(study)
        return summarize(entry, self.rows(entry["name"]))


def _make_schema(con: sqlite3.Connection) -> None:
    """The schema and the meta rows, in one transaction (all of it or nothing)."""
    con.executescript("BEGIN;\n" + _SCHEMA + f"INSERT OR IGNORE INTO meta VALUES ('schema', '{SCHEMA_VERSION}');\n"
                      f"INSERT OR IGNORE INTO meta VALUES ('product', '{_PRODUCT}');\nCOMMIT;")


def _half_made(con: sqlite3.Connection, tables: set[str]) -> bool:
    """Whether a store holds some of our tables only, all of them empty: made by an earlier
    version that stopped while writing its schema (a full disk); its schema is completed."""
    if not tables < _OUR_TABLES:
        return False
    ours = sqlite3.connect(":memory:")
    try:
        ours.executescript(_SCHEMA)
        for t in tables:
            cols = [r[1] for r in con.execute(f"PRAGMA table_info({t})")]
            if cols != [r[1] for r in ours.execute(f"PRAGMA table_info({t})")]:
                return False
            if con.execute(f"SELECT COUNT(*) FROM {t}").fetchone()[0]:
                return False
    finally:
        ours.close()
    return True


_FULL_CODES = (getattr(sqlite3, "SQLITE_FULL", 13),)


def _raise_if_full(exc: BaseException, where: str) -> None:
    """A full disk (SQLITE_FULL, or ENOSPC from the OS) as an ``OutputWriteError`` with errno
    ENOSPC: output not written (exit status 1), not a bad path."""
    from nonprehensile.output import OutputWriteError

    code = getattr(exc, "sqlite_errorcode", None)
    full = ((code is not None and code & 0xFF in _FULL_CODES) or getattr(exc, "errno", None) == errno.ENOSPC
            or (isinstance(exc, sqlite3.OperationalError) and "disk is full" in str(exc)))
    if full:
        raise OutputWriteError(errno.ENOSPC, f"{where}: cannot write the results store (disk full)") from None
    if code is not None and code & 0xFF == getattr(sqlite3, "SQLITE_IOERR", 10):
        raise OutputWriteError(errno.EIO, f"{where}: cannot write the results store (I/O error: {exc})") from None


def _create(path: Path, where: str) -> None:
    """A new store at ``path``, made whole in a temporary file beside it and then linked into
    place (a concurrent maker's store, there first, is kept): on any failure nothing is left."""
    from nonprehensile.output import new_file_mode

    try:
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    except OSError as exc:
        _raise_if_full(exc, where)
        raise ValueError(f"{where}: cannot be created ({exc.strerror})") from None
    os.close(fd)
    try:
        os.chmod(tmp, new_file_mode())
        con = sqlite3.connect(tmp)
        try:
            _make_schema(con)  # rollback journal: the file is whole once this returns
        finally:
            con.close()
        try:
            os.link(tmp, path)  # never replaces a store made meanwhile
        except FileExistsError:
            pass
        except OSError:  # a file system without hard links
            if not path.exists():
                os.replace(tmp, path)
    except (OSError, sqlite3.Error) as exc:
        _raise_if_full(exc, where)
        if isinstance(exc, OSError):
            raise ValueError(f"{where}: cannot be created ({exc.strerror or exc})") from None
        raise
    finally:
        for leftover in (tmp, tmp + "-journal"):
            try:
                os.unlink(leftover)
            except FileNotFoundError:
                pass


def _real(v: Any) -> float | None:
    if v is None:
        return None
    v = float(v)
    return v if math.isfinite(v) else None


def _short(v: Any) -> str:
    text = json.dumps(v)
    return text if len(text) <= 60 else text[:57] + "..."
