"""`metro-exudyn paper`: the paper's whole study in both domains, every figure's analogue, and
report.md with our numbers beside the paper's (src/metro_exudyn/paper.py)."""
from __future__ import annotations

import sys

from metro_exudyn.api.paper_study import PaperStudySettings, count_rows, run_paper_study
from metro_exudyn.model.config import ModelError
from metro_exudyn.output.files import check_out_dir
from metro_exudyn.output.paper_files import write_outputs


def add_arguments(parser):
    parser.add_argument("--quick", action="store_true", help="short rides: a coarse version in under 2 minutes")
    parser.add_argument("--workers", type=int, default=2, help="processes for the time-domain rides (default 2)")


def _text(rows) -> str:
    lines = [f"{'quantity':70s} {'kind':9s} {'paper':>9s} {'time':>10s} {'frequency':>10s} {'unit':6s} "
             f"{'error t / f':>17s} within"]
    for r in rows:
        def f(v):
            return "–" if v is None else (v if isinstance(v, str) else f"{v:.3g}")
        ok = {True: "yes", False: "NO", None: "–"}[r["within_tolerance"]]
        err = " / ".join("–" if e is None else f"{e:+.3g}" for e in r["error"].values())
        lines.append(f"{r['quantity'][:70]:70s} {r['kind']:9s} {f(r['paper']):>9s} {f(r['ours_time_domain']):>10s} "
                     f"{f(r['ours_frequency_domain']):>10s} {r['unit']:6s} {err:>17s} {ok}")
    lines += [f"{kind}: {c['within_tolerance']} of {c['rows']} rows within tolerance"
              for kind, c in count_rows(rows).items()]
    return "\n".join(lines)


def run(args):
    out = check_out_dir(args.out, args.force)
    if not 1 <= args.workers <= 64:
        raise ModelError(f"--workers: {args.workers} not allowed (allowed: 1..64)")
    settings = PaperStudySettings(quick=args.quick, workers=args.workers)
    progress = None if args.json else (lambda msg: print(f"paper: {msg}", file=sys.stderr))
    st = run_paper_study(settings, progress)
    summary = {"rows": st.rows, "counts": count_rows(st.rows), "timings_s": st.timings, "quick": settings.quick}
    if out is not None:
        files = write_outputs(out, args.force, st, summary)
        summary["files"] = {"report": f"{out}/report.md", **files}
    return summary, _text(st.rows)
