"""A report as a list of blocks, written out as Markdown and as one offline HTML page.

Blocks: ("h1"|"h2"|"h3", text), ("p", text), ("code", text), ("img", file name, alt text),
("video", file name, caption: an MP4 as a <video> player, a GIF as an image) and ("table",
header, rows, caption). The HTML page loads nothing from the network; a small script
writes into #image-check, after the page has loaded, whether every image decoded (the report test
reads it back from a headless browser).
"""

from __future__ import annotations

import html

IMAGE_CHECK = """<script>
window.addEventListener("load", function () {
  var images = Array.prototype.slice.call(document.images);
  var broken = images.filter(function (i) { return !(i.complete && i.naturalWidth > 0); });
  var out = document.getElementById("image-check");
  out.setAttribute("data-status", broken.length === 0 ? "ok" : "broken");
  out.textContent = "images: " + (images.length - broken.length) + " of " + images.length + " loaded" +
    (broken.length ? "; not loaded: " + broken.map(function (i) { return i.getAttribute("src"); }).join(", ") : "");
});
</script>"""

STYLE = """body { font-family: sans-serif; max-width: 1200px; margin: 1em auto; padding: 0 1em; color: #222; }
table { border-collapse: collapse; margin: 0.5em 0 0.2em; font-size: 0.85em; }
th, td { border: 1px solid #bbb; padding: 2px 6px; text-align: left; vertical-align: top; }
caption, .caption { caption-side: bottom; font-size: 0.75em; color: #666; text-align: left; }
img { max-width: 100%; border: 1px solid #ddd; margin: 0.3em 0; }
code, pre { font-size: 0.8em; background: #f4f4f4; }
pre { padding: 0.4em; white-space: pre-wrap; }
#image-check { font-size: 0.8em; color: #666; }"""


def _md_cell(text) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def markdown(blocks: list[tuple]) -> str:
    out = []
    for block in blocks:
        kind = block[0]
        if kind in ("h1", "h2", "h3"):
            out.append("#" * int(kind[1]) + " " + block[1])
        elif kind == "p":
            out.append(block[1])
        elif kind == "code":
            out.append("```\n" + block[1] + "\n```")
        elif kind == "img":
            out.append(f"![{block[2]}]({block[1]})")
        elif kind == "video":
            # Markdown has no video element: a GIF shows inline, an MP4 is a link
            out.append(
                f"![{block[2]}]({block[1]})" if block[1].endswith(".gif") else f"[video: {block[2]}]({block[1]})"
            )
        elif kind == "table":
            _, header, rows, caption = block
            lines = ["| " + " | ".join(_md_cell(h) for h in header) + " |", "|" + "---|" * len(header)]
            lines += ["| " + " | ".join(_md_cell(c) for c in row) + " |" for row in rows]
            if caption:
                lines += ["", f"<sub>{caption}</sub>"]
            out.append("\n".join(lines))
        else:
            raise ValueError(f"unknown block kind {kind!r}")
    return "\n\n".join(out) + "\n"


def page(title: str, blocks: list[tuple]) -> str:
    e = html.escape
    body = []
    for block in blocks:
        kind = block[0]
        if kind in ("h1", "h2", "h3"):
            body.append(f"<{kind}>{e(block[1])}</{kind}>")
        elif kind == "p":
            body.append(f"<p>{e(block[1])}</p>")
        elif kind == "code":
            body.append(f"<pre>{e(block[1])}</pre>")
        elif kind == "img" or (kind == "video" and block[1].endswith(".gif")):
            body.append(f'<div><img src="{e(block[1])}" alt="{e(block[2])}"></div>')
        elif kind == "video":
            body.append(
                f'<div><video controls preload="metadata" src="{e(block[1])}" style="max-width: 100%"></video>'
                f'<div class="caption">{e(block[2])}</div></div>'
            )
        elif kind == "table":
            _, header, rows, caption = block
            head = "".join(f"<th>{e(str(h))}</th>" for h in header)
            cells = "".join("<tr>" + "".join(f"<td>{e(str(c))}</td>" for c in row) + "</tr>" for row in rows)
            cap = f"<caption>{e(caption)}</caption>" if caption else ""
            body.append(f"<table>{cap}<thead><tr>{head}</tr></thead><tbody>{cells}</tbody></table>")
        else:
            raise ValueError(f"unknown block kind {kind!r}")
    return (
        f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8"><title>{e(title)}</title>'
        f"<style>{STYLE}</style></head>\n<body>\n"
        + "\n".join(body)
        + '\n<p id="image-check" data-status="pending">images: not checked (the page has not finished loading)</p>\n'
        + IMAGE_CHECK
        + "\n</body></html>\n"
    )
