site_name: tirefriction
site_description: Dynamic tire/road friction models as FMI 2.0 Co-Simulation FMUs
docs_dir: docs
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.betterem:
      smart_enable: all
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: [!relative $config_dir]
      check_paths: true
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: google
            show_source: false
            show_root_heading: true
            heading_level: 2
            members_order: source
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Models:
      - The models and their equations: models.md
      - "Numerics: exact held-input steps": numerics.md
      - Tire data and fitting: tire-data.md
  - FMUs:
      - The FMU interface: fmu-interface.md
      - Native FMUs and performance: native.md
      - Using the FMUs in other tools: other-tools.md
      - Validating FMUs: validation.md
  - Systems:
      - Co-simulation and masters: cosimulation.md
      - The vehicle: vehicle.md
      - Sweeps: sweeps.md
  - Development:
      - How it is tested: testing.md
      - Architecture and adding a model: architecture.md
  - Python:
      - Python API: python-api.md
      - API reference: reference.md
  - Changelog: changelog.md
