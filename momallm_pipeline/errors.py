"""Errors caused by the user's input (a config value, a scene file, an episode file).

Raise a subclass of :class:`UserError` with a one-line message that names what was wrong
and where; the CLI prints it as ``momallm: error: ...`` instead of a traceback.
"""


class UserError(ValueError):
    """Bad input from the user, reported in one line."""
