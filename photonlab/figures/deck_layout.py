"""How a slide of the deck is laid out, the same in the PDF (:mod:`.deck_pdf`) and the HTML
deck (:mod:`.deck_html`); :mod:`.deck` parses the slides and builds both."""

from __future__ import annotations


def image_aspects(files, paths):
    """Width / height of each figure file (read from the PNG header only)."""
    from PIL import Image

    out = []
    for f in files:
        with Image.open(paths[f]) as img:
            out.append(img.width / img.height)
    return out


#: Figure rows wider than this (width / height) go below the text, not beside it.
STACK_ASPECT = 1.6


def layout(slide, aspects=()):
    """How a slide is laid out, the same in the PDF and the HTML deck.

    Returns
    -------
    str
        ``"title"``; ``"text"`` (no figure); ``"figure"`` (figures with at most one short
        line of text); ``"side"`` (text left, figures right); ``"stacked"`` (text on top, a
        wide figure row below it, across the slide).
    """
    if slide.is_title:
        return "title"
    if not slide.figures:
        return "text"
    if len(slide.blocks) <= 1 and all(k == "text" and len(v) <= 60 for k, v in slide.blocks):
        return "figure"
    return "stacked" if sum(aspects) >= STACK_ASPECT else "side"
