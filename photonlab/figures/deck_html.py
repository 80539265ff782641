"""The deck as one self-contained HTML file that works offline.

Everything is inside the file: the figures as base64 PNG data URIs, every equation
rendered by matplotlib's mathtext to SVG (glyphs as paths, so no font is needed) and
embedded the same way, and a little inline CSS and JavaScript (arrow keys, Page Up/Down and
space step through the slides; "p" prints). No external script, style sheet or font.
"""

from __future__ import annotations

import base64
import html
import io
from pathlib import Path

CSS = """
* { box-sizing: border-box; }
html { scroll-snap-type: y mandatory; }
body { margin: 0; background: #2b2b30; font-family: "DejaVu Sans", "Helvetica Neue", Arial, sans-serif; }
.slide { position: relative; width: min(100vw, 177.78vh); height: min(56.25vw, 100vh); margin: 0 auto 12px;
  background: white; overflow: hidden; scroll-snap-align: center; display: flex; flex-direction: column;
  padding: 2.2% 3.7% 0; font-size: min(1.6vw, 2.85vh); }
.slide h1 { margin: 0; color: #1f3b64; font-size: 2.0em; border-bottom: 0.12em solid #e8a33d; padding-bottom: .2em; }
.slide.title { justify-content: center; align-items: center; text-align: center; }
.slide.title h1 { font-size: 3.2em; border: none; }
.slide.title .rule { width: 70%; border-top: 0.15em solid #e8a33d; margin: .6em 0; }
.slide.title p { margin: .2em; font-size: 1.3em; color: #333; }
.body { flex: 1; display: flex; gap: 3%; min-height: 0; padding: 1.2em 0 .6em; }
.text { flex: 0 0 38%; overflow: hidden; font-size: 1.05em; line-height: 1.35; }
.slide.kind-text .text { flex: 1; font-size: 1.35em; padding: 0 2%; }
.slide.kind-figure .body, .slide.kind-stacked .body { flex-direction: column; gap: .6em; }
.slide.kind-figure .text { flex: 0 0 auto; }
.slide.kind-stacked .text { flex: 0 0 auto; display: flex; gap: 4%; }
.slide.kind-stacked .words { flex: 1 1 50%; }
.slide.kind-stacked .codes { flex: 0 1 auto; }
.text ul { margin: .3em 0; padding-left: 1.2em; }
.text li { margin: .25em 0; }
.text li::marker { color: #e8a33d; }
.text ul ul li::marker { color: #777; }
.text p { margin: .35em 0; }
.text pre { background: #f3f3f0; border: 1px solid #d8d8d0; border-radius: .4em; padding: .6em .8em;
  font-size: .78em; line-height: 1.35; overflow: hidden; }
.math { margin: .5em 0 .5em 1em; }
.math img { max-width: 100%; height: auto; vertical-align: middle; }
img.inline { vertical-align: middle; }
.figs { flex: 1; display: flex; flex-direction: column; min-width: 0; min-height: 0; }
.row { flex: 1; display: flex; gap: 2%; justify-content: center; align-items: stretch; min-height: 0; }
.row img { flex: 1 1 0; width: 100%; height: 100%; min-width: 0; min-height: 0; object-fit: contain; }
.caption { font-size: .72em; color: #555; font-style: italic; text-align: center; margin-top: .4em; }
footer { display: flex; justify-content: space-between; gap: 2em; align-self: stretch; border-top: 1px solid #ccc;
  color: #555; font-size: .7em; padding: .5em 0 .8em; }
footer .mid { color: #888; }
@media print { body { background: white; } .slide { width: 100vw; height: 56.25vw; margin: 0;
  page-break-after: always; } }
"""

JS = """
(function () {
  var slides = Array.prototype.slice.call(document.querySelectorAll('.slide'));
  function current() {
    var best = 0, dist = Infinity;
    slides.forEach(function (s, i) {
      var d = Math.abs(s.getBoundingClientRect().top);
      if (d < dist) { dist = d; best = i; }
    });
    return best;
  }
  function go(i) {
    i = Math.max(0, Math.min(slides.length - 1, i));
    slides[i].scrollIntoView({block: 'center'});
  }
  document.addEventListener('keydown', function (e) {
    var k = e.key;
    if (k === 'ArrowRight' || k === 'ArrowDown' || k === 'PageDown' || k === ' ') { go(current() + 1); e.preventDefault(); }
    else if (k === 'ArrowLeft' || k === 'ArrowUp' || k === 'PageUp') { go(current() - 1); e.preventDefault(); }
    else if (k === 'Home') { go(0); e.preventDefault(); }
    else if (k === 'End') { go(slides.length - 1); e.preventDefault(); }
    else if (k === 'p') { window.print(); }
  });
})();
"""


def data_uri(data, mime):
    """``data:<mime>;base64,...`` for bytes."""
    return f"data:{mime};base64,{base64.b64encode(data).decode('ascii')}"


def math_svg(tex, fontsize=20):
    """An equation in mathtext, rendered by matplotlib to SVG bytes (glyphs as paths).

    Raises
    ------
    PhotonlabError
        If mathtext cannot parse the equation (the message names it).
    """
    return _math_svg_depth(tex, fontsize)[0]


