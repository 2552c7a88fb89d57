"""The one base class for mistakes a user can fix (a bad file, name or value).

The CLI prints these as one line and exits 2, instead of a traceback.
"""


class UserError(ValueError):
    """Something the user asked for cannot be done as asked; the text says why and what to fix."""
