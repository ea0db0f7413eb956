"""Recorded options read back as the render command's: a PNG's record (shade render --from,
shade info) and a scene file's options go through `typed`, the render command's own option
types; `changed` and `command_line` say which differ from the defaults and how to type them.

A PNG is untrusted input: everything printed from it has its control characters escaped
(`shown`) or is quoted for the shell (`quote`). The functions take the render command as an
argument, so this module imports no command.
"""
from __future__ import annotations

import dataclasses
import shlex

import click

from .params import printable as shown


def _num(x) -> str:
    """The shortest text that reads back as the same float (so the re-render is the same)."""
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        raise ValueError(f"{x!r} is not a number")
    try:
        text = repr(float(x))
    except OverflowError:
        raise ValueError(f"{x!r} is not a finite number") from None
    return text[:-2] if text.endswith(".0") else text


def _whole(x) -> str:
    if isinstance(x, bool) or not isinstance(x, int):
        raise ValueError(f"{x!r} is not a whole number")
    return str(x)


def _vec(v) -> str:
    if not isinstance(v, (list, tuple)):
        raise ValueError(f"{v!r} is not a list of numbers")
    return ",".join(_num(x) for x in v)


def cli_value(name: str, value) -> str:
    """A recorded option value (as stored in JSON, or converted) as it is typed on the command line;
    ValueError if it does not have the shape shade records."""
    if isinstance(value, str):
        return value
    if name == "size":
        if not isinstance(value, (list, tuple)) or len(value) != 2:
            raise ValueError(f"{value!r} is not [width, height]")
        return f"{_whole(value[0])}x{_whole(value[1])}"
    if name == "lights":  # one light, or its recorded spec (shade.options.light_record); see params.LightSpec
        if dataclasses.is_dataclass(value) and not isinstance(value, type):  # a light object (a scene file's)
            from shade.options import light_record

            value = light_record(value)
        from shade.lighting import LIGHT_TYPES, NUMBER

        ok = isinstance(value, (list, tuple)) and value and isinstance(value[0], str)
        cls = LIGHT_TYPES.get(value[0]) if ok else None
        slots = dict(zip(cls.record, value[1:])) if cls is not None and len(cls.record) + 1 == len(value) else None
        if slots is None or slots.get(None) is not None:  # no such kind, another length, a value in an empty slot
            raise ValueError(f"{value!r} is not a light as shade records one")
        return ":".join([cls.kind] + [(_num if cls.fields[name].what == NUMBER else _vec)(slots[name])
                                      for name in cls.text])
    if isinstance(value, (list, tuple)):
        return _vec(value)
    return _num(value)


def typed(command, options: dict, where: str, label=None) -> dict:
    """The recorded `options` (JSON values, PARAMETERS only) converted by the option types of
    `command` (the render command)
    exactly as if typed on the command line; None values are left out (the default holds). A
    value of the wrong type, shape or range is a ShadeError naming `where` and the option:
    label(name, flag) (default: "recorded --flag"). A scene file's options go through it too."""
    from shade.errors import ShadeError
    from shade.lighting import check_lights

    ctx = click.Context(command)
    params = {p.name: p for p in command.params}
    out = {}
    for name, value in options.items():
        param = params[name]
        if value is None:
            continue
        flag = max(param.opts, key=len)
        what = f"recorded {flag}" if label is None else label(name, flag)
        try:
            if param.is_flag:
                if not isinstance(value, bool):
                    raise ValueError(f"{value!r} is not true or false")
                raw = value
            elif param.multiple:
                if not isinstance(value, list):
                    raise ValueError(f"{value!r} is not a list")
                if name == "lights":
                    check_lights(len(value))  # before any is converted
                raw = [cli_value(name, v) for v in value]
            else:
                if isinstance(value, bool):
                    raise ValueError(f"{value!r} is not a value of {flag}")
                raw = cli_value(name, value)
            out[name] = param.type_cast_value(ctx, raw)
        except ValueError as exc:
            raise ShadeError(shown(f"{where}: {what}: {str(exc)[:200]}")) from None
        except click.BadParameter as exc:
            raise ShadeError(shown(f"{where}: {what}: {exc.message[:200]}")) from None
    return out


def quote(word: str) -> str:
    """`word` as one shell word: shlex.quote, or $'...' (ANSI-C quoting: bash, zsh, ksh, POSIX
    2024 sh) with \\xHH escapes when it holds characters that are not printable."""
    if word.isprintable():
        return shlex.quote(word)
    out = []
    for c in word:
        if c.isprintable():
            out.append("\\" + c if c in "\\'" else c)
            continue
        try:
            data = c.encode("utf-8", "surrogateescape")  # as os.fsencode names the file
        except UnicodeEncodeError:
            data = c.encode("utf-8", "surrogatepass")
        out.append("".join(f"\\x{b:02x}" for b in data))
    return "$'" + "".join(out) + "'"


def changed(command, options: dict) -> list:
    """(flag, param, value) of every option (converted by `typed`) that differs from its default
    in `command` (the render command)."""
    defaults = command.make_context("render", ["mesh"]).params  # every option at its default, converted
    out = []
    for name, value in sorted(options.items()):
        param = next(p for p in command.params if p.name == name)
        if value is None or value is False or (param.multiple and not value) or _same(value, defaults.get(name)):
            continue
        out.append((max(param.opts, key=len), param, value))
    return out


def command_line(command, meta: dict, options: dict) -> str:
    """`shade render MESH --option value ...` with every option that differs from its default, each
    word quoted for the shell; a MESH starting with '-' goes last, after `--`."""
    words = []
    for flag, param, value in changed(command, options):
        if param.is_flag:
            words.append(flag)
        elif param.multiple:
            for v in value:
                words += [flag, cli_value(param.name, v)]
        else:
            words += [flag, cli_value(param.name, value)]
    if meta.get("scene"):
        words = [f"--scene={meta['scene']}"] + words
    elif meta["mesh"].startswith("-"):
        words += ["--", meta["mesh"]]
    else:
        words = [meta["mesh"]] + words
    return " ".join(["shade", "render"] + [quote(w) for w in words])


def warn_ignored(where: str, ignored: list) -> None:
    """One warning line naming the recorded options that are not render parameters (never used)."""
    if ignored:
        names = ", ".join(shown(k)[:40] for k in ignored[:8]) + (f" and {len(ignored) - 8} more" if len(ignored) > 8
                                                                  else "")
        click.echo(f"warning: {where}: ignored recorded options that are not render parameters: {names}", err=True)


def _same(a, b) -> bool:
    norm = lambda v: [_flat(x) for x in v] if isinstance(v, (list, tuple)) else v  # noqa: E731
    return norm(a) == norm(b)


def _flat(v):
    return list(v) if isinstance(v, (list, tuple)) else v
