"""The documentation: the generated sections of docs/ equal to the code, every page reachable from
the README, the README short."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from walker_ros.cli import docs
from walker_ros.ros import node_params

ROOT = Path(__file__).resolve().parent.parent
README_MAX_LINES = 200


@pytest.fixture(scope="module")
def generated() -> dict[str, tuple[str, str]]:
    return docs.generate(ROOT)


def test_generated_sections_equal_the_code(generated):
    stale = [page for page, (now, new) in generated.items() if now != new]
    assert not stale, f"{', '.join(stale)} differ from the code: run `make docs` and commit"


def test_a_changed_parameter_makes_the_page_differ(monkeypatch):
    """The check can fail: a parameter's default changed in the code shows up as a stale page."""
    spec = next(s for s in node_params.DCLF_CONTROLLER if s.name == "flat_slope_threshold_rad")
    changed = tuple(
        s if s is not spec else type(s)(s.name, 0.25, s.description, s.range)
        for s in node_params.DCLF_CONTROLLER
    )
    from walker_ros.ros.nodes import dclf_controller_node

    monkeypatch.setattr(dclf_controller_node.DclfControllerNode, "PARAMS", changed)
    page = (ROOT / "docs/nodes.md").read_text()
    new = docs.render(page, docs.sections(ROOT)["docs/nodes.md"], "docs/nodes.md")
    assert new != page
    assert "| `flat_slope_threshold_rad` | double |  | `0.25` |" in new


def test_every_console_script_is_in_the_cli_reference():
    text = (ROOT / "docs/cli.md").read_text()
    for exe in docs.console_scripts(ROOT):
        assert f"### `{exe}`" in text, exe
    assert "walker_docs" in docs.console_scripts(ROOT)


def test_a_page_without_its_markers_is_refused():
    with pytest.raises(ValueError, match="no section"):
        docs.render("no markers here", {"params": lambda: "x"}, "docs/x.md")


def test_every_topic_has_a_publisher_in_the_table():
    from walker_ros.ros import qos

    table = docs.topics_md()
    for topic in qos.WALKER_TOPICS:
        assert f"| `{topic}` |" in table


def test_every_docs_page_is_linked_from_the_readme():
    readme = (ROOT / "README.md").read_text()
    linked = set(re.findall(r"\]\((docs/[^)#\s]+\.md)(?:#[^)]*)?\)", readme))
    pages = {f"docs/{p.name}" for p in (ROOT / "docs").glob("*.md")}
    assert pages, "no pages in docs/"
    assert not pages - linked, f"not linked from README.md: {sorted(pages - linked)}"
    assert not linked - pages, f"README.md links pages that do not exist: {sorted(linked - pages)}"


def test_links_between_pages_name_existing_files():
    for page in [ROOT / "README.md", *(ROOT / "docs").glob("*.md")]:
        for target in re.findall(r"\]\(([^)#\s:]+)(?:#[^)]*)?\)", page.read_text()):
            assert (page.parent / target).exists(), f"{page.name} links {target}, which is missing"


def test_the_readme_is_short():
    lines = (ROOT / "README.md").read_text().count("\n")
    assert lines < README_MAX_LINES, f"README.md has {lines} lines (at most {README_MAX_LINES - 1})"


def test_walker_docs_check_says_run_make_docs(tmp_path, capsys):
    for name in ("setup.py",):
        (tmp_path / name).write_text((ROOT / name).read_text())
    (tmp_path / "docs").mkdir()
    (tmp_path / "msg_defs").symlink_to(ROOT / "msg_defs")
    for page in docs.sections(ROOT):
        text = (ROOT / page).read_text()
        stale = text.replace(docs.END, "stale line\n" + docs.END, 1)
        (tmp_path / page).write_text(stale)
    assert docs.main(["--root", str(tmp_path), "--check"]) == 1
    assert "run `make docs`" in capsys.readouterr().err
    assert docs.main(["--root", str(tmp_path)]) == 0
    assert docs.main(["--root", str(tmp_path), "--check"]) == 0
