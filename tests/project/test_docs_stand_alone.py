"""The documentation stands alone: a reader of the repository has everything it points at.

- Every relative link of ``docs/*.md``, ``README.md`` and ``CHANGELOG.md``, and every path
  of a repository file written in backquotes there (``docs/x.md``, ``bench/y.py``,
  ``examples/z.eant``, ``eantlang/...py``), exists; a link's ``#anchor`` into a page is one
  of its headings.
- Nothing in the documentation, the package's docstrings and comments, the grammar, the
  editor files, the examples, the CI script or the benchmarks' docstrings and templates
  points outside the repository (``shared/...``: the developers' own copy of the project's
  specifications and the paper), or speaks of the developers' bookkeeping ("issue 12",
  "issue #12", "#14" as an issue number, "session 5", "last session's", "stop 3").
"""

from __future__ import annotations

import io
import re
import tokenize
import unicodedata
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

#: The pages whose links and paths are checked.
PAGES = [*sorted((ROOT / "docs").glob("*.md")), ROOT / "README.md", ROOT / "CHANGELOG.md"]

#: The top-level folders a repository path starts with.
TOP = ("docs", "bench", "examples", "eantlang", "grammar", "editors", "tests", ".ci")
#: One word of an inline code span that is a repository path: a top-level folder, then only
#: path characters (a word with a placeholder such as ``<task>`` or ``*`` is no one path).
REPO_PATH = re.compile(r"(?:\./)?(?:" + "|".join(map(re.escape, TOP)) + r")/[A-Za-z0-9_./-]*")
#: A Gymnasium environment id (``eantlang/Crawler-v0``), not a path.
GYM_ID = re.compile(r"[\w.-]+/[\w.-]+-v\d+")

#: A mention of a file outside the repository.
OUTSIDE = re.compile(r"shared/|\.\./shared\b", re.I)

#: The developers' bookkeeping: issue, session and stop numbers, and relative sessions.
BOOKKEEPING = [
    re.compile(r"\bissues?\s*#?\s*\d+", re.I),  # issue 12, issue #12, Issue 17.6, issues 3
    re.compile(r"(?<![\w&#/=:])#\d{1,4}\b(?![\w-])"),  # #14 (not &#45;, not a colour #333333)
    re.compile(r"\bsessions?\s*#?\s*\d+", re.I),  # session 5
    re.compile(r"\b(?:this|last|next|previous|earlier|later|that)\s+session", re.I),
    re.compile(r"\bsession's", re.I),
    re.compile(r"\bstop\s*#?\s*\d+\b", re.I),  # stop 3
    re.compile(r"\bthe issue(?:'s|\s+(?:asks|sets|says|wants|requires))", re.I),
]
#: Full URLs may name other projects' issues (``.../issues/14``): they are left out.
URL = re.compile(r"[a-z][a-z0-9+.-]*://[^\s)>\]]+", re.I)

FENCE = re.compile(r"^\s*(```|~~~)")
#: An inline code span; it may run over lines, not over a blank line.
CODE_SPAN = re.compile(r"(?<!`)`((?:[^`\n]|\n(?![ \t]*\n))+)`(?!`)")


def _prose(path: Path) -> str:
    """The text of ``path`` a reader sees: for Python, its comments and string literals
    (docstrings, messages, the templates of generated pages); every other file whole."""
    text = path.read_text(encoding="utf-8")
    if path.suffix != ".py":
        return text
    kinds = {tokenize.COMMENT, tokenize.STRING}
    if hasattr(tokenize, "FSTRING_MIDDLE"):  # Python 3.12: f-strings come in parts
        kinds.add(tokenize.FSTRING_MIDDLE)
    tokens = tokenize.generate_tokens(io.StringIO(text).readline)
    return "\n".join(t.string for t in tokens if t.type in kinds)


def _files(folder: str, pattern: str = "*") -> list[Path]:
    return sorted(p for p in (ROOT / folder).rglob(pattern) if p.is_file())


