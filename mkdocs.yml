site_name: hoist-xval
site_description: Parallel hoisting ropes of time-varying length, a moving-domain Galerkin model cross-validated against open multibody models
docs_dir: docs
site_dir: site
strict: true
# docs/examples and docs/figures are served as files; these are not pages
exclude_docs: |
  examples/adams/make_adams_res.py
not_in_nav: |
  /cli/hoist.md
theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true
extra_javascript:
  - javascripts/mathjax.js
  - https://cdn.jsdelivr.net/npm/mathjax@3/es5/tex-mml-chtml.js
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            # hoist.galerkin, hoist.lumped and hoist.validate live in top-level folders
            extensions: [scripts/griffe_package_dirs.py]
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_signature_annotations: true
            separate_signature: true
            members_order: source
validation:
  nav:
    omitted_files: warn
    not_found: warn
  links:
    not_found: warn
    anchors: warn
    unrecognized_links: warn
nav:
  - Getting started: index.md
  - How-to:
      - Validate your own shaft: howto/validate.md
      - Compare Adams or MATLAB results: howto/reference.md
      - Gate agreement in CI: ci.md
      - Sweeps, locally and on Dask: howto/sweeps.md
      - Studies of passages and control: howto/studies.md
      - Hoisting up: howto/hoisting-up.md
      - Uncertainty and sensitivities: howto/uncertainty.md
      - Segment length and time step: howto/discretisation.md
  - Reference:
      - Scenario file: scenario.md
      - Suite file: suite.md
      - Sweep spec: sweep.md
      - Reference mapping: mapping.md
      - Commands:
          - hoist run: cli/run.md
          - hoist freqs: cli/freqs.md
          - hoist scenario: cli/scenario.md
          - hoist validate: cli/validate.md
          - hoist import: cli/import.md
          - hoist suite: cli/suite.md
          - hoist sweep: cli/sweep.md
          - hoist uncertainty: cli/uncertainty.md
          - hoist study: cli/study.md
      - Outputs and exit codes: reference/outputs.md
      - Trust guarantees: reference/trust.md
      - Metrics and gates: reference/gates.md
      - Python API: api.md
  - Theory:
      - Moving-domain Galerkin model: theory/galerkin.md
      - Lumped chain: theory/lumped.md
      - Comparison, convergence, GCI: theory/comparison.md
  - Performance and accuracy: performance.md
  - Development: development.md
  - Changelog: changelog.md
