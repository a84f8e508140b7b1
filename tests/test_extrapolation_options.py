"""A fill's options live on the fill: `Extrapolation(mode, options)` carries them, the fill the
mode names declares, checks and reads them, and no fill takes another's (architecture issue
#27: the spec once carried the constant colour and the prior's model for every fill)."""

from __future__ import annotations

import dataclasses
import pickle

import numpy as np
import pytest

from camlight.errors import UsageError
from camlight.extrapolation import (FILLS, ConstantFill, Extrapolation, Fill, FillOption,
                                    FillOptions, LightingPrior, PriorFill, parse_extrapolation,
                                    register_fill)
from camlight.pipeline import Settings


def _check_gain(value):
    gain = float(value)
    if not gain > 0:
        raise UsageError(f"gain must be > 0, got {value!r}")
    return gain


class _GainFill(Fill):
    """X = gain times the seen mean: a fill with an option of its own, and a parameter."""

    name = "test-gain"
    parameter = "K"
    options = (FillOption("gain", 1.0, _check_gain),)

    def __init__(self, gain=1.0):
        self.gain = gain

    @classmethod
    def parse_parameter(cls, text):
        return {"gain": text}

    @classmethod
    def format_parameter(cls, options):
        return f"{options['gain']:g}"

    def values(self, seen, filtered):
        x = (self.gain * seen.mean).astype(np.float32)
        return x, x


@pytest.fixture
def gain_fill():
    register_fill(_GainFill)
    try:
        yield _GainFill
    finally:
        FILLS.pop("test-gain")


def test_the_spec_is_a_mode_and_options_only():
    """No fill's parameter is a field of the general spec (it was: rgb, prior)."""
    names = [f.name for f in dataclasses.fields(Extrapolation)]
    assert names == ["mode", "options", "glossy_exponent"]
    for attribute in ("rgb", "prior"):
        assert not hasattr(Extrapolation(), attribute)
        assert not hasattr(Extrapolation("constant"), attribute)


def test_a_registered_fill_with_its_own_option_round_trips(gain_fill):
    ext = parse_extrapolation("test-gain:2.5")
    assert ext.mode == "test-gain" and ext.options == {"gain": 2.5}
    assert str(ext) == "test-gain:2.5"
    assert parse_extrapolation(str(ext)) == ext == Extrapolation("test-gain", {"gain": "2.5"})
    fill = ext.fill()
    assert isinstance(fill, _GainFill) and fill.gain == 2.5
    assert Extrapolation("test-gain").options == {"gain": 1.0}  # the fill's own default
    assert str(Extrapolation("test-gain")) == "test-gain:1"
    assert Settings(extrapolation="test-gain:3").to_dict()["extrapolation"] == "test-gain:3"
    assert ext.with_options(gain=4).fill().gain == 4.0 and ext.options["gain"] == 2.5
    with pytest.raises(UsageError, match="gain must be > 0"):
        parse_extrapolation("test-gain:-1")


def test_a_fill_refuses_the_options_of_another(gain_fill):
    with pytest.raises(UsageError, match="fill 'test-gain' takes no option 'rgb'; it takes 'gain'"):
        Extrapolation("test-gain", {"rgb": (0.5, 0.5, 0.5)})
    with pytest.raises(UsageError, match="fill 'constant' takes no option 'gain'; it takes 'rgb'"):
        Extrapolation("constant", {"gain": 2.0})
    # the constant colour is unknown to prior, and the prior's model to constant
    with pytest.raises(UsageError, match="fill 'prior' takes no option 'rgb'; it takes 'prior'"):
        Extrapolation("prior", {"rgb": (0.5, 0.5, 0.5)})
    with pytest.raises(UsageError, match="fill 'constant' takes no option 'prior'"):
        Extrapolation("constant", {"prior": None})
    for mode in ("average", "border", "elevation"):
        with pytest.raises(UsageError, match=f"fill '{mode}' takes no option 'rgb'; it takes none"):
            Extrapolation(mode, {"rgb": (0.5, 0.5, 0.5)})
    # a mode switched keeps no other fill's options
    with pytest.raises(UsageError, match="takes no option 'rgb'"):
        dataclasses.replace(parse_extrapolation("constant:0.5"), mode="average")
    with pytest.raises(UsageError, match="must be a mapping"):
        Extrapolation("constant", (0.5, 0.5, 0.5))
    with pytest.raises(UsageError, match="takes no option 'gain'"):
        ConstantFill.from_options({"gain": 1.0})