def _text_files() -> list[Path]:
    """The files checked for outside paths and bookkeeping."""
    files = [ROOT / "README.md", ROOT / "CHANGELOG.md"]
    files += [p for p in _files("docs") if p.suffix in {".md", ".py", ".yml", ".css"}]
    files += _files("eantlang", "*.py")
    files += _files("grammar") + _files("editors") + _files("examples") + _files(".ci")
    # The benchmarks' docstrings, comments and the templates of the pages they generate;
    # not their recorded measurements (bench/results/).
    files += [p for p in _files("bench", "*.py") if "results" not in p.relative_to(ROOT).parts]
    # The tests' docstrings and comments too (this file's own cases excepted).
    files += [p for p in _files("tests", "*.py") if p != Path(__file__).resolve()]
    return [p for p in files if "__pycache__" not in p.parts]


def _rel(path: Path) -> str:
    return path.relative_to(ROOT).as_posix() if path.is_relative_to(ROOT) else str(path)


def _line_of(text: str, pos: int) -> int:
    return text.count("\n", 0, pos) + 1


def _outside_fences(text: str) -> str:
    """``text`` with the lines of fenced code blocks blanked (positions kept by line)."""
    out, fenced = [], False
    for line in text.split("\n"):
        if FENCE.match(line):
            fenced = not fenced
            out.append("")
        else:
            out.append("" if fenced else line)
    return "\n".join(out)


def _slug(heading: str) -> str:
    """The anchor Python-Markdown's ``toc`` gives a heading (its default ``slugify``)."""
    text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", heading)  # a link: its text
    text = re.sub(r"<[^>]+>", "", text)
    text = unicodedata.normalize("NFKD", text).encode("ascii", "ignore").decode("ascii")
    text = re.sub(r"[^\w\s-]", "", text).strip().lower()
    return re.sub(r"[-\s]+", "-", text)


def _anchors(page: Path) -> set[str]:
    seen: dict[str, int] = {}
    out = set()
    for line in _outside_fences(page.read_text(encoding="utf-8")).split("\n"):
        m = re.match(r"#{1,6}\s+(.*?)\s*#*\s*$", line)
        if not m:
            continue
        slug = _slug(m.group(1))
        n = seen.get(slug, 0)
        seen[slug] = n + 1
        out.add(slug if n == 0 else f"{slug}_{n}")
    return out


def _links(text: str):
    """(position, target) of every markdown link and image outside code."""
    prose = CODE_SPAN.sub(lambda m: re.sub(r"[^\n]", " ", m.group()), _outside_fences(text))
    for m in re.finditer(r"!?\[[^\]\n]*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)", prose):
        yield m.start(), m.group(1)
    for m in re.finditer(r"^\s*\[[^\]]+\]:\s*(\S+)", prose, re.M):  # reference definitions
        yield m.start(), m.group(1)


def _code_paths(text: str):
    """(position, path) of every repository path written in an inline code span."""
    for m in CODE_SPAN.finditer(_outside_fences(text)):
        for word in m.group(1).split():
            word = word.rstrip(",;:)")
            if REPO_PATH.fullmatch(word) and not GYM_ID.fullmatch(word):
                yield m.start(), word.removeprefix("./")


def broken_references(page: Path) -> list[str]:
    """Links and repository paths of ``page`` that lead nowhere."""
    text = page.read_text(encoding="utf-8")
    problems = []
    for pos, target in _links(text):
        if URL.match(target) or target.startswith("mailto:"):
            continue
        where = f"{_rel(page)}:{_line_of(text, pos)}"
        name, _, anchor = target.partition("#")
        dest = (page.parent / name).resolve() if name else page
        if not dest.exists():
            problems.append(f"{where}: link to {target!r}: no such file")
        elif anchor and dest.suffix == ".md" and anchor not in _anchors(dest):
            problems.append(f"{where}: link to {target!r}: no such heading in {dest.name}")
    for pos, path in _code_paths(text):
        if not (ROOT / path).exists():
            problems.append(f"{_rel(page)}:{_line_of(text, pos)}: `{path}`: no such file")
    return problems


