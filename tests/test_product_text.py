"""Product text (the package's docstrings, comments and report notes, the model files, docs/) cites
the paper, standards, books and the README, never the project's issue tracker or its developer
notes (those are not shipped)."""
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ISSUE = re.compile(r"\bissues?\b", re.IGNORECASE)
DEVELOPER_NOTES = re.compile(r"DESIGN\.md|EXUDYN_NOTES")


def _text_files(*folders):
    for folder in folders:
        for p in sorted((ROOT / folder).rglob("*")):
            if p.is_file() and p.suffix in {".py", ".toml", ".md", ".csv", ".txt"}:
                yield p


def _hits(pattern, files):
    return [f"{p.relative_to(ROOT)}:{i}: {line.strip()}" for p in files
            for i, line in enumerate(p.read_text(encoding="utf-8").splitlines(), 1) if pattern.search(line)]


def test_no_issue_numbers_in_product_text():
    assert _hits(ISSUE, _text_files("src", "models", "docs")) == []


def test_package_does_not_cite_developer_notes():
    assert _hits(DEVELOPER_NOTES, _text_files("src")) == []
