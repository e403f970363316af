"""The results files of ``make paper`` and ``make robustness`` and the markdown made from them.
``make paper`` writes every row of its table (paper figure or claim -> our file -> our number ->
the paper's number -> agrees or not) and its sections (the survival map) into
``paper_results.json``, ``make robustness`` its sections (random terrain) into
``robustness_results.json``; ``--docs`` keeps a copy of each in ``docs/results/``, and
``walker_docs`` writes the generated sections of ``docs/paper.md`` and ``docs/results.md`` from
those copies, so no number in those pages is typed
(``test/test_docs.py`` holds the pages equal to the file, ``test/scripts/test_paper.py`` the file
equal to what the code computes). Nothing here imports the physics: rendering is cheap."""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from pathlib import Path

#: the results files' names (in out/paper/ and docs/results/): ``make paper``'s and
#: ``make robustness``'s
RESULTS_FILE = "paper_results.json"
ROBUSTNESS_FILE = "robustness_results.json"
TABLE_HEADER = (
    "| paper figure or claim | our file | our number | the paper's number | agrees? why |",
    "| --- | --- | --- | --- | --- |",
)


@dataclass(frozen=True)
class Row:
    item: str  # paper figure or claim
    file: str  # our file
    ours: str  # our number
    paper: str  # the paper's number
    verdict: str  # agrees or not, and why


def _cell(s: object) -> str:
    return str(s).replace("|", "/").replace("\n", " ")


def table_md(rows: list[Row]) -> str:
    """The comparison table as markdown."""
    body = [f"| {' | '.join(_cell(x) for x in (r.item, r.file, r.ours, r.paper, r.verdict))} |"
            for r in rows]  # fmt: skip
    return "\n".join([*TABLE_HEADER, *body])


def paper_md(rows: list[Row], sections: list[str], quick: bool) -> str:
    """``out/paper/paper.md``: the table and the sections after it."""
    md = [
        "# The paper's results, figure by figure",
        "",
        f"Written by `make paper`{' (quick grids)' if quick else ''}; every number below was "
        "measured by that run on this checkout. Figures (PNG and PDF) are in this folder. The "
        "paper itself is not available here: where a figure's exact definition is not known, "
        "the row says so and names our reading. Units: leg length l, time sqrt(l/g), impulses "
        "M sqrt(g l), hip torque m g l (eq. 4).",
        "",
        table_md(rows),
        "",
        *sections,
    ]
    return "\n".join(md) + "\n"


def robustness_md(sections: list[str], quick: bool) -> str:
    """``out/paper/robustness.md`` (``make robustness``): its sections."""
    md = [
        "# Robustness beyond the paper: random terrain",
        "",
        f"Written by `make robustness`{' (quick grids)' if quick else ''}; every number below was "
        "measured by that run on this checkout. Figures (PNG and PDF) are in robustness/.",
        "",
        *sections,
    ]
    return "\n".join(md) + "\n"


def write_results(
    path: Path, rows: list[Row], sections: list[str], quick: bool, skipped: list[str] | None = None
) -> Path:
    """The results file: every row and section of a run, and the figures it left out."""
    secs = list(sections)
    if skipped:
        secs.append(
            "Not in this results file (left out with `scripts/paper.py --skip`): "
            + ", ".join(f"`{s}`" for s in skipped)
            + ". Run `make paper` for them."
        )
    data = {"quick": quick, "skipped": list(skipped or []), "rows": [asdict(r) for r in rows],
            "sections": secs}  # fmt: skip
    path.write_text(json.dumps(data, indent=1, ensure_ascii=False) + "\n")
    return path


def read_results(path: Path) -> tuple[list[Row], list[str], bool]:
    """Rows, sections and the quick flag of a results file."""
    data = json.loads(path.read_text())
    return [Row(**r) for r in data["rows"]], list(data["sections"]), bool(data["quick"])
