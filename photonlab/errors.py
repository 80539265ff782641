"""The errors photonlab raises for bad input.

Each names what is wrong and how to fix it; the command line prints the message alone,
never a traceback.
"""


class PhotonlabError(Exception):
    """Base class of every error that is the user's input, not a bug in photonlab."""


class SceneError(PhotonlabError, ValueError):
    """A scene file or scene description is malformed."""


class StageError(PhotonlabError, ValueError):
    """A (replacement) pipeline stage has the wrong signature or returned bad values."""


class OptionError(PhotonlabError, ValueError):
    """A command-line option or function argument is out of range."""
