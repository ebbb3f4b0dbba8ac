# The documentation site: `mkdocs build --strict` (tests/project/test_docs.py runs it).
# Install with `pip install -e '.[docs]'`; the built-in theme needs no network fonts.
site_name: eantlang
site_description: Neuroevolution by EANT - a linear-genome language, its interpreter, operators and evolution engine
docs_dir: docs
site_dir: site
theme:
  name: readthedocs
  navigation_depth: 3
strict: true
use_directory_urls: false
exclude_docs: |
  figures/make.py
  mkdocs_hooks.py
hooks:
  - docs/mkdocs_hooks.py
validation:
  links:
    absolute_links: warn
    unrecognized_links: warn
    anchors: warn
nav:
  - Home: index.md
  - Tutorial: tutorial.md
  - Genome language: language.md
  - Command line: cli.md
  - Evaluation: evaluation.md
  - Drawing: drawing.md
  - Operators: operators.md
  - Crawling robot: crawler.md
  - Evolution: evolution.md
  - Testing: testing.md
  - Performance: performance.md
  - Results: results.md
  - API reference: api.md
markdown_extensions:
  - toc:
      permalink: true
  - tables
  - fenced_code
  - admonition
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: sphinx
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            show_if_no_docstring: false
            filters: ["!^_"]
            heading_level: 2
