"""Write the reference pages: the input files (docs/scenario.md, docs/suite.md,
docs/sweep.md, docs/mapping.md) from the declarations, and the command pages (docs/cli/)
from the argparse parsers.

Run from the repository root after changing a declaration in hoist/core/scenario/,
validate/suite.py, hoist/studies/sweep/file.py or hoist/reference/mapping.py, or an option of
a command:

    python scripts/reference_pages.py

tests/core/test_core_schema.py and tests/hoist/test_cli_reference.py fail while a
committed page is out of date.
"""

from pathlib import Path

from hoist.cli import build_parser
from hoist.cli.reference import INPUT_FILES, cli_pages, reference_markdown

ROOT = Path(__file__).resolve().parents[1]

if __name__ == "__main__":
    for name, entry in INPUT_FILES.items():
        page = ROOT / entry.page
        page.parent.mkdir(exist_ok=True)
        page.write_text(reference_markdown(name), encoding="utf-8")
        print(f"wrote {page}")
    cli = ROOT / "docs" / "cli"
    cli.mkdir(exist_ok=True)
    for name, text in cli_pages(build_parser()).items():
        (cli / name).write_text(text, encoding="utf-8")
        print(f"wrote {cli / name}")