def test_the_constant_fill_checks_and_reads_its_colour():
    ext = parse_extrapolation("constant:0.5")
    assert ext.options["rgb"] == (0.5, 0.5, 0.5) and str(ext) == "constant:0.5,0.5,0.5"
    assert str(Extrapolation("constant")) == "constant:0.18,0.18,0.18"
    assert str(parse_extrapolation("constant:0.1,2,3e3")) == "constant:0.1,2,3000"
    np.testing.assert_array_equal(ext.fill().rgb, np.float32([0.5, 0.5, 0.5]))
    # the message of a bad colour, word for word as before options
    message = "constant colour must be three values from 0 to 1e+30, got (1, 2)"
    with pytest.raises(UsageError) as err:
        Extrapolation("constant", {"rgb": (1, 2)})
    assert str(err.value) == message
    with pytest.raises(UsageError, match=r"got \(3e\+38, 3e\+38, 3e\+38\)"):
        parse_extrapolation("constant:3e38")
    with pytest.raises(UsageError, match="three values"):
        ConstantFill((0.1, float("nan"), 0.2))
    with pytest.raises(TypeError):  # the options are immutable
        ext.options["rgb"] = (1.0, 1.0, 1.0)


def test_the_prior_model_is_the_prior_fills_and_outside_equality():
    model = LightingPrior.shipped()
    ext = Extrapolation("prior", {"prior": model})
    assert ext == Extrapolation("prior") and hash(ext) == hash(Extrapolation("prior"))
    assert "LightingPrior" not in repr(ext) and str(ext) == "prior"
    fill = ext.fill()
    assert isinstance(fill, PriorFill) and fill.prior is model
    assert Extrapolation("prior").fill().prior is None  # the shipped one, loaded when used
    assert Extrapolation().with_options(prior=model).options["prior"] is model
    with pytest.raises(UsageError, match="prior: expected a camlight.LightingPrior"):
        Extrapolation("prior", {"prior": "lighting_prior.npz"})
    again = pickle.loads(pickle.dumps(ext))
    assert again == ext and isinstance(again.options["prior"], LightingPrior)


def test_fill_options_compare_by_their_shown_values():
    a = FillOptions({"rgb": (1.0, 1.0, 1.0), "model": object()}, hidden=("model",))
    b = FillOptions({"rgb": (1.0, 1.0, 1.0), "model": None}, hidden=("model",))
    assert a == b and hash(a) == hash(b) and repr(a) == "FillOptions(rgb=(1.0, 1.0, 1.0))"
    assert a != FillOptions({"rgb": (0.0, 0.0, 0.0), "model": None}, hidden=("model",))
    assert dict(a) == {"rgb": (1.0, 1.0, 1.0), "model": a["model"]}


def test_the_room_is_the_room_fills_one_option():
    """A room is chosen one way: the room fill's own option, kept out of the spec's equality,
    hash and repr as the prior's model is; a spec without its room makes no fill."""
    from camlight.camera import Camera
    from camlight.errors import InputError
    from camlight.room.fill import RoomMapFill
    from camlight.room.roommap import RoomMap

    assert FILLS["room"] is RoomMapFill
    with pytest.raises(InputError, match="needs a room map"):
        Extrapolation("room").fill()
    with pytest.raises(UsageError, match="fill 'room' takes no option 'rgb'; it takes 'room'"):
        Extrapolation("room", {"rgb": (0.5, 0.5, 0.5)})
    with pytest.raises(UsageError, match="room: expected a camlight.RoomMap, got str"):
        Extrapolation("room", {"room": "ROOM.exr"})
    cam = Camera.from_degrees(64, 48, 62, 48)
    rooms = [RoomMap(np.full((8, 16, 3), v, np.float32), np.ones((8, 16), np.float32), cam)
             for v in (0.2, 0.7)]
    a, b = (Extrapolation("room", {"room": r}) for r in rooms)
    assert a.options["room"] is rooms[0] and a.fill().room is rooms[0]
    assert a == b and hash(a) == hash(b) and repr(a) == repr(b) and str(a) == "room"
    assert "RoomMap" not in repr(a) and a != Extrapolation("prior")
