"""The README stays a five-minute read and keeps the two commands the docs and CI name;
its manual lives in the documentation site (mkdocs.yml), whose every nav entry exists."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_readme_is_short_and_has_the_two_commands():
    readme = (ROOT / "README.md").read_text()
    assert len(readme.splitlines()) <= 200
    assert "python -m pip install -e '.[exudyn]' && hoist validate paper-fig6" in readme
    assert "bash scripts/test.sh" in readme


def test_every_nav_page_exists_and_every_page_is_in_the_nav():
    """mkdocs build --strict checks this too; here it fails without mkdocs installed."""
    config = (ROOT / "mkdocs.yml").read_text()
    nav = set(re.findall(r":\s+(\S+\.md)\s*$", config.split("\nnav:", 1)[1], flags=re.M))
    docs = ROOT / "docs"
    pages = {p.relative_to(docs).as_posix() for p in docs.rglob("*.md")}
    assert nav <= pages, nav - pages
    assert pages - nav == {"cli/hoist.md"}  # the top-level help, linked from no menu


def _command_lines(text: str) -> list[str]:
    """The ``hoist ...`` lines of the fenced sh blocks of a page, continuations joined and
    comments dropped."""
    lines = []
    for block in re.findall(r"```sh\n(.*?)```", text, flags=re.S):
        for line in block.replace("\\\n", " ").splitlines():
            line = line.split(" #", 1)[0].strip()
            if line.startswith("hoist "):
                lines.append(line)
    return lines


DOCUMENTED = ["README.md", *(f"docs/{p}" for p in ("index.md", "ci.md")), "docs/howto"]


def _pages() -> list[Path]:
    found = []
    for name in DOCUMENTED:
        path = ROOT / name
        found += sorted(path.glob("*.md")) if path.is_dir() else [path]
    return found


def test_documented_commands_parse():
    """Every ``hoist`` line the README and the how-to pages show is accepted by the parser
    as written (an option renamed or dropped fails here, not on a reader's machine)."""
    import shlex

    import pytest

    from hoist.cli import build_parser

    parser = build_parser()
    seen = 0
    for page in _pages():
        for line in _command_lines(page.read_text()):
            argv = shlex.split(line)[1:]
            try:
                parser.parse_args(argv)
            except SystemExit:
                pytest.fail(f"{page.relative_to(ROOT)}: {line}")
            seen += 1
    assert seen >= 20, seen


def test_api_page_lists_the_names_of_import_hoist():
    """The API page's first section documents exactly ``hoist.__all__``, each from the
    module ``import hoist`` takes it from. Fails when a name is added to (or dropped from)
    the package's face without its page entry, or documented from another module."""
    import hoist
    from hoist import _EXPORTS

    text = (ROOT / "docs" / "api.md").read_text()
    section = text.split("## The names of `import hoist`", 1)[1].split("\n## ", 1)[0]
    documented = dict(
        reversed(entry.rsplit(".", 1)) for entry in re.findall(r"^::: (\S+)$", section, re.M)
    )
    assert set(documented) == set(hoist.__all__)
    assert all(documented[name] == _EXPORTS[name] for name in documented), documented
