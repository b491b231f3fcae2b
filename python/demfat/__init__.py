"""demfat from Python: run cases, sweeps and K-calibrations, and calibrate
the L2R and Paris laws.

The Rust core runs every case; this layer hands it the case (a path or a
dict of the TOML tables), lets it write its usual files and reads them back
as pandas DataFrames::

    import demfat
    run = demfat.run("cases/uncracked_plate.toml")
    run.history            # history.csv
    run.events             # events.csv
    run.summary["stop"]    # summary.json

Bad input raises ``ValueError`` with the CLI's one-line message, Ctrl-C
raises ``KeyboardInterrupt`` after the run has written its outputs so far
and its checkpoint (continue with ``resume=True``).
"""

from __future__ import annotations

import json
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Optional, Sequence, Union

import pandas as pd

from . import _core
from . import calibrate, theory

__version__ = _core.__version__
__all__ = ["Run", "run", "sweep", "kcal", "check", "calibrate", "theory"]

Case = Union[str, os.PathLike, Mapping[str, Any]]


def _source(case: Case) -> tuple[str, str]:
    """The core's (kind, source) of a case: a path, or a dict as JSON."""
    if isinstance(case, Mapping):
        try:
            return "json", json.dumps(case, allow_nan=False)
        except (TypeError, ValueError) as e:
            raise ValueError(f"<dict>: not a case: {e}") from None
    if isinstance(case, (str, os.PathLike)):
        return "path", os.fspath(case)
    raise TypeError(f"case: expected a path or a dict of the TOML tables, got {type(case).__name__}")


def _read_csv(path: Path) -> pd.DataFrame:
    """A CSV the core wrote, or an empty frame when it is missing or empty."""
    if not path.exists() or path.stat().st_size == 0:
        return pd.DataFrame()
    return pd.read_csv(path)


@dataclass
class Run:
    """What a run wrote: its tables and its summary.

    ``out`` is the output folder, or None when the run went to a temporary
    folder (then its other files, figures and VTK included, are gone).
    ``history.attrs["units"]`` gives each history column's unit.
    """

    history: pd.DataFrame
    events: pd.DataFrame
    summary: dict
    out: Optional[Path] = None
    files: list = field(default_factory=list)

    @classmethod
    def read(cls, out: Path, keep: bool) -> "Run":
        summary_path = out / "summary.json"
        summary = json.loads(summary_path.read_text()) if summary_path.exists() else {}
        history = _read_csv(out / "history.csv")
        history.attrs["units"] = summary.get("history_columns", {})
        return cls(
            history=history,
            events=_read_csv(out / "events.csv"),
            summary=summary,
            out=out if keep else None,
            files=sorted(p.name for p in out.iterdir()) if keep else [],
        )

    def __repr__(self) -> str:
        stop = self.summary.get("stop_reason", "?")
        where = f", out={str(self.out)!r}" if self.out else ""
        return f"Run({len(self.history)} history rows, {len(self.events)} ruptures, stop={stop!r}{where})"


def run(
    case: Case,
    out: Union[str, os.PathLike, None] = None,
    *,
    progress: bool = False,
    threads: Optional[int] = None,
    resume: bool = False,
    allow_large: bool = False,
) -> Run:
    """Runs a case, as ``demfat run CASE --out OUT``.

    ``case`` is a case file's path or a dict of its tables (relative paths
    in a dict start from the current folder). ``out`` None runs into a
    temporary folder and keeps only the tables. ``progress`` shows the
    progress line on stderr. ``resume`` continues from ``out``'s checkpoint.
    """
    kind, source = _source(case)
    if out is None:
        if resume:
            raise ValueError("resume=True needs the out folder of the interrupted run")
        with tempfile.TemporaryDirectory(prefix="demfat-") as tmp:
            _core.run(kind, source, tmp, progress, threads, False, allow_large)
            return Run.read(Path(tmp), keep=False)
    out = Path(out)
    try:
        _core.run(kind, source, os.fspath(out), progress, threads, resume, allow_large)
    except KeyboardInterrupt as e:
        if hasattr(e, "add_note"):  # Python >= 3.11
            e.add_note(f"demfat: the outputs so far and the checkpoint are in {out}; resume=True continues")
        raise
    return Run.read(out, keep=True)


def _vary_args(vary: Mapping[str, Union[str, Sequence[Any]]]) -> list[str]:
    """``--vary`` arguments of ``{key: [values]}`` (or ``{key: "1..200"}``)."""
    if not isinstance(vary, Mapping) or not vary:
        raise ValueError("vary: expected a dict {key: [values]} with at least one key")
    args = []
    for key, values in vary.items():
        if isinstance(values, str):
            text = values
        else:
            try:
                text = ",".join(_literal(v) for v in values)
            except TypeError:
                raise ValueError(f"vary['{key}']: expected a list of values or a range 'A..B'") from None
        args.append(f"{key}={text}")
    return args


def _literal(v: Any) -> str:
    """A value as a TOML literal (floats round-trip)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    # numpy scalars
    if hasattr(v, "item"):
        return _literal(v.item())
    raise TypeError(v)


def sweep(
    case: Case,
    vary: Mapping[str, Union[str, Sequence[Any]]],
    *,
    out: Union[str, os.PathLike, None] = None,
    jobs: Optional[int] = None,
) -> pd.DataFrame:
    """Runs the product of the varied values, as ``demfat sweep``.

    Returns sweep.csv as a DataFrame (one column per varied key, then
    cycles, stop_reason, life, final_crack_length, solves), with a
    ``folder`` column giving each member's output folder when ``out`` is
    given. ``jobs`` members run at once (None: one per core).
    """
    kind, source = _source(case)
    args = _vary_args(vary)
    if out is None:
        with tempfile.TemporaryDirectory(prefix="demfat-sweep-") as tmp:
            _core.run_sweep(kind, source, args, tmp, jobs)
            return pd.read_csv(Path(tmp) / "sweep.csv")
    out = Path(out)
    folders = _core.run_sweep(kind, source, args, os.fspath(out), jobs)
    table = pd.read_csv(out / "sweep.csv")
    table["folder"] = [os.fspath(out / f) for f in folders]
    return table


def kcal(case: Case, out: Union[str, os.PathLike, None] = None) -> pd.DataFrame:
    """The static K-calibration of a cracked case, as ``demfat kcal``:
    kcal.csv as a DataFrame."""
    kind, source = _source(case)
    if out is None:
        with tempfile.TemporaryDirectory(prefix="demfat-kcal-") as tmp:
            _core.run_kcal(kind, source, tmp)
            return pd.read_csv(Path(tmp) / "kcal.csv")
    out = Path(out)
    _core.run_kcal(kind, source, os.fspath(out))
    return pd.read_csv(out / "kcal.csv")


def check(case: Case) -> str:
    """Validates a case without running it; returns its TOML text."""
    return _core.check(*_source(case))
