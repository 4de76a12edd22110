"""``momallm-report RUN_DIR...``: aggregate runs and sweeps into Table I.

A RUN_DIR is either a run dir (it holds ``episodes.jsonl``) or a multirun dir (Hydra's
sweep dir, whose job subdirs ``0/``, ``1/``, ... each hold ``episodes.jsonl`` and
``.hydra/overrides.yaml``). Jobs from all RUN_DIRs are grouped into *variants*: two jobs
belong to the same variant when they agree on every override that is not the same for
all jobs (``--ignore KEY`` drops a key from that comparison, e.g. ``--ignore seed`` pools
seeds). Jobs of one variant are pooled episode by episode. A job without
``.hydra/overrides.yaml`` is told apart by its directory.

Writes ``results.md``, ``results.csv`` and ``efficiency_curve.png`` into ``--out``.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

from momallm_pipeline import metrics

EPISODES_FILE = "episodes.jsonl"
OVERRIDES_FILE = Path(".hydra") / "overrides.yaml"
#: Pseudo-override naming a job that has no ``.hydra/overrides.yaml``.
RUN_DIR_KEY = "run_dir"

#: Table I's columns as written to ``results.md`` (``results.csv`` calls the first ``variant``).
TABLE_COLUMNS: tuple[str, ...] = ("Model/variant", "SR", "SPL", "AUC-E", "Interactions", "Distance",
                                  "Infeasible", "N")
#: Summary key and printed decimals behind each numeric column.
_METRIC_COLUMNS: tuple[tuple[str, str, int], ...] = (
    ("SR", "success_rate", 1),
    ("SPL", "spl", 1),
    ("AUC-E", "auc_e", 1),
    ("Interactions", "object_interactions", 1),
    ("Distance", "distance_traveled", 1),
    ("Infeasible", "infeasible_actions", 2),
)


class ReportError(Exception):
    """A one-line, user-facing reason why no report could be made."""


@dataclass
class Job:
    """One Hydra job (or plain run dir): its overrides and its finished episodes."""

    path: Path
    overrides: dict[str, str]
    records: list[dict[str, Any]]


@dataclass
class Variant:
    """Jobs that agree on every differing override, pooled."""

    label: str
    overrides: dict[str, str]
    jobs: list[Job] = field(default_factory=list)
    summary: dict[str, Any] = field(default_factory=dict)

    @property
    def records(self) -> list[dict[str, Any]]:
        return [r for job in self.jobs for r in job.records]


@dataclass
class Report:
    variants: list[Variant]
    differing: list[str]
    budget: float
    sources: list[Path]
    warnings: list[str]
    files: dict[str, Path] = field(default_factory=dict)


# -- reading ---------------------------------------------------------------------------

def read_episodes(path: Path, warnings: list[str]) -> list[dict[str, Any]]:
    """Parse ``episodes.jsonl``. A last line that is not valid JSON is what a killed run
    leaves behind: it is skipped with a warning. Any other bad line is a ``ReportError``
    naming the file and line."""
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise ReportError(f"{path}: cannot read: {exc}") from None
    numbered = [(n, line) for n, line in enumerate(lines, 1) if line.strip()]
    records = []
    for k, (lineno, line) in enumerate(numbered):
        try:
            record = json.loads(line)
        except json.JSONDecodeError as exc:
            if k == len(numbered) - 1:
                warnings.append(f"{path}:{lineno}: truncated last line skipped (an interrupted run?)")
                break
            raise ReportError(f"{path}:{lineno}: not valid JSON ({exc.msg} at column {exc.colno})") from None
        try:
            metrics.check_record(record)
        except ValueError as exc:
            raise ReportError(f"{path}:{lineno}: malformed episode record: {exc}") from None
        records.append(record)
    return records


def _override_key(text: str) -> tuple[str, str]:
    """``"+a.b=1"`` -> ``("a.b", "1")``; a deletion ``"~a.b"`` -> ``("a.b", "~")``."""
    key, sep, value = text.strip().partition("=")
    key = key.strip()
    if not sep:
        return key.lstrip("~"), "~"
    return key.lstrip("+"), value.strip()


def read_overrides(job_dir: Path) -> dict[str, str] | None:
    """The job's task overrides as ``{key: value}``, or None if it has no overrides file."""
    path = job_dir / OVERRIDES_FILE
    if not path.is_file():
        return None
    import yaml  # PyYAML comes with Hydra; imported here to keep start-up light

    try:
        items = yaml.safe_load(path.read_text(encoding="utf-8")) or []
    except yaml.YAMLError as exc:
        raise ReportError(f"{path}: not valid YAML: {str(exc).splitlines()[0]}") from None
    if not isinstance(items, list) or not all(isinstance(i, str) for i in items):
        raise ReportError(f"{path}: expected a YAML list of override strings like 'planner=greedy'")
    return dict(_override_key(i) for i in items)


def _job_sort_key(path: Path) -> tuple[int, int, str]:
    return (0, int(path.name), "") if path.name.isdigit() else (1, 0, path.name)


