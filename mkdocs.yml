site_name: mecatrail
site_description: Kinematics and dynamics of Mecanum, omni and conventional wheeled robots coupled to trailers, derived from their geometry
repo_url: https://github.com/mecatrail/mecatrail
docs_dir: docs
site_dir: build/site
strict: true

theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
    - search.suggest

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.arithmatex:
      generic: true

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            heading_level: 3
            members_order: source
            show_signature_annotations: true
            separate_signature: true

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

nav:
  - Home: index.md
  - Tutorial: tutorial.md
  - User guide:
      - Train files: trainfile.md
      - Analysis: analysis.md
      - Simulation: simulation.md
      - Outlines, maps, swept path: world.md
      - Driving the train: motion.md
      - Planning on a map: planning.md
      - Dynamics: dynamics.md
      - Odometry: odometry.md
      - Tables: tables.md
      - Viewer: viewer.md
      - Validation (MuJoCo): validation.md
      - Export (C, URDF, MCAP): export.md
  - Background:
      - Derivation: derivation.md
      - Errata of the paper: errata.md
      - Design: design.md
      - Performance: performance.md
  - API reference: api.md
