# The docs site: zensical build --strict (Zensical reads this file; CI runs it through tests/test_docs.py,
# warnings are errors)
site_name: gid_pin
site_description: The asymptotic generalized inverse dynamics (GID) tracking controller on any URDF arm, on Pinocchio
docs_dir: docs
site_dir: site
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
nav:
  - Getting started: index.md
  - Config reference: config.md
  - Readings of the paper: readings.md
  - Design and sweeps: design.md
  - Real loops and robustness: robustness.md
  - Any arm: arms.md
  - Task space: task_space.md
  - On a Franka: franka.md
  - Safe in contact: safety.md
  - What the URDF does not say: identify.md
  - Speed: speed.md
  - Symbol table: symbols.md
  - API reference: api.md
  - Development: development.md
markdown_extensions:
  - tables
  - admonition
  - toc:
      permalink: true
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          options:
            docstring_style: google
            show_source: false
            show_root_heading: true
            heading_level: 3
            merge_init_into_class: true
            show_signature_annotations: false
validation:
  links:
    not_found: warn
    anchors: info
    unrecognized_links: warn