def _math_svg_depth(tex, fontsize=20):
    """``(svg bytes, depth below the baseline in points)`` of an equation."""
    from matplotlib import mathtext, rcParams
    from matplotlib.font_manager import FontProperties

    from ..errors import PhotonlabError

    buf = io.BytesIO()
    # Paths, not <text>: the SVG must not depend on a font being installed.
    old = rcParams["svg.fonttype"]
    rcParams["svg.fonttype"] = "path"
    try:
        depth = mathtext.math_to_image(f"${tex}$", buf, prop=FontProperties(size=fontsize), dpi=72,
                                       format="svg")
    except ValueError as exc:
        raise PhotonlabError(f"cannot render the equation {tex!r}: {exc}") from None
    finally:
        rcParams["svg.fonttype"] = old
    return buf.getvalue(), float(depth or 0.0)


#: Equations are set this much larger than the text around them (as in the PDF deck).
DISPLAY_MATH_SCALE = 1.3
_MATH_PT = 20.0


def math_img(tex, display=True):
    """An ``<img>`` of an equation sized in ``em`` of the surrounding text.

    Every equation keeps the glyph size of its font (``A + R + T = 1`` is as tall as a
    letter, a fraction as tall as its two lines): the image's width is its natural width
    in ems, shrunk only when it is wider than the column (``max-width``), never stretched
    to a fixed height.
    """
    import re

    svg, depth = _math_svg_depth(tex, _MATH_PT)
    m = re.search(rb'width="([0-9.]+)pt"', svg)
    width_pt = float(m.group(1)) if m else 100.0
    scale = DISPLAY_MATH_SCALE if display else 1.0
    width_em = width_pt / _MATH_PT * scale
    style = f"width:{width_em:.3f}em"
    if not display:
        style += f";vertical-align:{-depth / _MATH_PT * scale:.3f}em"
    cls = "" if display else " class=\"inline\""
    return (f"<img{cls} style=\"{style}\" alt=\"{html.escape(tex)}\" "
            f"src=\"{data_uri(svg, 'image/svg+xml')}\">")


def inline_html(text):
    """Escaped text with ``$...$`` spans set as inline equations."""
    import re

    parts = re.split(r"(?<!\\)\$(.+?)(?<!\\)\$", text)
    out = []
    for i, part in enumerate(parts):
        out.append(math_img(part, display=False) if i % 2 else html.escape(part.replace("\\$", "$")))
    return "".join(out)


def _png_uri(path):
    return data_uri(Path(path).read_bytes(), "image/png")


def _text_html(blocks):
    parts = []
    depth = 0
    for kind, value in blocks:
        level = value[0] if kind == "bullet" else 0
        while depth > level:
            parts.append("</ul>")
            depth -= 1
        while depth < level:
            parts.append("<ul>")
            depth += 1
        if kind == "bullet":
            parts.append(f"<li>{inline_html(value[1])}</li>")
        elif kind == "text":
            parts.append(f"<p>{inline_html(value)}</p>")
        elif kind == "code":
            parts.append(f"<pre>{html.escape(value)}</pre>")
        elif kind == "math":
            parts.append(f"<div class=\"math\">{math_img(value)}</div>")
    parts.extend("</ul>" for _ in range(depth))
    return "\n".join(parts)


def slide_html(slide, paths, captions, index, total):
    """One ``<section class="slide">``."""
    footer = (f"<footer><span>lesson: lessons/{html.escape(slide.lesson)}</span>"
              f"<span class=\"mid\">Photon Mapping · recreated with photonlab</span>"
              f"<span>{index} / {total}</span></footer>")
    if slide.is_title:
        subs = "".join(f"<p>{html.escape(s)}</p>" for s in slide.subtitle)
        return (f"<section class=\"slide title\" id=\"s{index}\"><div style=\"flex:1;display:flex;flex-direction:"
                f"column;justify-content:center;align-items:center\"><h1>{html.escape(slide.title)}</h1>"
                f"<div class=\"rule\"></div>{subs}</div>{footer}</section>")
    from .deck_layout import image_aspects, layout

    kind = layout(slide, image_aspects(slide.figures, paths))
    if kind == "stacked":
        # Words and code side by side above a wide figure row.
        words = _text_html([b for b in slide.blocks if b[0] != "code"])
        code = _text_html([b for b in slide.blocks if b[0] == "code"])
        text = f"<div class=\"words\">{words}</div>" + (f"<div class=\"codes\">{code}</div>" if code else "")
    else:
        text = _text_html(slide.blocks)
    figs = ""
    if slide.figures:
        imgs = "".join(f"<img alt=\"{html.escape(f)}\" src=\"{_png_uri(paths[f])}\">" for f in slide.figures)
        caption = " — ".join(c for c in [slide.caption] + [captions.get(f, "") for f in slide.figures[:1]] if c)
        cap = f"<div class=\"caption\">{inline_html(caption)}</div>" if caption else ""
        figs = f"<div class=\"figs\"><div class=\"row\">{imgs}</div>{cap}</div>"
    text_div = f"<div class=\"text\">{text}</div>" if text else ""
    return (f"<section class=\"slide kind-{kind}\" id=\"s{index}\"><h1>{html.escape(slide.title)}</h1>"
            f"<div class=\"body\">{text_div}{figs}</div>{footer}</section>")


def write_html(slides, paths, captions, out_path):
    """Write the self-contained deck to ``out_path``; return the path."""
    out_path = Path(out_path)
    out_path.parent.mkdir(parents=True, exist_ok=True)
    body = "\n".join(slide_html(s, paths, captions, i, len(slides)) for i, s in enumerate(slides, start=1))
    doc = (f"<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
           f"<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">"
           f"<title>{html.escape(slides[0].title)}</title><style>{CSS}</style></head>\n<body>\n{body}\n"
           f"<script>{JS}</script>\n</body></html>\n")
    from ..io import atomic_write

    with atomic_write(out_path) as tmp:
        tmp.write_text(doc, encoding="utf-8")
    return out_path
