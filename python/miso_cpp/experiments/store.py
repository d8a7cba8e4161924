"""The results store: one SQLite file, one row per finished run.

Each finished run is written in one transaction (the run row, its convergence curve and its
diagnostics), in WAL mode with synchronous=FULL, so a process killed at any moment (kill -9
included) loses only the runs that had not finished and leaves the file consistent. The unique
``key`` (algorithm, parameters, problem, budget, run index, base seed) makes a re-run skip
finished runs. Only the process that collects results writes; workers never touch the file.

Schema version 2 added ``init_nfev`` (the evaluations of a problem's own start, such as the UAV
suite's feasible-path sampler, which the run's ``nfev`` does not include). A version-1 store is
upgraded when it is opened for writing; its earlier runs keep ``init_nfev`` NULL (not recorded),
and a version-1 store opened read-only reads as NULL there too.
"""

from __future__ import annotations

import ast
import contextlib
import io
import json
import sqlite3
import time
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["ResultStore", "RUN_COLUMNS"]

SCHEMA_VERSION = 2

_SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (name TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS runs (
    id INTEGER PRIMARY KEY,
    key TEXT NOT NULL UNIQUE,
    algorithm TEXT NOT NULL,
    params TEXT NOT NULL,
    problem TEXT NOT NULL,
    suite TEXT NOT NULL,
    func TEXT NOT NULL,
    dim INTEGER NOT NULL,
    pop_size INTEGER NOT NULL,
    max_iter INTEGER NOT NULL,
    max_evals INTEGER NOT NULL,
    constraint_handling TEXT NOT NULL,
    run INTEGER NOT NULL,
    base_seed INTEGER NOT NULL,
    seed TEXT NOT NULL,
    fun REAL,
    optimum REAL,
    error REAL,
    x TEXT NOT NULL,
    nfev INTEGER NOT NULL,
    nit INTEGER NOT NULL,
    status INTEGER NOT NULL,
    message TEXT NOT NULL,
    feasible INTEGER NOT NULL,
    violation REAL NOT NULL,
    wall_time REAL NOT NULL,
    cpu_time REAL NOT NULL,
    version TEXT NOT NULL,
    finished_at TEXT NOT NULL DEFAULT (datetime('now')),
    init_nfev INTEGER
);
CREATE TABLE IF NOT EXISTS curves (
    run_id INTEGER PRIMARY KEY REFERENCES runs(id) ON DELETE CASCADE,
    nfev BLOB NOT NULL,
    best BLOB NOT NULL
);
CREATE TABLE IF NOT EXISTS diagnostics (
    run_id INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
    name TEXT NOT NULL,
    data BLOB NOT NULL,
    PRIMARY KEY (run_id, name)
);
CREATE INDEX IF NOT EXISTS runs_problem ON runs(problem, algorithm);
"""

#: Columns of :meth:`ResultStore.runs` (the tidy one-row-per-run table).
RUN_COLUMNS = (
    "id", "algorithm", "params", "problem", "suite", "func", "dim", "pop_size", "max_iter", "max_evals",
    "constraint_handling", "run", "base_seed", "seed", "fun", "optimum", "error", "x", "nfev", "nit", "status",
    "message", "feasible", "violation", "wall_time", "cpu_time", "version", "finished_at", "init_nfev",
)
#: The columns added after schema version 1 (a version-1 store lacks them).
_ADDED_COLUMNS = {"init_nfev": "INTEGER"}


def _blob(a: np.ndarray) -> bytes:
    buf = io.BytesIO()
    np.save(buf, np.ascontiguousarray(a), allow_pickle=False)
    return buf.getvalue()


#: The .npy headers seen so far, by their bytes: (dtype, shape, Fortran order). A store holds
#: thousands of curves of a handful of shapes, and np.load parses each header anew (a Python
#: literal_eval per array, most of the time of reading a store's curves).
_NPY_HEADERS: dict[bytes, tuple[np.dtype, tuple[int, ...], bool]] = {}


def _unblob(b: bytes) -> np.ndarray:
    """The array of a :func:`_blob` (the .npy format); the same array np.load returns."""
    if b[:6] == b"\x93NUMPY" and b[6] in (1, 2, 3):
        size = 2 if b[6] == 1 else 4
        start = 8 + size
        end = start + int.from_bytes(b[8:start], "little")
        header = bytes(b[start:end])
        known = _NPY_HEADERS.get(header)
        if known is None:
            d = ast.literal_eval(header.decode("latin1" if b[6] < 3 else "utf8"))
            dtype = np.dtype(d["descr"])
            if not dtype.hasobject:
                known = _NPY_HEADERS[header] = (dtype, tuple(d["shape"]), bool(d["fortran_order"]))
        if known is not None:
            dtype, shape, fortran = known
            count = int(np.prod(shape, dtype=np.int64))
            flat = np.frombuffer(b, dtype=dtype, count=count, offset=end).copy()
            return flat.reshape(shape, order="F" if fortran else "C")
    return np.load(io.BytesIO(b), allow_pickle=False)


def _real(v: Any) -> float | None:
    """SQLite REAL cannot hold NaN (it becomes NULL); inf is kept."""
    v = float(v)
    return None if np.isnan(v) else v


# How long opening a store waits for another process holding it (SQLite's busy timeout).
_BUSY_TIMEOUT = 60.0


def _is_busy(exc: sqlite3.OperationalError) -> bool:
    return "database is locked" in str(exc) or "busy" in str(exc)


def _while_busy(open_it: Any) -> Any:
    """``open_it()``, tried again while SQLite reports the file busy, for up to ``_BUSY_TIMEOUT`` s.

    SQLite's busy timeout does not cover every statement: changing the journal mode, and reading a
    write-ahead-log file while the last other connection to it is closing, report "database is
    locked" at once (sqlite.org/wal.html, "Sometimes Queries Return SQLITE_BUSY"). Opening leaves
    nothing half done when it fails (its one write is a transaction), so it can simply start again."""
    deadline = time.monotonic() + _BUSY_TIMEOUT
    pause = 0.005
    while True:
        try:
            return open_it()
        except sqlite3.OperationalError as exc:
            if not _is_busy(exc) or time.monotonic() + pause > deadline:
                raise
        time.sleep(pause)
        pause = min(2 * pause, 0.25)


class ResultStore:
    """A SQLite results file (created on first use).

    Parameters
    ----------
    path : str or path
        The SQLite file.
    readonly : bool
        Open an existing file for reading only (``report``, ``plot``, ``export``): it works on a file
        or a directory that cannot be written.

    Notes
    -----
    Every error names the file.
    """

    def __init__(self, path: str | Path, *, readonly: bool = False) -> None:
        self.path = Path(path)
        self.readonly = bool(readonly)
        self._missing: set[str] = set()  # columns a read-only version-1 store lacks
        if self.path.is_dir():
            raise ValueError(f"results store path is a directory: {self.path}")
        if readonly:
            if not self.path.is_file():
                raise ValueError(f"no results store at {self.path}")
        else:
            try:
                self.path.parent.mkdir(parents=True, exist_ok=True)
            except OSError as exc:
                raise ValueError(f"cannot create the directory of results store {self.path}: "
                                 f"{exc.strerror or exc}") from None
        with self._errors():
            self._db = _while_busy(self._open)

    def _open(self) -> sqlite3.Connection:
        db = self._open_readonly() if self.readonly else self._open_writable()
        try:
            self._check_schema()
        except BaseException:
            db.close()
            raise
        return db

    def _open_writable(self) -> sqlite3.Connection:
        db = sqlite3.connect(str(self.path), timeout=_BUSY_TIMEOUT, isolation_level=None)
        try:
            self._db = db
            db.execute("PRAGMA foreign_keys=ON")
            # Nothing is written into a file that is neither empty nor a results store (not even
            # its journal mode): it is recognised first, by reading only.
            self._check_foreign()
            db.execute("PRAGMA journal_mode=WAL")
            db.execute("PRAGMA synchronous=FULL")
            # The schema and its version are created in one write transaction, so that processes
            # opening a new store at once see either nothing or all of it; the check runs again
            # inside the transaction, since another process may have created it meanwhile. Taking
            # the write lock here also makes opening for writing fail now, not after the first run.
            db.execute("BEGIN IMMEDIATE")
            try:
                if self._check_foreign() == "empty":
                    for statement in _SCHEMA.split(";"):
                        if statement.strip():
                            db.execute(statement)
                db.execute("INSERT OR IGNORE INTO meta VALUES ('schema_version', ?)", (str(SCHEMA_VERSION),))
                db.execute("COMMIT")
            except BaseException:
                db.execute("ROLLBACK")
                raise
        except BaseException:
            db.close()
            raise
        return db

    def _open_readonly(self) -> sqlite3.Connection:
        uri = self.path.resolve().as_uri() + "?mode=ro"
        try:
            db = sqlite3.connect(uri, uri=True, timeout=_BUSY_TIMEOUT, isolation_level=None)
            db.execute("SELECT COUNT(*) FROM sqlite_master").fetchone()
        except sqlite3.OperationalError as exc:
            if _is_busy(exc):
                raise
            # A file left in WAL mode needs a writable directory for its -shm file; without a
            # write-ahead log beside it, everything is in the main file and reading it as an
            # immutable file is exact.
            wal = Path(str(self.path) + "-wal")
            if wal.exists() and wal.stat().st_size > 0:
                raise ValueError(f"results store {self.path} has an unfinished write-ahead log ({wal.name}) "
                                 "and cannot be read where it cannot be written; open it once from a "
                                 "writable place (any 'miso-cpp run' on it) to fold the log in") from None
            db = sqlite3.connect(uri + "&immutable=1", uri=True, isolation_level=None)
        self._db = db
        return db

    def _check_foreign(self) -> str:
        """``"empty"`` for a file without tables, ``"store"`` for a results store; a ValueError naming
        the file for anything else (another program's database), before anything is written to it.

        A results store is recognised by its meta table holding a schema version and by the columns
        of its runs table, so a database that merely has a table called ``runs`` is not one."""
        names = {r[0] for r in self._db.execute("SELECT name FROM sqlite_master WHERE type='table'")}
        if not names:
            return "empty"
        problem = None
        if not {"meta", "runs", "curves", "diagnostics"} <= names:
            problem = f"its tables are {', '.join(sorted(names))}"
        else:
            columns = {r[1] for r in self._db.execute("PRAGMA table_info(runs)")}
            meta_columns = {r[1] for r in self._db.execute("PRAGMA table_info(meta)")}
            if not set(RUN_COLUMNS) - set(_ADDED_COLUMNS) <= columns or not {"name", "value"} <= meta_columns:
                problem = "its tables runs and meta do not have the columns of a results store"
        if problem is not None:
            raise ValueError(f"{self.path} is an SQLite database but not a results store ({problem}); "
                             "it is left unchanged: use a new file or an existing results store")
        return "store"

    def _check_schema(self) -> None:
        if self._check_foreign() == "empty":
            raise ValueError(f"{self.path} is not a results store (it has no tables)")
        row = self._db.execute("SELECT value FROM meta WHERE name='schema_version'").fetchone()
        if row is None:
            raise ValueError(f"{self.path} is not a results store (no schema version)")
        if int(row[0]) == 1:
            self._upgrade_from_1()
        elif int(row[0]) != SCHEMA_VERSION:
            raise ValueError(f"{self.path} has schema version {row[0]}, this library writes {SCHEMA_VERSION}")

    def _upgrade_from_1(self) -> None:
        """Add the columns of version 2 (left NULL for the runs already stored); read-only, read them as NULL."""
        if self.readonly:
            self._missing = set(_ADDED_COLUMNS)
            return
        db = self._db
        db.execute("BEGIN IMMEDIATE")
        try:
            # Another process may have upgraded it meanwhile.
            columns = {r[1] for r in db.execute("PRAGMA table_info(runs)")}
            for name, kind in _ADDED_COLUMNS.items():
                if name not in columns:
                    db.execute(f"ALTER TABLE runs ADD COLUMN {name} {kind}")
            db.execute("UPDATE meta SET value = ? WHERE name = 'schema_version'", (str(SCHEMA_VERSION),))
            db.execute("COMMIT")
        except BaseException:
            db.execute("ROLLBACK")
            raise

    @contextlib.contextmanager
    def _errors(self) -> Iterator[None]:
        """SQLite errors as ValueErrors that name the file and say what is wrong with it."""
        try:
            yield
        except sqlite3.DatabaseError as exc:
            msg = str(exc)
            if "not a database" in msg or "malformed" in msg or "disk image" in msg:
                text = f"{self.path} is not a readable results store (not an SQLite database, or corrupted: {msg})"
            elif "readonly" in msg or "read-only" in msg:
                text = (f"results store {self.path} is read-only; 'run' and 'reproduce' write to it "
                        "('report', 'plot' and 'export' only read it)")
            elif "unable to open" in msg:
                text = (f"cannot open results store {self.path}: {msg} "
                        "(does its directory exist and can it be written?)")
            else:
                text = f"results store {self.path}: {msg}"
            raise ValueError(text) from None

    # -- lifecycle -------------------------------------------------------------------------
    def close(self) -> None:
        self._db.close()

    def __enter__(self) -> ResultStore:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    # -- writing ---------------------------------------------------------------------------
    def add(self, rec: dict[str, Any]) -> bool:
        """Store one finished run (a record from :func:`runner.run_task`) in one transaction.

        Returns False (and changes nothing) when a run with the same key is already stored.
        """
        if self.readonly:
            raise ValueError(f"results store {self.path} was opened read-only")
        with self._errors():
            return self._add(rec)

    def _add(self, rec: dict[str, Any]) -> bool:
        cur = self._db.cursor()
        cur.execute("BEGIN IMMEDIATE")
        try:
            cur.execute(
                "INSERT OR IGNORE INTO runs (key, algorithm, params, problem, suite, func, dim, pop_size, max_iter,"
                " max_evals, constraint_handling, run, base_seed, seed, fun, optimum, error, x, nfev, nit, status,"
                " message, feasible, violation, wall_time, cpu_time, version, init_nfev)"
                " VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)",
                (
                    rec["key"], rec["algorithm"], rec["params"], rec["problem"], rec["suite"], rec["func"],
                    int(rec["dim"]), int(rec["pop_size"]), int(rec["max_iter"]), int(rec["max_evals"]),
                    rec["constraint_handling"], int(rec["run"]), int(rec["base_seed"]),
                    str(rec["seed"]),  # a uint64 does not fit SQLite's signed INTEGER
                    _real(rec["fun"]), None if rec["optimum"] is None else float(rec["optimum"]),
                    None if rec["error"] is None else _real(rec["error"]),
                    json.dumps([float(v) for v in rec["x"]]), int(rec["nfev"]), int(rec["nit"]), int(rec["status"]),
                    rec["message"], int(bool(rec["feasible"])), float(rec["violation"]), float(rec["wall_time"]),
                    float(rec["cpu_time"]), rec["version"], int(rec.get("init_nfev", 0)),
                ),
            )
            if cur.rowcount == 0:
                cur.execute("ROLLBACK")
                return False
            run_id = cur.lastrowid
            cur.execute(
                "INSERT INTO curves VALUES (?,?,?)",
                (run_id, _blob(np.asarray(rec["curve_nfev"], dtype=np.int64)),
                 _blob(np.asarray(rec["curve_best"], dtype=float))),
            )
            for name, arr in (rec.get("diagnostics") or {}).items():
                cur.execute("INSERT INTO diagnostics VALUES (?,?,?)", (run_id, name, _blob(np.asarray(arr))))
            cur.execute("COMMIT")
        except BaseException:
            # A Ctrl-C may land anywhere here, even after the COMMIT: roll back only what is open,
            # and let the original exception through.
            if self._db.in_transaction:
                try:
                    cur.execute("ROLLBACK")
                except sqlite3.Error:
                    pass
            raise
        return True

    # -- reading ---------------------------------------------------------------------------
    def finished_keys(self) -> set[str]:
        with self._errors():
            return {r[0] for r in self._db.execute("SELECT key FROM runs")}

    def count(self) -> int:
        with self._errors():
            return int(self._db.execute("SELECT COUNT(*) FROM runs").fetchone()[0])

    def integrity(self) -> str:
        """``PRAGMA integrity_check`` ('ok' when the file is consistent)."""
        return "; ".join(r[0] for r in self._db.execute("PRAGMA integrity_check"))

    def runs(self, where: str | None = None, args: Iterable[Any] = ()) -> Any:
        """The runs as a pandas DataFrame (one row per run; ``x`` as a list)."""
        import pandas as pd

        sql = f"SELECT {', '.join(f'NULL AS {c}' if c in self._missing else c for c in RUN_COLUMNS)} FROM runs"
        if where:
            sql += f" WHERE {where}"
        sql += " ORDER BY problem, algorithm, run"
        with self._errors():
            df = pd.read_sql_query(sql, self._db, params=tuple(args))
        df["x"] = df["x"].map(json.loads)
        df["seed"] = df["seed"].map(int)
        df["feasible"] = df["feasible"].astype(bool)
        df["fun"] = df["fun"].astype(float)
        df["error"] = df["error"].astype(float)
        df["optimum"] = df["optimum"].astype(float)
        return df

    def curve(self, run_id: int) -> tuple[np.ndarray, np.ndarray]:
        """(nfev, best-so-far) per iteration of one run; entry 0 is after initialisation."""
        row = self._db.execute("SELECT nfev, best FROM curves WHERE run_id=?", (int(run_id),)).fetchone()
        if row is None:
            raise ValueError(f"no curve stored for run id {run_id}")
        return _unblob(row[0]), _unblob(row[1])

    def curves(self, run_ids: Iterable[int]) -> dict[int, tuple[np.ndarray, np.ndarray]]:
        ids = [int(i) for i in run_ids]
        out: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        for chunk in range(0, len(ids), 500):
            part = ids[chunk:chunk + 500]
            q = f"SELECT run_id, nfev, best FROM curves WHERE run_id IN ({','.join('?' * len(part))})"
            for rid, a, b in self._db.execute(q, part):
                out[int(rid)] = (_unblob(a), _unblob(b))
        return out

    def diagnostics(self, run_id: int) -> dict[str, np.ndarray]:
        q = "SELECT name, data FROM diagnostics WHERE run_id=?"
        return {name: _unblob(data) for name, data in self._db.execute(q, (int(run_id),))}

    def diagnostics_of(self, run_ids: Iterable[int], names: Iterable[str]) -> dict[int, dict[str, np.ndarray]]:
        """The diagnostics ``names`` of many runs, by run id (runs without any of them are left out):
        one query per 500 runs instead of one per run."""
        ids = [int(i) for i in run_ids]
        wanted = list(dict.fromkeys(names))
        out: dict[int, dict[str, np.ndarray]] = {}
        for chunk in range(0, len(ids), 500):
            part = ids[chunk:chunk + 500]
            q = (f"SELECT run_id, name, data FROM diagnostics WHERE run_id IN ({','.join('?' * len(part))}) "
                 f"AND name IN ({','.join('?' * len(wanted))})")
            for rid, name, data in self._db.execute(q, part + wanted):
                out.setdefault(int(rid), {})[name] = _unblob(data)
        return out

    # -- export ----------------------------------------------------------------------------
    def _export_frame(self) -> Any:
        df = self.runs()
        df["x"] = df["x"].map(json.dumps)
        df["seed"] = df["seed"].map(str)
        return df

    def export_csv(self, path: str | Path) -> Path:
        """All runs (without curves) as one CSV file."""
        path = _output_file(path)
        frame = self._export_frame()
        try:
            frame.to_csv(path, index=False)
        except OSError as exc:
            raise ValueError(f"cannot write {path}: {exc.strerror or exc}") from None
        return path

    def export_parquet(self, path: str | Path, curves: bool = True) -> Path:
        """All runs as Parquet (pyarrow); with ``curves`` the per-iteration best as a list column."""
        try:
            import pyarrow  # noqa: F401
        except ImportError:
            raise ValueError("Parquet export needs pyarrow (pip install pyarrow)") from None
        path = _output_file(path)
        df = self._export_frame()
        if curves:
            cs = self.curves(df["id"])
            df["curve_nfev"] = [cs[i][0].tolist() for i in df["id"]]
            df["curve_best"] = [cs[i][1].tolist() for i in df["id"]]
        try:
            df.to_parquet(path, index=False)
        except OSError as exc:
            raise ValueError(f"cannot write {path}: {exc.strerror or exc}") from None
        return path

    def export_ioh(self, root: str | Path) -> list[Path]:
        """IOHprofiler's format (IOHanalyzer, iohinspector) under ``root``; see :mod:`.export`."""
        from .export import write_ioh

        return write_ioh(self, root)

    def export_coco(self, root: str | Path) -> list[Path]:
        """COCO's format (cocopp) under ``root``; see :mod:`.export`."""
        from .export import write_coco

        return write_coco(self, root)


def _output_file(path: str | Path) -> Path:
    """``path`` with its directory created; a ValueError naming it when that cannot be done."""
    path = Path(path)
    if path.is_dir():
        raise ValueError(f"output file {path} is a directory")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ValueError(f"cannot create the directory of {path}: {exc.strerror or exc}") from None
    return path
