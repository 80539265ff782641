"""The lecture's slide deck: ``slides/slides.md`` parsed into slides, built into a PDF
(:mod:`.deck_pdf`) and a self-contained HTML deck (:mod:`.deck_html`).

The source format is a small Markdown-like one, described at the top of ``slides.md``:
``## Title`` starts a slide; ``lesson:``, ``figure:`` and ``caption:`` lines set its lesson,
figures and caption; ``- `` lines are bullets (indented: sub-bullets); ``$$ ... $$`` lines
are displayed equations in matplotlib mathtext; fenced blocks are code; other lines are
paragraphs. It is parsed here rather than by a Markdown library: the deck needs no
dependency beyond matplotlib.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import OptionError, PhotonlabError
from .deck_layout import STACK_ASPECT, image_aspects, layout  # noqa: F401  (re-exported)

#: The lessons a slide's footer may name (folders ``lessons/<name>``).
LESSONS = ("00_setup", "01_emission", "02_scattering", "03_roulette", "04_brdf", "05_storage",
           "06_radiance_estimate", "07_four_terms", "08_irradiance_caching", "09_ambient_occlusion",
           "10_two_passes", "11_progressive")

DECK_NAME = "photon_mapping"


@dataclass
class Slide:
    """One slide: its title and, in source order, its blocks.

    Attributes
    ----------
    title : str
    lesson : str
        A name from :data:`LESSONS`.
    figures : list of str
        Figure file names (in the figures folder).
    caption : str
    blocks : list of (kind, value)
        ``("text", str)``, ``("bullet", (level, str))``, ``("math", str)`` (mathtext
        without the ``$``), ``("code", str)``.
    subtitle : list of str
        Only on the title slide.
    is_title : bool
    """

    title: str
    lesson: str = ""
    figures: list = field(default_factory=list)
    caption: str = ""
    blocks: list = field(default_factory=list)
    subtitle: list = field(default_factory=list)
    is_title: bool = False
    line: int = 0

    @property
    def equations(self):
        return [v for k, v in self.blocks if k == "math"]


def default_source():
    """``slides/slides.md`` of the repository photonlab is installed from (editable), or in
    the current directory."""
    here = Path(__file__).resolve().parents[2] / "slides" / "slides.md"
    cwd = Path("slides") / "slides.md"
    return cwd if cwd.exists() else here


def parse_deck(text, origin="slides.md"):
    """Parse the deck's source into a list of :class:`Slide`.

    Raises
    ------
    PhotonlabError
        Naming the line of a malformed entry (unknown lesson, text before the first
        slide, an unclosed code block or equation).
    """
    text = re.sub(r"<!--.*?-->", lambda m: "\n" * m.group(0).count("\n"), text, flags=re.S)
    slides = []
    current = None
    code = None
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.rstrip()
        where = f"{origin}, line {number}"
        if code is not None:
            if line.strip().startswith("```"):
                current.blocks.append(("code", "\n".join(code)))
                code = None
            else:
                code.append(raw.rstrip("\n"))
            continue
        if not line.strip():
            continue
        if line.startswith("## ") or (line.startswith("# ") and not slides):
            current = Slide(title=line.lstrip("#").strip(), is_title=not line.startswith("## "), line=number)
            slides.append(current)
            continue
        if current is None:
            raise PhotonlabError(f"{where}: text before the first slide; start a slide with '## Title'")
        stripped = line.strip()
        key, _, value = stripped.partition(":")
        if key in ("lesson", "figure", "caption", "subtitle") and _ and not stripped.startswith("-"):
            value = value.strip()
            if key == "lesson":
                if value not in LESSONS:
                    raise PhotonlabError(f"{where}: unknown lesson {value!r}; the lessons are {', '.join(LESSONS)}")
                current.lesson = value
            elif key == "figure":
                current.figures.append(value)
            elif key == "caption":
                current.caption = value
            else:
                current.subtitle.append(value)
            continue
        if stripped.startswith("```"):
            code = []
            continue
        if stripped.startswith("$$"):
            if not stripped.endswith("$$") or len(stripped) < 4:
                raise PhotonlabError(f"{where}: an equation must open and close with $$ on one line")
            current.blocks.append(("math", stripped[2:-2].strip()))
            continue
        bullet = re.match(r"^(\s*)[-*⋆•]\s+(.*)$", line)
        if bullet:
            level = 1 + len(bullet.group(1).expandtabs(4)) // 2
            current.blocks.append(("bullet", (min(level, 3), bullet.group(2))))
            continue
        current.blocks.append(("text", stripped))
    if code is not None:
        raise PhotonlabError(f"{origin}: a code block (```) is never closed")
    if not slides:
        raise PhotonlabError(f"{origin}: no slides; start each slide with '## Title'")
    for s in slides:
        if not s.lesson:
            raise PhotonlabError(f"{origin}, line {s.line}: slide {s.title!r} names no lesson; add 'lesson: NN_name'")
    return slides


def load_deck(source=None):
    """Read and parse the deck's source file (``slides/slides.md`` by default)."""
    path = Path(source) if source else default_source()
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise OptionError(f"cannot read the deck's source {path}: {exc.strerror or exc}") from None
    return parse_deck(text, origin=str(path))


