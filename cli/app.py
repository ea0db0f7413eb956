"""What every command of the `shade` application shares: the group class that turns every error
into one `Error: ...` line and its exit code, SIGTERM as an exception, the version, and the
check that no output overwrites an input or another output. Imports no command."""
from __future__ import annotations

import functools
import gc
import os
import sys
from importlib import metadata

import click

from .params import printable


class Terminated(BaseException):
    """SIGTERM, raised by main()'s handler so that cleanup (temporary files, pool workers, the batch
    manifest) runs as it does for Ctrl-C; not an Exception, so no `except Exception` swallows it."""


# The garbage collector and a process's start: importing numba, numpy and the command line makes
# about a million objects, and each full collection on the way walks all of them (about 0.2 s of a
# `shade render`), and so does the collection at exit (another 0.2 s). So main() pauses the
# collector; a command resumes it once its options are parsed and the renderer (numba) is imported
# (ShadeGroup.resolve_command, imports_done), with what exists then frozen (gc.freeze: never
# walked again; it lives until exit anyway), so later collections are cheap; and at exit
# everything is frozen, left to the operating system.
_GC_PAUSED = False
NO_RENDERER = ("info",)  # the commands that draw nothing: the renderer is not imported before they run


def pause_gc() -> None:
    """main(): no collections while the modules load (see above)."""
    global _GC_PAUSED
    if gc.isenabled():
        gc.disable()
        _GC_PAUSED = True


def imports_done() -> None:
    """A command's heavy modules are loaded: freeze what exists and collect again from here on
    (only when main() paused the collector; tests and library callers keep theirs as it is)."""
    global _GC_PAUSED
    if _GC_PAUSED:
        _GC_PAUSED = False
        gc.freeze()
        gc.enable()


class ShadeGroup(click.Group):
    """Every error is one `Error: ...` line on stderr: exit 2 for usage, 1 for failures."""

    def resolve_command(self, ctx, args):
        name, command, args = super().resolve_command(ctx, args)
        if command is not None and not getattr(command, "_resumes_gc", False):
            callback = command.callback  # once its options are parsed (--help never gets here):

            @functools.wraps(callback)
            def run(*a, **k):
                if _GC_PAUSED and name not in NO_RENDERER:
                    import shade.render  # noqa: F401  (numba, numpy: what every other command draws with)
                imports_done()
                return callback(*a, **k)

            command.callback, command._resumes_gc = run, True
        return name, command, args

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        try:
            return super().main(args, prog_name, complete_var, standalone_mode=False, **extra) or 0
        except click.exceptions.NoArgsIsHelpError as exc:
            click.echo(exc.ctx.get_help() if exc.ctx else str(exc))
            code = 2
        except click.UsageError as exc:
            hint = f" (see '{exc.ctx.command_path} --help')" if exc.ctx else ""
            click.echo(f"Error: {printable(exc.format_message())}{hint}", err=True)
            code = exc.exit_code
        except click.ClickException as exc:
            click.echo(f"Error: {printable(exc.format_message())}", err=True)
            code = exc.exit_code
        except click.exceptions.Exit as exc:
            code = exc.exit_code
        except (click.Abort, KeyboardInterrupt):
            click.echo("Error: interrupted", err=True)
            code = 130
        except MemoryError as exc:
            why = f" ({printable(exc)})" if str(exc) else ""
            click.echo(f"Error: out of memory{why}: try a smaller --size, fewer --ssaa samples or a smaller mesh",
                       err=True)
            code = 1
        except Terminated:  # SIGTERM (see main()): cleaned up as for Ctrl-C
            click.echo("Error: terminated", err=True)
            code = 143
        except Exception as exc:
            from shade.errors import ShadeError

            if isinstance(exc, ShadeError):
                click.echo(f"Error: {printable(exc)}", err=True)
            elif os.environ.get("SHADE_TRACEBACK") == "1":
                raise  # for developers: the traceback
            else:  # a bug: still one line, never a traceback in front of a user
                text = str(exc).splitlines()[0][:300] if str(exc).strip() else ""
                click.echo(f"Error: internal error: {printable(type(exc).__name__)}{': ' if text else ''}"
                           f"{printable(text)} (a bug in shade: please report it with the command and the file; "
                           "SHADE_TRACEBACK=1 shows the traceback)", err=True)
            code = 1
        if standalone_mode:
            sys.exit(code)
        return code


def version() -> str:
    try:
        return metadata.version("shade")
    except metadata.PackageNotFoundError:
        return "unknown"


def check_output(mesh, output):
    """Refuse, before any work, an output that is the input or lies in a missing folder."""
    check_outputs([("the input mesh", mesh)], [("output", output, "-o")])


def check_outputs(inputs, outputs):
    """Refuse, before any work, an output that is an input (exit 1) or another output (exit 2), as
    resolved paths (symlinks, ./ and hard links count), or that lies in a missing folder.
    inputs: (what, path or None) pairs; outputs: (label, path, flag) triples, in order."""
    from shade.errors import ShadeError

    written = []
    for label, path, flag in outputs:
        for what, source in inputs:
            if source is not None and same_file(source, path):
                raise ShadeError(f"{label} {path} is {what}; choose another {flag}")
        if any(same_file(path, other) for other in written):
            raise click.UsageError(f"{label} {path} would overwrite another output; choose another name")
        written.append(path)
        folder = os.path.dirname(os.path.abspath(path))
        if not os.path.isdir(folder):
            raise ShadeError(f"output folder does not exist: {folder}")


def same_file(a, b) -> bool:
    """Whether paths a and b name one file (resolved, or the same inode)."""
    if os.path.normcase(os.path.realpath(a)) == os.path.normcase(os.path.realpath(b)):
        return True
    try:
        return os.path.samefile(a, b)  # hard links, and names that differ only in case where that is one file
    except (OSError, ValueError):
        return False


def on_sigterm(signum, frame):
    """main()'s SIGTERM handler: raise into the running code, so its cleanup runs."""
    raise Terminated