def find_job_dirs(run_dir: Path, warnings: list[str]) -> list[Path]:
    """``[run_dir]`` for a run dir, its job subdirs (numerically ordered) for a sweep dir."""
    if not run_dir.is_dir():
        raise ReportError(f"{run_dir}: not a directory")
    if (run_dir / EPISODES_FILE).is_file():
        return [run_dir]
    jobs = []
    for sub in sorted((p for p in run_dir.iterdir() if p.is_dir()), key=_job_sort_key):
        if (sub / EPISODES_FILE).is_file():
            jobs.append(sub)
        elif (sub / OVERRIDES_FILE).is_file():
            warnings.append(f"{sub}: job has no {EPISODES_FILE} (failed before its first episode?); skipped")
    if not jobs:
        raise ReportError(f"{run_dir}: no {EPISODES_FILE} in it or in its job subdirs (0/, 1/, ...)")
    return jobs


def load_jobs(run_dirs: Sequence[str | Path], warnings: list[str]) -> list[Job]:
    jobs: list[Job] = []
    for run_dir in map(Path, run_dirs):
        found = []
        for job_dir in find_job_dirs(run_dir, warnings):
            records = read_episodes(job_dir / EPISODES_FILE, warnings)
            if not records:
                warnings.append(f"{job_dir / EPISODES_FILE}: no finished episodes; skipped")
                continue
            overrides = read_overrides(job_dir)
            if overrides is None:
                overrides = {RUN_DIR_KEY: str(job_dir)}
            found.append(Job(job_dir, overrides, records))
        if not found:
            raise ReportError(f"{run_dir}: no finished episodes in any {EPISODES_FILE}")
        jobs.extend(found)
    return jobs


# -- grouping --------------------------------------------------------------------------

def differing_keys(jobs: Sequence[Job], ignore: Sequence[str] = ()) -> list[str]:
    """Override keys whose value (or absence) is not the same for every job, in the order
    they first appear; ``ignore`` keys are left out."""
    order: dict[str, None] = {}
    for job in jobs:
        order.update(dict.fromkeys(job.overrides))
    return [k for k in order
            if k not in ignore and len({job.overrides.get(k) for job in jobs}) > 1]


def group_variants(jobs: Sequence[Job], ignore: Sequence[str] = (),
                   fallback_label: str = "all") -> tuple[list[Variant], list[str]]:
    """Pool jobs that agree on every differing override; variants keep first-seen order."""
    keys = differing_keys(jobs, ignore)
    variants: dict[tuple[Any, ...], Variant] = {}
    for job in jobs:
        ident = tuple(job.overrides.get(k) for k in keys)
        if ident not in variants:
            chosen = {k: job.overrides[k] for k in keys if k in job.overrides}
            label = ", ".join(f"{k}={job.overrides.get(k, '(default)')}" for k in keys)
            if not keys:  # one variant: name it by what all jobs share
                shared = {k: v for k, v in job.overrides.items() if k not in ignore and k != RUN_DIR_KEY}
                label = ", ".join(f"{k}={v}" for k, v in shared.items()) or fallback_label
            variants[ident] = Variant(label=label, overrides=chosen)
        variants[ident].jobs.append(job)
    return list(variants.values()), keys


# -- writing ---------------------------------------------------------------------------

def _fmt(value: float, decimals: int) -> str:
    return "-" if value is None or not math.isfinite(value) else f"{value:.{decimals}f}"


def _jobs_text(variant: Variant) -> str:
    return "; ".join(str(job.path) for job in variant.jobs)


def write_markdown(report: Report, path: Path) -> None:
    def cell(text: str) -> str:
        return text.replace("|", "\\|")

    budget = int(report.budget) if float(report.budget).is_integer() else report.budget
    lines = [
        "# Results",
        "",
        f"AUC-E budget: {budget} low-level steps. SR, SPL and AUC-E in percent; Interactions, "
        "Distance (m) and Infeasible are means per episode over all episodes, failures included.",
        "",
        "Variants differ by: " + (", ".join(f"`{k}`" for k in report.differing) or "nothing (one variant)"),
        "",
        "| " + " | ".join(TABLE_COLUMNS) + " |",
        "|---|" + "---:|" * (len(TABLE_COLUMNS) - 1),
    ]
    for v in report.variants:
        values = [_fmt(v.summary[key], d) for _, key, d in _METRIC_COLUMNS]
        lines.append("| " + " | ".join([cell(v.label), *values, str(v.summary["episodes"])]) + " |")
    lines += ["", "## Jobs", ""]
    lines += [f"- {cell(v.label)}: {len(v.jobs)} job(s), {v.summary['episodes']} episodes: "
              f"{_jobs_text(v)}" for v in report.variants]
    if report.warnings:
        lines += ["", "## Warnings", ""] + [f"- {w}" for w in report.warnings]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


