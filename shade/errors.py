"""The one exception type for problems the user can fix (bad file, bad option)."""


class ShadeError(ValueError):
    """A user error: the message says what is wrong and what to do; no traceback is shown."""


class Terminated(BaseException):
    """SIGTERM, raised by the CLI's handler so that cleanup (temporary files, pool workers, the
    batch manifest) runs as it does for Ctrl-C; not an Exception, so no `except Exception` eats it."""
