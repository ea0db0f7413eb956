"""The one exception type for problems the user can fix (bad file, bad option)."""


class ShadeError(ValueError):
    """A user error: the message says what is wrong and what to do; no traceback is shown."""
