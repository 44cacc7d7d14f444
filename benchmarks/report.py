"""A suite's report: Markdown for people, CSV for machines, both written to ``--out``."""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

__all__ = ["Table", "Target", "Report"]


@dataclass
class Table:
    """One table: Markdown cells for the report and raw values for ``<name>.csv``.

    name:    file stem of the CSV (e.g. ``table5_1``).
    caption: the Markdown heading.
    columns: Markdown header cells; rows: Markdown cells, one list per row.
    records: CSV rows (dicts, all with the same keys), raw numbers in SI units.
    """

    name: str
    caption: str
    columns: list[str]
    rows: list[list[str]] = field(default_factory=list)
    records: list[dict[str, Any]] = field(default_factory=list)

    def markdown(self) -> str:
        def line(cells: list[str]) -> str:
            return "| " + " | ".join(str(c).replace("|", "/") for c in cells) + " |"

        out = [line(self.columns), "|" + "---|" * len(self.columns)]
        out += [line(r) for r in self.rows]
        return "\n".join(out)

    def write_csv(self, path: Path) -> None:
        keys: list[str] = []
        for r in self.records:
            keys += [k for k in r if k not in keys]
        with path.open("w", newline="", encoding="utf-8") as fh:
            w = csv.DictWriter(fh, fieldnames=keys)
            w.writeheader()
            w.writerows(self.records)


@dataclass
class Target:
    """A speed or memory target: what was measured against which bound."""

    name: str
    measured: str
    bound: str
    passed: bool | None  # None: not measurable here (reason in ``measured``)

    @property
    def status(self) -> str:
        return "SKIP" if self.passed is None else "PASS" if self.passed else "FAIL"

    def line(self) -> str:
        return f"{self.status}  {self.name}: {self.measured} (target {self.bound})"


@dataclass
class Report:
    """Everything one suite prints and writes."""

    suite: str
    command: str
    machine: dict[str, Any]
    blocks: list[Table | str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    targets: list[Target] = field(default_factory=list)
    files: list[str] = field(default_factory=list)  # extra files (plots) written
    quick: bool = False

    def add(self, block: Table | str) -> None:
        self.blocks.append(block)

    def note(self, text: str) -> None:
        if text and text not in self.notes:
            self.notes.append(text)

    def target(self, name: str, measured: str, bound: str, passed: bool | None) -> None:
        self.targets.append(Target(name, measured, bound, passed))

    def markdown(self) -> str:
        m = self.machine
        out = [
            f"# fcgrasp bench {self.suite}",
            "",
            f"Command: `{self.command}`",
            "",
            f"Machine: {m['cpu']}, {m['logical_cores']} logical cores ({m['usable_cores']} "
            f"usable), load average {m['load_average_1_5_15']} at start; Python "
            f"{m['python']}, numpy {m['numpy']}, BLAS {m['blas']}; threads {m['thread_env']}; "
            f"{m['platform']}; fcgrasp {m['fcgrasp']} {m['git']}; {m['date_utc']} UTC.",
            "",
            "Times are wall clock, measured from Fans (fan construction timed separately), "
            "warm-up runs excluded: median [min-max, r = timed repeats]; "
            "'(extrap.)' = timed on a fixed random sample of triples and scaled to all C(n,3).",
        ]
        if self.quick:
            out += [
                "",
                "**QUICK RUN** (`--quick`): a smoke test with fewer points, fewer repeats and "
                "brute force sampled beyond 0.5 s. Not for quoting.",
            ]
        if self.targets:
            out += ["", "## Targets", ""]
            out += [
                f"- **{t.status}** {t.name}: {t.measured} (target {t.bound})" for t in self.targets
            ]
        for b in self.blocks:
            out += ["", f"## {b.caption}", "", b.markdown()] if isinstance(b, Table) else ["", b]
        if self.notes:
            out += ["", "## Notes", ""] + [f"- {n}" for n in self.notes]
        if self.files:
            out += ["", "Files: " + ", ".join(self.files)]
        return "\n".join(out) + "\n"

    def write(self, out_dir: Path) -> list[Path]:
        """Write ``<suite>.md``, one CSV per table, ``<suite>_targets.csv`` and the machine."""
        out_dir.mkdir(parents=True, exist_ok=True)
        paths = []
        for b in self.blocks:
            if isinstance(b, Table) and b.records:
                p = out_dir / f"{b.name}.csv"
                b.write_csv(p)
                paths.append(p)
        if self.targets:
            t = Table(f"{self.suite}_targets", "targets", ["target", "measured", "bound", "status"])
            t.records = [
                {"target": x.name, "measured": x.measured, "bound": x.bound, "status": x.status}
                for x in self.targets
            ]
            t.write_csv(out_dir / f"{t.name}.csv")
            paths.append(out_dir / f"{t.name}.csv")
        mpath = out_dir / f"{self.suite}_machine.json"
        mpath.write_text(json.dumps(self.machine, indent=1) + "\n", encoding="utf-8")
        md = out_dir / f"{self.suite}.md"
        md.write_text(self.markdown(), encoding="utf-8")
        return [md, *paths, mpath]
