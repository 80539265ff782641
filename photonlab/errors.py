"""The errors photonlab raises for bad input.

Each names what is wrong and how to fix it; the command line prints the message alone,
never a traceback.
"""

import difflib


class PhotonlabError(Exception):
    """Base class of every error that is the user's input, not a bug in photonlab."""


class SceneError(PhotonlabError, ValueError):
    """A scene file or scene description is malformed."""


class StageError(PhotonlabError, ValueError):
    """A (replacement) pipeline stage has the wrong signature or returned bad values."""


class OptionError(PhotonlabError, ValueError):
    """A command-line option or function argument is out of range."""


def did_you_mean(word, choices):
    """``"; did you mean 'x'?"`` for the choice closest to ``word``, or ``""``."""
    close = difflib.get_close_matches(str(word), [str(c) for c in choices], n=1, cutoff=0.6)
    return f"; did you mean {close[0]!r}?" if close else ""
