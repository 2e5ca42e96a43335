"""The HTML report's front page (results/report/front.rst): the results page, as it reads in RESULTS.md.

Snakemake renders a workflow's ``report:`` file with Jinja2, then reStructuredText, into the front
page of ``report.html``. This module turns the results page's Markdown into HTML (tables included),
inlines its figures as PNG data URIs (the report is one self-contained file, so a relative image
link would break; the base64 is broken into lines, which browsers skip, as docutils refuses long ones), and wraps it in an rST ``raw:: html`` block guarded from Jinja by ``{% raw %}``.
"""

from __future__ import annotations

import base64
import os
import re

import markdown

STYLE = ("<style>.fracmesh-results table{border-collapse:collapse;margin:0.6em 0;font-size:0.85em}"
         ".fracmesh-results th,.fracmesh-results td{border:1px solid #bbb;padding:2px 6px;text-align:right}"
         ".fracmesh-results h1{font-size:1.6em;font-weight:bold;margin:0.6em 0}"
         ".fracmesh-results h2{font-size:1.3em;font-weight:bold;margin:1em 0 0.4em}"
         ".fracmesh-results h3{font-size:1.1em;font-weight:bold;margin:0.8em 0 0.3em}"
         ".fracmesh-results p,.fracmesh-results ul{margin:0.4em 0}.fracmesh-results ul{list-style:disc;padding-left:1.5em}"
         ".fracmesh-results img{max-width:100%;margin:0.5em 0}</style>")
IMG = re.compile(r'<img alt="([^"]*)" src="([^"]+\.png)" ?/?>')


def _inline_png(match: re.Match, page_dir: str) -> str:
    path = os.path.join(page_dir, match.group(2))
    if not os.path.exists(path):
        return f"<p>[figure {match.group(1)}: {match.group(2)} is missing]</p>"
    with open(path, "rb") as f:
        data = base64.encodebytes(f.read()).decode("ascii")  # 76-character lines: docutils caps line length
    return f'<img alt="{match.group(1)}" src="data:image/png;base64,{data}"/>'


def html(md_text: str, page_dir: str) -> str:
    """The page's Markdown as one HTML fragment, figures (relative to ``page_dir``) inlined."""
    body = markdown.markdown(md_text, extensions=["tables"])
    body = IMG.sub(lambda m: _inline_png(m, page_dir), body)
    return f'{STYLE}<div class="fracmesh-results">{body}</div>'


def rst(md_text: str, page_dir: str) -> str:
    """The front page: an rST document whose one block is the page's HTML, safe from Jinja."""
    lines = html(md_text, page_dir).splitlines()
    block = "\n".join("   " + line if line.strip() else "" for line in lines)
    return "{% raw %}\n.. raw:: html\n\n" + block + "\n\n{% endraw %}\n"
