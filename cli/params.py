"""click parameter types for the lecture's notation: vectors x,y,z, colours, sizes, light specs."""
from __future__ import annotations

import math

import click

from shade.options import MAX_SIDE


def printable(text) -> str:
    """`text` with every character that is not printable (newlines, ESC and the other C0 and C1
    controls, DEL, bidirectional overrides) written as a Python escape such as \\n or \\x1b: how
    every message that may quote a file (a name inside a mesh, a PNG's record, a file name) is
    printed, so that it stays one line and cannot drive the terminal."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in str(text))


def _numbers(text: str, what: str, count: tuple[int, ...]) -> tuple[float, ...]:
    if isinstance(text, (int, float)) and not isinstance(text, bool):  # a number from a scene file
        text = repr(float(text))
    parts = text.split(",")
    if len(parts) not in count:
        want = " or ".join(str(c) for c in count)
        raise ValueError(f"{what} needs {want} comma-separated numbers, got {text!r}")
    values = []
    for i, p in enumerate(parts):
        try:
            v = float(p)
        except ValueError:
            raise ValueError(f"{what}: part {i + 1} ({p.strip()!r}) of {text!r} is not a number") from None
        if not math.isfinite(v):
            raise ValueError(f"{what}: part {i + 1} of {text!r} is not finite")
        values.append(v)
    return tuple(values)


class Number(click.ParamType):
    """A finite float, optionally bounded: Number(low, high, low_open, high_open)."""

    name = "number"

    def __init__(self, low=None, high=None, low_open=False, high_open=False):
        self.low, self.high, self.low_open, self.high_open = low, high, low_open, high_open

    def convert(self, value, param, ctx):
        if isinstance(value, float):
            v = value
        else:
            try:
                v = float(value)
            except ValueError:
                self.fail(f"{value!r} is not a number", param, ctx)
        if not math.isfinite(v):
            self.fail(f"{value!r} is not a finite number", param, ctx)
        lo, hi = self.low, self.high
        if (lo is not None and (v < lo or (self.low_open and v == lo))) or \
                (hi is not None and (v > hi or (self.high_open and v == hi))):
            left = "(" if self.low_open else "["
            right = ")" if self.high_open else "]"
            span = f"{left}{'-inf' if lo is None else f'{lo:g}'}, {'inf' if hi is None else f'{hi:g}'}{right}"
            self.fail(f"{value} is not in {span}", param, ctx)
        return v


class Vec3(click.ParamType):
    """x,y,z"""

    name = "x,y,z"

    def convert(self, value, param, ctx):
        if isinstance(value, (tuple, list)):  # already converted, or read back from JSON (--from)
            return tuple(tuple(v) if isinstance(v, list) else v for v in value)
        try:
            return _numbers(value, "vector", (3,))
        except ValueError as exc:
            self.fail(str(exc), param, ctx)


class Color(click.ParamType):
    """r,g,b or one number for grey; each in [0, high]."""

    name = "r,g,b"

    def __init__(self, high=None):
        self.high = high

    def convert(self, value, param, ctx):
        if isinstance(value, (tuple, list)):  # already converted, or read back from JSON (--from)
            return tuple(tuple(v) if isinstance(v, list) else v for v in value)
        try:
            v = _numbers(value, "colour", (1, 3))
        except ValueError as exc:
            self.fail(str(exc), param, ctx)
        if any(c < 0 for c in v):
            self.fail(f"values must not be negative, got {value!r}", param, ctx)
        if self.high is not None and any(c > self.high for c in v):
            self.fail(f"values must not exceed {self.high:g}, got {value!r}", param, ctx)
        return v * 3 if len(v) == 1 else v


class Atten(Vec3):
    """a0,a1,a2 >= 0, not all zero."""

    name = "a0,a1,a2"

    def convert(self, value, param, ctx):
        v = super().convert(value, param, ctx)
        if any(c < 0 for c in v) or not any(v):
            self.fail(f"a0,a1,a2 must be >= 0 and not all zero, got {value!r}", param, ctx)
        return v


class Size(click.ParamType):
    """WxH in pixels."""

    name = "WxH"

    def get_metavar(self, param, ctx=None):
        return "WxH"

    def convert(self, value, param, ctx):
        try:
            if isinstance(value, (tuple, list)):  # already converted, or from a scene file or a PNG (--from)
                if len(value) != 2 or not all(isinstance(v, int) and not isinstance(v, bool) for v in value):
                    raise ValueError
                W, H = value
            else:
                parts = value.lower().split("x")
                if len(parts) != 2:
                    raise ValueError
                W, H = int(parts[0]), int(parts[1])
        except (ValueError, AttributeError):  # also a number of more digits than int() takes
            self.fail(f"{value!r} is not WIDTHxHEIGHT, e.g. 800x600", param, ctx)
        if W <= 0 or H <= 0:
            self.fail(f"width and height must be positive, got {value!r}", param, ctx)
        if max(W, H) > MAX_SIDE:
            self.fail(f"a side may be at most {MAX_SIDE} pixels (what PNG and Pillow can store), got {value!r}",
                      param, ctx)
        return W, H


class LightSpec(click.ParamType):
    """point:x,y,z[:r,g,b] | dir:dx,dy,dz[:r,g,b] | spot:x,y,z:dx,dy,dz:cutoff[:exponent[:r,g,b]] | headlight[:r,g,b]
    as a PointLight, DirectionalLight, SpotLight or Headlight: every light type of
    shade.lighting.LIGHT_TYPES, read as its class declares (its attenuation, --atten, is set
    where the options are made: shade.options.Options.from_record)."""

    name = "KIND:..."

    def convert(self, value, param, ctx):
        if not isinstance(value, str):  # already a light (a scene file's, a default), or a recorded spec
            from shade.errors import ShadeError
            from shade.options import light_from_record

            try:
                return light_from_record(value)
            except ShadeError as exc:
                self.fail(str(exc), param, ctx)
        from shade.options import light_from_record

        return light_from_record(self._spec(value, param, ctx))

    def _spec(self, value, param, ctx):
        """The recorded form (shade.options.light_record) of a light's text: kind:a:b... with the
        parts its class names (shade.lighting.LIGHT_TYPES: text, required, fields), each parsed as
        what it is; then the fields' checks (numbers first, then directions); then the colours."""
        from shade.lighting import COLOUR, DIRECTION, LIGHT_TYPES, NUMBER, light_forms

        kind, _, rest = value.partition(":")
        parts = rest.split(":") if rest else []
        cls = LIGHT_TYPES.get(kind)
        if cls is None or not cls.required <= len(parts) <= len(cls.text):
            self.fail(f"{value!r} is not a light; use {light_forms()}", param, ctx)
        fields = {name: cls.fields[name] for name in cls.text}
        given = dict(zip(cls.text, parts))
        got = {name: f.default for name, f in fields.items() if name not in given}
        try:
            for name, part in given.items():
                if fields[name].what != COLOUR:
                    got[name] = _part(part, fields[name])
            for what in (NUMBER, DIRECTION):
                for name, f in fields.items():
                    problem = f.problem(got[name]) if f.what == what else None
                    if problem:
                        raise ValueError(problem)
            for name, part in given.items():
                if fields[name].what == COLOUR:
                    got[name] = _part(part, fields[name])
        except ValueError as exc:
            self.fail(f"{exc} (in {value!r})", param, ctx)
        return (kind,) + tuple(None if name is None else got[name] for name in cls.record)


def _part(text, field):
    """One part of a --light text, parsed as what `field` (shade.lighting.LightField) is."""
    from shade.lighting import COLOUR, NUMBER

    if field.what == NUMBER:
        return _numbers(text, field.label, (1,))[0]
    if field.what == COLOUR:
        return _grey(_numbers(text, field.label, (1, 3)))
    return _numbers(text, field.label, (3,))  # a vector, a direction


def _grey(c):
    if any(v < 0 for v in c):
        raise ValueError("light colour must not be negative")
    return c * 3 if len(c) == 1 else c


class AuxList(click.ParamType):
    """normals,faceid (either or both)."""

    name = "normals,faceid"

    def get_metavar(self, param, ctx=None):
        return "[normals|faceid],..."

    def convert(self, value, param, ctx):
        if isinstance(value, (tuple, list)):  # already converted, or read back from JSON (--from)
            return tuple(tuple(v) if isinstance(v, list) else v for v in value)
        parts = tuple(p.strip() for p in value.split(",") if p.strip())
        for p in parts:
            if p not in ("normals", "faceid"):
                self.fail(f"{p!r} is not an auxiliary buffer; choose normals, faceid or both", param, ctx)
        return parts
