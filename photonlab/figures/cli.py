"""``photonlab figures`` and ``photonlab slides``.

Only argparse is imported here: ``photonlab --help`` must start fast. The handlers import
the figure and deck code when they run and return exit codes; bad options raise
:class:`photonlab.errors.OptionError`, which the main CLI prints as one line (status 2).
"""

import argparse
from pathlib import Path

from .paths import DRAFT_OUT, repository_root


def _names(text):
    """``--only a,b`` -> ``["a", "b"]`` (validated by the handler, which knows the names)."""
    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names:
        raise argparse.ArgumentTypeError("give a figure name (or a comma-separated list)")
    return names


def register(sub):
    """Add the ``figures`` and ``slides`` subcommands to the main CLI's subparsers."""
    p = sub.add_parser(
        "figures", help="recreate the lecture's figures (PNG) and figures/README.md",
        description="Make every figure of the lecture into DIR (default: figures/), with "
                    "DIR/README.md listing each slide's figure, the command that remakes it, "
                    "its photon counts and its measured render time.")
    p.add_argument("--quality", default="final", choices=("draft", "final"),
                   help="final: the lecture's photon counts, 1024 px showcase renders (default); "
                        "draft: small and fast, for checking")
    p.add_argument("--only", type=_names, action="append", default=[], metavar="NAME",
                   help="make only this figure (repeatable, or comma-separated); "
                        "'--only list' prints the names")
    p.add_argument("--out", default=None, metavar="DIR",
                   help=f"output folder (default: figures/ of the repository for final quality, "
                        f"{DRAFT_OUT}/ for drafts, so drafts never replace the committed figures)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_figures)

    p = sub.add_parser(
        "slides", help="build the lecture's slide deck (PDF and offline HTML) from figures/",
        description="Build slides/slides.md into DIR/photon_mapping.pdf and a self-contained "
                    "DIR/photon_mapping.html (images and equations embedded, works offline), "
                    "using the PNGs made by 'photonlab figures'.")
    p.add_argument("--out", default=None, metavar="DIR",
                   help="output folder (default: slides/build of the repository)")
    p.add_argument("--source", default=None, metavar="FILE.md",
                   help="the deck's source (default: slides/slides.md of the repository)")
    p.add_argument("--figures", default=None, metavar="DIR",
                   help="where the figure PNGs are (default: figures/ of the repository, found from "
                        "the current folder or from where photonlab is installed)")
    p.add_argument("--no-make-missing", dest="make_missing", action="store_false",
                   help="fail if figures are missing instead of making them at draft quality")
    p.add_argument("--format", choices=("both", "pdf", "html"), default="both",
                   help="what to build: the PDF, the offline HTML, or both (default)")
    p.set_defaults(func=_cmd_slides)


def _cmd_figures(args):
    from . import NAMES, figure, make_figures

    names = [n for group in args.only for n in group]
    if "list" in names:
        for name in NAMES:
            print(name)
        return 0
    for name in names:
        if name not in NAMES:
            from ..errors import OptionError
            from ..errors import did_you_mean

            raise OptionError(f"--only {name}: unknown figure {name!r}{did_you_mean(name, NAMES)}; the figures are: "
                              f"{', '.join(NAMES)} ('--only list' prints them)")
        figure(name)
    out = args.out
    if out is None:
        if args.quality == "draft":
            out = DRAFT_OUT
        else:
            root = repository_root()
            out = root / "figures" if root else "figures"
    print(f"photonlab: making {len(names) or len(NAMES)} figure(s) at {args.quality} quality into {out}/")
    _, failures = make_figures(names or None, quality=args.quality, out=out, progress=not args.quiet)
    if failures:
        from ..errors import PhotonlabError

        raise PhotonlabError(f"{len(failures)} figure(s) failed: "
                             + "; ".join(f"{k}: {v}" for k, v in failures.items()))
    return 0


def _cmd_slides(args):
    from ..errors import OptionError
    from .deck import build_deck

    root = repository_root()
    figures = args.figures
    if figures is None:
        if root is None:
            raise OptionError("no committed figures found: this folder is not inside the photonlab repository "
                              "and photonlab is not installed from one. Run 'photonlab slides' in the "
                              "repository, or give --figures DIR (and --source FILE.md)")
        figures = root / "figures"
    elif not Path(figures).is_dir():
        raise OptionError(f"--figures {figures}: no such folder; give the folder of the figure PNGs "
                          "('photonlab figures' makes them)")
    source = args.source or (root / "slides" / "slides.md" if root else None)
    out = args.out or (root / "slides" / "build" if root else "slides/build")
    what = {"both": "the PDF and the HTML deck", "pdf": "the PDF deck", "html": "the HTML deck"}[args.format]
    print(f"photonlab: building {what} from the figures in {figures}/ into {out}/", flush=True)
    written = build_deck(source=source, figures=figures, out=out,
                         make_missing=args.make_missing, formats=args.format)
    for path in written:
        print(f"wrote {path}")
    return 0
