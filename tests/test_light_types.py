"""The light types' one registry (shade.lighting.LIGHT_TYPES): --light's text, the recorded spec,
a scene's [[lights]] tables and the command line shade info prints are read and written from what
each light class declares, so a new light type is registered in shade/lighting.py alone (its
physics aside: pack_lights and the kernel)."""
import json
from dataclasses import dataclass
from typing import ClassVar

import click
import pytest

import shade
from shade import lighting
from shade.lighting import DIRECTION, IL, LIGHT_TYPES, NUMBER, VECTOR, LightField, light_forms
from shade.options import Options, light_from_record, light_record
from shade.scene import load_scene
from shade_cli import records
from shade_cli.main import cli
from shade_cli.params import LightSpec


@dataclass(frozen=True)
class RingLight:
    """A light type this test makes up; nothing outside it knows of it."""

    position: tuple = (0.0, 0.0, 0.0)
    axis: tuple = (0.0, 0.0, 1.0)
    radius: float = 1.0
    Il: tuple = (1.0, 1.0, 1.0)

    kind: ClassVar[str] = "ring"
    record: ClassVar[tuple] = ("position", "Il", "axis", "radius")
    text: ClassVar[tuple] = ("position", "axis", "radius", "Il")
    required: ClassVar[int] = 2
    fields: ClassVar[dict] = {
        "position": LightField(VECTOR, "ring position", "x,y,z"),
        "axis": LightField(DIRECTION, "ring axis", "ax,ay,az", bad="ring axis must not be 0,0,0"),
        "radius": LightField(NUMBER, "ring radius", "radius", default=1.0, ok=lambda r: r > 0,
                             bad="ring radius must be > 0, got {value:g}"),
        "Il": IL}
    note: ClassVar[str] = "a ring of light"


@pytest.fixture
def ring(monkeypatch):
    monkeypatch.setitem(LIGHT_TYPES, "ring", RingLight)
    return RingLight((1.0, 2.0, 3.0), (0.0, 0.0, 2.0), 0.5, (0.25, 0.25, 0.25))


def parse(text):
    return LightSpec().convert(text, None, None)


def refused(text):
    with pytest.raises(click.BadParameter) as e:
        parse(text)
    return e.value.message


def test_a_registered_light_type_is_read_from_its_text(ring):
    assert parse("ring:1,2,3:0,0,2:0.5:0.25") == ring
    assert parse("ring:1,2,3:0,0,1") == RingLight((1.0, 2.0, 3.0), (0.0, 0.0, 1.0))  # the optional parts' defaults
    assert refused("ring:1,2,3:0,0,0") == "ring axis must not be 0,0,0 (in 'ring:1,2,3:0,0,0')"
    assert refused("ring:1,2,3:0,0,1:-1") == "ring radius must be > 0, got -1 (in 'ring:1,2,3:0,0,1:-1')"
    assert refused("ring:1,2:0,0,1").startswith("ring position needs 3 comma-separated numbers")
    assert refused("ring:1,2,3:0,0,1:1:-1") == "light colour must not be negative (in 'ring:1,2,3:0,0,1:1:-1')"
    assert refused("ring:1,2,3") == ("'ring:1,2,3' is not a light; use point:x,y,z[:r,g,b], dir:dx,dy,dz[:r,g,b], "
                                     "spot:x,y,z:dx,dy,dz:cutoff[:exponent[:r,g,b]], headlight[:r,g,b] or "
                                     "ring:x,y,z:ax,ay,az[:radius[:r,g,b]]")


def test_a_registered_light_type_round_trips_through_the_record_and_the_command_line(ring):
    spec = light_record(ring)
    assert spec == ["ring", [1.0, 2.0, 3.0], [0.25, 0.25, 0.25], [0.0, 0.0, 2.0], 0.5]
    assert light_from_record(json.loads(json.dumps(spec))) == ring
    text = records.cli_value("lights", spec)
    assert text == records.cli_value("lights", ring) == "ring:1,2,3:0,0,2:0.5:0.25,0.25,0.25"
    assert parse(text) == ring
    with pytest.raises(ValueError, match="is not a light as shade records one"):
        records.cli_value("lights", spec[:-1])
    # a PNG's record, read back as the render command's options (--from, shade info)
    o = Options(lights=[ring, shade.Headlight()])
    assert o.record()["lights"] == [spec, ["headlight", None, [1.0, 1.0, 1.0]]]
    assert Options.from_record(o.record()).lights == o.lights
    assert records.typed(cli.commands["render"], {"lights": o.record()["lights"]}, "x") == {"lights": o.lights}


def test_a_registered_light_type_is_read_from_a_scene_table(ring, tmp_path):
    scene = tmp_path / "s.toml"
    scene.write_text('[[lights]]\nkind = "ring"\nposition = [1, 2, 3]\naxis = [0, 0, 2]\nradius = 0.5\nIl = 0.25\n'
                     '[[lights]]\nkind = "ring"\nposition = 1\naxis = [0, 1, 0]\n[[meshes]]\nshape = "cube"\n')
    assert load_scene(scene).options["lights"] == [ring, RingLight((1.0, 1.0, 1.0), (0.0, 1.0, 0.0))]
    scene.write_text('[[lights]]\nkind = "ring"\nradius = 2\n[[meshes]]\nshape = "cube"\n')
    with pytest.raises(shade.ShadeError, match=r"\[\[lights\]\] 1 position must be one number or 3 numbers, got None"):
        load_scene(scene)
    for table, message in [('kind = "lamp"', "kind must be point, dir, spot, headlight or ring, got 'lamp'"),
                           ('kind = "ring"\nwidth = 2', "unknown key 'width'; use kind, position, direction, axis, "
                                                        "Il, cutoff, exponent, radius")]:
        scene.write_text(f'[[lights]]\n{table}\n[[meshes]]\nshape = "cube"\n')
        with pytest.raises(shade.ShadeError) as e:
            load_scene(scene)
        assert str(e.value) == f"{scene} [[lights]] 1: {message}"


def test_the_four_kinds_are_the_registry_s_and_light_s_help_lists_them():
    assert {kind: cls.__name__ for kind, cls in LIGHT_TYPES.items()} == {
        "point": "PointLight", "dir": "DirectionalLight", "spot": "SpotLight", "headlight": "Headlight"}
    for cls in LIGHT_TYPES.values():  # every field named is described, and a dataclass field
        names = [n for n in cls.record + cls.text if n is not None]
        assert set(names) == set(cls.fields) <= set(cls.__dataclass_fields__) and set(cls.record) - {None} == set(cls.text)
        assert 0 <= cls.required <= len(cls.text)
    assert lighting.light_keys() == ("kind", "position", "direction", "Il", "cutoff", "exponent")
    # --help loads no numpy, so the help is text in cli/options.py: it must say what the registry says
    (light,) = [p for p in cli.commands["render"].params if p.name == "lights"]
    assert light.help == (f"Add a light (repeatable): {light_forms(notes=True)}. "
                          "[default: one white directional light from the camera's upper left]")
