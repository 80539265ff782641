"""``photonlab figures`` and ``photonlab slides``.

Only argparse is imported here: ``photonlab --help`` must start fast. The handlers import
the figure and deck code when they run and return exit codes; bad options raise
:class:`photonlab.errors.OptionError`, which the main CLI prints as one line (status 2).
"""

import argparse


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
                   help="final: the lecture's photon counts, 512 px renders (default); "
                        "draft: small and fast, for checking")
    p.add_argument("--only", type=_names, action="append", default=[], metavar="NAME",
                   help="make only this figure (repeatable, or comma-separated); "
                        "'--only list' prints the names")
    p.add_argument("--out", default="figures", metavar="DIR", help="output folder (default: figures)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_figures)

    p = sub.add_parser(
        "slides", help="build the lecture's slide deck (PDF and offline HTML) from figures/",
        description="Build slides/slides.md into DIR/photon_mapping.pdf and a self-contained "
                    "DIR/photon_mapping.html (images and equations embedded, works offline), "
                    "using the PNGs made by 'photonlab figures'.")
    p.add_argument("--out", default="slides/build", metavar="DIR", help="output folder (default: slides/build)")
    p.add_argument("--source", default=None, metavar="FILE.md",
                   help="the deck's source (default: slides/slides.md)")
    p.add_argument("--figures", default="figures", metavar="DIR",
                   help="where the figure PNGs are (default: figures)")
    p.add_argument("--no-make-missing", dest="make_missing", action="store_false",
                   help="fail if figures are missing instead of making them at draft quality")
    p.add_argument("--format", choices=("both", "pdf", "html"), default="both")
    p.set_defaults(func=_cmd_slides)


def _cmd_figures(args):
    from . import NAMES, figure, make_figures

    names = [n for group in args.only for n in group]
    if "list" in names:
        for name in NAMES:
            print(name)
        return 0
    for name in names:
        figure(name)  # raises OptionError listing the valid names
    _, failures = make_figures(names or None, quality=args.quality, out=args.out, progress=not args.quiet)
    if failures:
        from ..errors import PhotonlabError

        raise PhotonlabError(f"{len(failures)} figure(s) failed: "
                             + "; ".join(f"{k}: {v}" for k, v in failures.items()))
    return 0


def _cmd_slides(args):
    from .deck import build_deck

    written = build_deck(source=args.source, figures=args.figures, out=args.out,
                         make_missing=args.make_missing, formats=args.format)
    for path in written:
        print(f"wrote {path}")
    return 0
