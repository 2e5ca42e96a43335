"""The HTML report's front page: the results page's Markdown as one rST raw-HTML block, figures inlined."""

import base64

import jinja2
from docutils.core import publish_parts

from fracmesh import front_page

PNG = b"\x89PNG\r\n\x1a\n" + bytes(range(256)) * 60  # long enough that its base64 spans many lines


def test_front_page_renders_as_snakemake_renders_it(tmp_path):
    (tmp_path / "figures").mkdir()
    (tmp_path / "figures" / "mfpt.png").write_bytes(PNG)
    md = ("# Results {{ not jinja }}\n\n## Table I\n\n| a | b |\n|---|---|\n| 1 | 2 |\n\n"
          "![mfpt](figures/mfpt.png)\n\n![gone](figures/gone.png)\n")
    rst = front_page.rst(md, str(tmp_path))
    assert max(map(len, rst.splitlines())) < 10_000  # docutils' line-length limit
    # as snakemake.report does: Jinja2 first, then docutils
    html = publish_parts(jinja2.Environment().from_string(rst).render(), writer="html")["html_body"]
    assert "System Message" not in html
    assert "<h1>Results {{ not jinja }}</h1>" in html and "<td>1</td>" in html
    b64 = html.split('<img alt="mfpt" src="data:image/png;base64,')[1].split('"')[0]
    assert base64.b64decode("".join(b64.split())) == PNG
    assert "figures/gone.png is missing" in html
