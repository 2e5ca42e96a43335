"""A table's generated findings: its comparative sentences, computed from its rows, are marked in
its Markdown so the results page can quote every one of them in its summary (and nothing written
by hand is presented as a finding). The marks are HTML comments: invisible where Markdown renders.
"""

from __future__ import annotations

import re

OPEN, CLOSE = "<!-- findings -->", "<!-- /findings -->"


def block(text: str) -> str:
    """``text`` marked as findings."""
    return f"{OPEN}\n{text.strip()}\n{CLOSE}"


def collect(md: str) -> list[str]:
    """The marked blocks of a table's Markdown, in order, without their marks."""
    return [m.strip() for m in re.findall(re.escape(OPEN) + r"(.*?)" + re.escape(CLOSE), md, flags=re.S)]


def count(n: int, noun: str) -> str:
    """A count in a sentence: '1 case', '3 cases'."""
    return f"{n} {noun}" + ("" if n == 1 else "s")


def rows(n: int) -> str:
    """A count of table rows in a sentence: '1 row', '3 rows'."""
    return count(n, "row")