def figure_files(slides):
    """Every figure file the slides show, each once, in order."""
    seen = []
    for s in slides:
        for f in s.figures:
            if f not in seen:
                seen.append(f)
    return seen


def _figures_for_files(files):
    """The figure-table entries that write ``files``; raises for a file no figure makes."""
    from . import FIGURES

    owners = []
    for f in files:
        owner = next((fig for fig in FIGURES if f in fig.files), None)
        if owner is None:
            raise PhotonlabError(f"the deck shows {f!r}, which no figure makes; "
                                 f"run 'photonlab figures --only list' for the figures")
        if owner not in owners:
            owners.append(owner)
    return owners


def resolve_figures(slides, figures="figures", make_missing=True, out="slides/build"):
    """The folder each figure file is read from, making missing ones at draft quality.

    Returns
    -------
    paths : dict of str to Path
        File name -> PNG to embed.
    notes : list of str
        What was missing and what was done about it (printed by the CLI).
    """
    figures = Path(figures)
    files = figure_files(slides)
    _figures_for_files(files)  # a file no figure makes is a typo in the deck: say so now
    missing = [f for f in files if not (figures / f).exists()]
    paths = {f: figures / f for f in files}
    notes = []
    if missing:
        need = _figures_for_files(missing)
        names = ", ".join(f.name for f in need)
        if not make_missing:
            raise PhotonlabError(f"{len(missing)} figure file(s) missing from {figures}/ ({', '.join(missing)}); "
                                 f"run 'photonlab figures' (or 'photonlab figures --only {need[0].name}') first")
        # Draft figures go beside the deck, never into figures/: the committed folder
        # holds final-quality figures only.
        draft = Path(out) / "draft_figures"
        print(f"photonlab: {len(missing)} figure file(s) missing from {figures}/; making them at draft quality "
              f"into {draft}/ ({names}). Run 'photonlab figures' for the final ones.")
        from .runner import make_figures

        _, failures = make_figures([f.name for f in need], quality="draft", out=draft, progress=False, readme=False)
        if failures:
            raise PhotonlabError("could not make the missing figures: "
                                 + "; ".join(f"{k}: {v}" for k, v in failures.items()))
        for f in missing:
            paths[f] = draft / f
        notes.append(f"made at draft quality: {names}")
    return paths, notes


def figure_captions(figures="figures"):
    """File name -> what a lecturer says under a render: its photon counts.

    From the records ``photonlab figures`` keeps in ``figures/figures.json``. Only renders
    (whose records count global and caustic photons) get one; no command, time or tool
    name reaches the slide: those are in ``figures/README.md``.
    """
    from .runner import load_records

    out = {}
    for rec in load_records(figures).values():
        photons = rec.get("photons")
        if not isinstance(photons, dict) or not photons.get("global") or "size" not in rec:
            continue
        parts = [f"{photons['global']:,} global photons".replace(",", "\u2009")]
        if photons.get("caustic"):
            parts.append(f"{photons['caustic']:,} caustic photons".replace(",", "\u2009"))
        for f in rec.get("files", []):
            out[f] = ", ".join(parts)
    return out


def build_deck(source=None, figures="figures", out="slides/build", make_missing=True, formats="both"):
    """Build the deck into ``out``: ``photon_mapping.pdf`` and ``photon_mapping.html``.

    Parameters
    ----------
    source : str or Path, optional
        The deck's source (``slides/slides.md`` by default).
    figures : str or Path
        The folder of the figure PNGs.
    out : str or Path
    make_missing : bool
        Make missing figures at draft quality (into ``out/draft_figures``) instead of
        failing.
    formats : {"both", "pdf", "html"}

    Returns
    -------
    list of Path
        The files written.
    """
    if formats not in ("both", "pdf", "html"):
        raise OptionError(f"unknown format {formats!r}; use both, pdf or html")
    slides = load_deck(source)
    out = Path(out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OptionError(f"cannot create the output folder {out}: {exc.strerror or exc}") from None
    paths, _ = resolve_figures(slides, figures, make_missing, out)
    captions = figure_captions(figures)
    written = []
    if formats in ("both", "pdf"):
        from .deck_pdf import write_pdf

        written.append(write_pdf(slides, paths, captions, out / f"{DECK_NAME}.pdf"))
    if formats in ("both", "html"):
        from .deck_html import write_html

        written.append(write_html(slides, paths, captions, out / f"{DECK_NAME}.html"))
    return written
