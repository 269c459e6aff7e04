"""The sweep: run a grid's missing cases, keep the finished ones, write the results table."""
from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from metro_exudyn.studies.executor import check_executor, execute
from metro_exudyn.studies.sweep.case import run_case, validate_grid
from metro_exudyn.studies.sweep.grid import Grid, column_name
from metro_exudyn.studies.sweep.store import CaseStore, atomic_write_text

# --- the sweep -----------------------------------------------------------------------------------

@dataclass
class SweepResult:
    grid: Grid
    rows: list[dict]                   # in grid order, finished cases only
    computed: list[str]                # case ids run now
    resumed: list[str]                 # case ids found in the store
    failed: dict[str, str]             # case id -> error
    wall_time_s: float
    executor: str
    workers: int | None


def run_sweep(grid: Grid, out: Path, executor: str = "local", workers: int | None = None,
              scheduler: str | None = None, force: bool = False,
              on_case: Callable[[dict], None] | None = None, progress: bool = False) -> SweepResult:
    """Run the pending cases of ``grid`` and store each in ``out``; read back all finished ones.

    ``on_case(row)`` is called after each case is stored (a KeyboardInterrupt raised there, as by
    Ctrl-C, stops the sweep with every finished case kept)."""
    check_executor(executor, workers, scheduler)
    validate_grid(grid)
    store = CaseStore(out)
    store.open(grid, force)
    cases = grid.cases()
    resumed = [c.case_id for c in cases if c.case_id in store.done()]
    bar = None
    if progress:
        import sys

        from tqdm import tqdm
        tqdm.monitor_interval = 0      # no monitor thread in a process that forks
        bar = tqdm(total=len(cases), initial=len(resumed), file=sys.stderr, desc="sweep", unit="case")
    t0 = time.perf_counter()

    def after(row: dict | None) -> None:
        if row is not None and on_case is not None:
            on_case(row)
        if bar is not None:
            bar.update(1)

    try:
        computed, _, failed = run_pending(run_case, cases, store, executor, workers, scheduler, after)
    finally:
        if bar is not None:
            bar.close()
    wall = time.perf_counter() - t0
    have = store.done()
    rows = [store.read(c.case_id) for c in cases if c.case_id in have]
    add_baseline_ratios(rows, grid)
    return SweepResult(grid, rows, computed, resumed, failed, wall, executor, workers)


def run_pending(fn: Callable, cases: list, store: CaseStore, executor: str = "local", workers: int | None = None,
                scheduler: str | None = None, after: Callable[[dict | None], None] | None = None
                ) -> tuple[list[str], list[str], dict[str, str]]:
    """Run ``fn`` over the cases not yet in ``store`` and store each finished row as it arrives.

    ``after(row)`` is called once per finished case (``None`` for a failed one).  Returns
    (computed ids, resumed ids, failed id -> error)."""
    done = store.done()
    pending = [c for c in cases if c.case_id not in done]
    resumed = [c.case_id for c in cases if c.case_id in done]
    computed, failed = [], {}
    for case, row, err in execute(fn, pending, executor, workers, scheduler):
        if err is not None:
            failed[case.case_id] = f"{type(err).__name__}: {err}"
        else:
            store.write(row)
            computed.append(case.case_id)
        if after is not None:
            after(None if err is not None else row)
    return computed, resumed, failed


def add_baseline_ratios(rows: list[dict], grid: Grid) -> None:
    """With a spring.variant axis holding 'baseline': each row's inner damage and rms over the
    baseline row with the same other parameters (the guideline study's factor)."""
    names = [a.name for a in grid.axes]
    if "spring.variant" not in names or "baseline" not in dict((a.name, a.values) for a in grid.axes)["spring.variant"]:
        return
    others = [column_name(n) for n in names if n != "spring.variant"]
    base = {tuple(r.get(k) for k in others): r for r in rows if r.get("spring_variant") == "baseline"}
    for r in rows:
        b = base.get(tuple(r.get(k) for k in others))
        for col, key in (("inner_rms_dynamic_MPa", "inner_rms_ratio_to_baseline"),
                         ("inner_damage_per_km_dirlik", "inner_damage_ratio_to_baseline")):
            if b is not None and isinstance(r.get(col), (int, float)) and isinstance(b.get(col), (int, float)) \
                    and b[col] != 0:
                r[key] = r[col] / b[col]


# --- results table ---------------------------------------------------------------------------------

def table_columns(rows: list[dict]) -> list[str]:
    cols: list[str] = []
    for r in rows:
        for k in r:
            if k not in cols:
                cols.append(k)
    return cols


def write_results(out: Path, result: SweepResult) -> dict:
    """results.csv (units in the column names) and results.json; returns the file names."""
    import csv
    import io

    from metro_exudyn.model.record import dumps
    cols = table_columns(result.rows)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(cols)
    for r in result.rows:
        w.writerow(["" if r.get(c) is None else (repr(r[c]) if isinstance(r[c], float) else r[c]) for c in cols])
    atomic_write_text(Path(out) / "results.csv", buf.getvalue())
    doc = {"grid": result.grid.spec(), "n_cases": len(result.grid.cases()), "rows": result.rows,
           "failed": result.failed}
    atomic_write_text(Path(out) / "results.json", dumps(doc) + "\n")
    return {"results_csv": "results.csv", "results_json": "results.json"}
