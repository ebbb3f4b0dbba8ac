"""mkdocs hook of the documentation site (mkdocs.yml, ``hooks:``): genome blocks coloured.

Code blocks are coloured by Pygments (``codehilite``); genome text by eantlang's own lexer
(:class:`eantlang.language.highlight.EantLexer`, registered with Pygments as ``eant``).  A fenced
block without a language whose text is genome text (the eantlang scanner reads at least
one neuron and no word that is not of the language) is tagged ``eant`` before Markdown
renders it, so that every genome block on the site is coloured without each page having to
say so.  The Pygments stylesheet is written into the built site (``css/pygments.css``).
"""

from __future__ import annotations

import re
from pathlib import Path

from pygments.formatters import HtmlFormatter

from eantlang.language.highlight import scan

_FENCE = re.compile(
    r"^(?P<indent>[ \t]*)```[ \t]*\n(?P<body>.*?)^(?P=indent)```[ \t]*$", re.S | re.M
)

#: The Pygments style of the site's code blocks.
STYLE = "default"


def is_genome_text(text: str) -> bool:
    """Whether ``text`` reads as genome text: a neuron and no word foreign to the language."""
    kinds = {t.kind for t in scan(text)}
    return "neuron" in kinds and "error" not in kinds


def on_page_markdown(markdown: str, **kwargs: object) -> str:
    """Tag the untagged fenced blocks of genome text as ``eant``."""

    def tag(match: re.Match[str]) -> str:
        if not is_genome_text(match.group("body")):
            return match.group(0)
        indent = match.group("indent")
        return f"{indent}```eant\n{match.group('body')}{indent}```"

    return _FENCE.sub(tag, markdown)


def on_post_build(config: dict, **kwargs: object) -> None:
    """Write the stylesheet of the highlighted blocks (``extra_css: css/pygments.css``)."""
    out = Path(config["site_dir"]) / "css" / "pygments.css"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(HtmlFormatter(style=STYLE).get_style_defs(".highlight"), encoding="utf-8")
