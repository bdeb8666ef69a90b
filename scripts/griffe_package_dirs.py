"""A griffe extension for the documentation site (mkdocs.yml names it): the subpackages
that ``[tool.setuptools.package-dir]`` of pyproject.toml maps under ``hoist`` from
top-level folders (``validate/`` is ``hoist.validate``) are loaded there.

mkdocstrings reads the sources, not the installed package, and finds only ``hoist/``;
without this a page could not document ``hoist.validate.validation.Validation``.
"""

import tomllib
from pathlib import Path

import griffe

ROOT = Path(__file__).resolve().parents[1]


class PackageDirs(griffe.Extension):
    """Loads each mapped folder and sets it as a member of its parent package."""

    def on_package(self, *, pkg: griffe.Module, loader: griffe.GriffeLoader, **kwargs) -> None:
        with (ROOT / "pyproject.toml").open("rb") as f:
            package_dir = tomllib.load(f)["tool"]["setuptools"]["package-dir"]
        for name, folder in package_dir.items():
            parent, _, child = name.rpartition(".")
            if parent != pkg.path:
                continue
            # loaded from its folder it is a top-level package named after the folder;
            # under its parent its objects get their import paths
            module = loader.load(ROOT / folder)
            loader.modules_collection.del_member(module.name)
            pkg.set_member(child, module)