def bookkeeping(path: Path) -> list[str]:
    """Mentions of files outside the repository and of the developers' bookkeeping."""
    text = URL.sub(lambda m: " " * len(m.group()), _prose(path))
    found = []
    for pattern in [OUTSIDE, *BOOKKEEPING]:
        for m in pattern.finditer(text):
            end = text.find("\n", m.end())
            line = text[text.rfind("\n", 0, m.start()) + 1 : end if end >= 0 else None]
            found.append(f"{_rel(path)}: {m.group()!r} in {line.strip()[:120]!r}")
    return found


@pytest.mark.parametrize("page", PAGES, ids=_rel)
def test_links_and_paths_exist(page):
    problems = broken_references(page)
    assert not problems, "\n".join(problems)


def test_nothing_points_outside_or_at_bookkeeping():
    files = _text_files()
    assert len(files) > 100 and ROOT / ".ci" / "run" in files
    found = [hit for path in files for hit in bookkeeping(path)]
    assert not found, "\n".join(found)


def _readme_command(marker: str) -> str:
    """The command after ``<!-- marker -->`` in README.md (the one .ci/run runs)."""
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    m = re.search(rf"<!-- {marker} -->\n```sh\n(.*?)\n```", readme, re.S)
    assert m, marker
    return m.group(1)


def test_the_site_shows_the_readmes_commands():
    index = (ROOT / "docs" / "index.md").read_text(encoding="utf-8")
    blocks = re.findall(r"```sh\n(.*?)\n```", index, re.S)
    assert blocks[:2] == [_readme_command("main-command"), _readme_command("test-command")]


# The checks themselves: each catches what it is for and lets legitimate text through.


def _page(tmp_path: Path, text: str) -> Path:
    page = tmp_path / "docs" / "page.md"
    page.parent.mkdir(parents=True, exist_ok=True)
    page.write_text(text, encoding="utf-8")
    return page


@pytest.mark.parametrize(
    "line",
    [
        "See [the spec](../shared/spec/cli.md).",
        "The contract is `shared/spec/crawler.md`.",
        "Fixed in issue 12.",
        "Fixed in Issue #12, item 3.",
        "As issue 17.6 says.",
        "Measured in session 5.",
        "The rows of last session's settings.",
        "Before stop 3.",
        "Done (#14).",
        "The issue asks for 50 runs.",
    ],
)
def test_bookkeeping_is_caught(tmp_path, line):
    assert bookkeeping(_page(tmp_path, f"# Page\n\n{line}\n")) != []


@pytest.mark.parametrize(
    "line",
    [
        "neat-python's bug (https://github.com/CodeReclaimers/neat-python/issues/14#top).",
        "## [0.1.0] - 2026-12-16",
        "Seed 14 (`#tuning`), [Tuning](#tuning), colour `#333333`, `&#45;`, `#1f5fa8`.",
        "| # | gene |",
        "A genome that grows stops the command; the shared core; a stop criterion.",
        "The language server keeps one session per editor.",
    ],
)
def test_legitimate_text_passes(tmp_path, line):
    assert bookkeeping(_page(tmp_path, f"# Page\n\n{line}\n")) == []


def test_broken_links_and_paths_are_caught(tmp_path):
    page = _page(
        tmp_path,
        "# Page\n\n## A heading (`x`)\n\n"
        "[ok](page.md#a-heading-x) [ok](#a-heading-x) [ok](https://example.org/a.md)\n"
        "[gone](missing.md) [bad anchor](page.md#nowhere)\n"
        "`docs/index.md` `bench/no_such_bench.py` `examples/missing.eant`\n"
        "`bench/results/<task>.md` (a placeholder: no one path)\n"
        "```\n[not a link](nowhere.md) `examples/nowhere.eant`\n```\n",
    )
    problems = broken_references(page)
    assert len(problems) == 4, problems
    assert any("missing.md" in p for p in problems)
    assert any("#nowhere" in p for p in problems)
    assert any("bench/no_such_bench.py" in p for p in problems)
    assert any("examples/missing.eant" in p for p in problems)