def write_csv(report: Report, path: Path) -> None:
    """One row per variant: Table I's columns at full precision, then one column per
    differing override and the job dirs."""
    header = ["variant", *TABLE_COLUMNS[1:], *report.differing, "jobs"]
    with open(path, "w", encoding="utf-8", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(header)
        for v in report.variants:
            writer.writerow([v.label, *(round(v.summary[key], 6) for _, key, _ in _METRIC_COLUMNS),
                             v.summary["episodes"], *(v.overrides.get(k, "") for k in report.differing),
                             _jobs_text(v)])


def plot_efficiency_curves(variants: Sequence[Variant], path: Path, budget: float) -> None:
    """One exact step curve per variant (share of all episodes succeeded within each budget)."""
    # The object-oriented Agg canvas sets no global backend or pyplot state.
    from matplotlib import colormaps
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    many = len(variants) > 4  # the legend then goes beside the axes, not over the curves
    fig = Figure(figsize=(10.0 if many else 7.0, 4.5), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    colors = colormaps["tab20" if len(variants) > 10 else "tab10"].colors
    for n, v in enumerate(variants):
        x, y = metrics.efficiency_breakpoints(v.records, budget)
        ax.plot(x, y, drawstyle="steps-post", linewidth=1.8, color=colors[n % len(colors)],
                label=f"{v.label}  (AUC-E {v.summary['auc_e']:.1f}, N={v.summary['episodes']})")
    ax.set_xlim(0, budget)
    ax.set_ylim(0, 101.5)  # a curve at 100 % stays visible above the frame
    ax.set_yticks(range(0, 101, 20))
    ax.set_xlabel("Budget (low-level steps)")
    ax.set_ylabel("Episodes succeeded within budget (%)")
    ax.set_title("Efficiency curve")
    ax.grid(True, alpha=0.3)
    if many:
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small", frameon=False)
    else:
        ax.legend(loc="lower right", fontsize="small")
    fig.savefig(path, dpi=150)


def plot_records(records: Sequence[dict[str, Any]], path: str | Path,
                 budget: float = metrics.DEFAULT_BUDGET, label: str = "this run") -> None:
    """The efficiency curve of one run's records (for the runner's own efficiency_curve.png)."""
    variant = Variant(label, {}, [Job(Path(path).parent, {}, list(records))],
                      metrics.summarize(records, budget))
    plot_efficiency_curves([variant], Path(path), float(budget))


def build_report(run_dirs: Sequence[str | Path], out: str | Path | None = None,
                 budget: float = metrics.DEFAULT_BUDGET, ignore: Sequence[str] = ()) -> Report:
    """Read ``run_dirs``, group variants, and write results.md / .csv / efficiency_curve.png."""
    if not run_dirs:
        raise ReportError("give at least one RUN_DIR")
    try:
        metrics.check_budget(budget)
    except ValueError as exc:
        raise ReportError(str(exc)) from None
    warnings: list[str] = []
    jobs = load_jobs(run_dirs, warnings)
    for key in ignore:
        if not any(key in job.overrides for job in jobs):
            warnings.append(f"--ignore {key}: no job has this override")
    variants, keys = group_variants(jobs, ignore, fallback_label=Path(run_dirs[0]).resolve().name)
    for v in variants:
        v.summary = metrics.summarize(v.records, budget)
    out_dir = Path(out if out is not None else run_dirs[0])
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ReportError(f"{out_dir}: cannot create output dir: {exc}") from None
    report = Report(variants, keys, float(budget), [Path(d) for d in run_dirs], warnings)
    report.files = {"md": out_dir / "results.md", "csv": out_dir / "results.csv",
                    "png": out_dir / "efficiency_curve.png"}
    write_markdown(report, report.files["md"])
    write_csv(report, report.files["csv"])
    plot_efficiency_curves(variants, report.files["png"], float(budget))
    return report


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="momallm-report",
        description="Aggregate run / multirun dirs into results.md, results.csv and efficiency_curve.png.")
    parser.add_argument("run_dirs", nargs="+", metavar="RUN_DIR",
                        help="a run dir (with episodes.jsonl) or a Hydra multirun dir (job subdirs 0/, 1/, ...)")
    parser.add_argument("--out", metavar="DIR", help="where to write the results (default: the first RUN_DIR)")
    parser.add_argument("--budget", type=float, default=metrics.DEFAULT_BUDGET,
                        help="efficiency-curve / AUC-E budget in low-level steps (default: %(default)s)")
    parser.add_argument("--ignore", action="append", default=[], metavar="KEY",
                        help="override key not to tell variants apart by, e.g. seed (repeatable)")
    args = parser.parse_args(argv)
    try:
        report = build_report(args.run_dirs, args.out, args.budget, args.ignore)
    except ReportError as exc:
        print(f"momallm-report: error: {exc}", file=sys.stderr)
        return 2
    for w in report.warnings:
        print(f"momallm-report: warning: {w}", file=sys.stderr)
    for v in report.variants:
        s = v.summary
        print(f"{v.label}: SR {s['success_rate']:.1f}  SPL {s['spl']:.1f}  AUC-E {s['auc_e']:.1f}  "
              f"N {s['episodes']}")
    print(f"wrote {report.files['md']}, {report.files['csv']}, {report.files['png']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
