# The documentation site: `mkdocs build --strict` (tests/project/test_docs.py runs it).
# Install with `pip install -e '.[docs]'`; the built-in theme needs no network fonts.
site_name: eantlang
site_description: Neuroevolution by EANT - a linear-genome language, its interpreter, operators and evolution engine
docs_dir: docs
site_dir: site
theme:
  name: readthedocs
  navigation_depth: 3
  # Code is coloured by Pygments at build time (codehilite; genome blocks by eantlang's lexer).
  highlightjs: false
strict: true
use_directory_urls: false
exclude_docs: |
  figures/make.py
  mkdocs_hooks.py
  mkdocs_highlight.py
hooks:
  - docs/mkdocs_hooks.py
  - docs/mkdocs_highlight.py
extra_css:
  - css/pygments.css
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
  - Editors and notebooks: editors.md
  - Evaluation: evaluation.md
  - Exporting controllers: export.md
  - Drawing: drawing.md
  - Operators: operators.md
  - Crawling robot: crawler.md
  - Double pole: dpole.md
  - Evolution: evolution.md
  - Scaling on a cluster: scaling.md
  - Gymnasium results: gym.md
  - Control tasks: control.md
  - Reliability: reliability.md
  - Testing: testing.md
  - Architecture: architecture.md
  - Performance: performance.md
  - Results: results.md
  - API reference: api.md
markdown_extensions:
  - toc:
      permalink: true
  - tables
  - fenced_code
  - codehilite:
      guess_lang: false
      css_class: highlight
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
