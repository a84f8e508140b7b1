"""The one table from the library's parameter names to the command line's flags.

The core names the parameter at fault in its errors (`CamlightError.param`:
``smooth_half_life_s: expected a half-life >= 0 seconds, got -1``); `cli.main` prints the flag
that sets it in that place (``--smooth: ...``), through `named`. A name a command has no flag
for (or whose flag the command lacks) keeps the library's wording.
"""

from __future__ import annotations

import argparse

from ..errors import CamlightError

__all__ = ["COMMAND_FLAGS", "FLAGS", "command_options", "named"]

#: library parameter (or field) name -> the flag that sets it, in every command that has it;
#: a tuple of names is one flag given as "AxB" (--size WxH)
FLAGS: dict[str | tuple[str, ...], str] = {
    "smooth_half_life_s": "--smooth",   # live.LiveOptions
    "every": "--every",
    "write_hz": "--write-hz",
    "out_dir": "--out",                 # live.LiveOptions, run_live, io.make_out_folder
    "out": "--out",                     # export.formats (an export's file or folder)
    "size": "--size",                   # export.formats
    "spec": "--source",                 # sources.open_source
    "fps": "--fps",                     # sources.check_fps
    "fov": "--fov",                     # camera.parse_fov
    "camera_file": "--camera",          # Camera.check_frames, sources.SourceOptions
    "distortion": "--camera",           # Camera (a CAMERA.json's coefficients)
    "board": "--board",                 # calibration.parse_board
    "square": "--square",               # calibration.parse_square
    "extrapolation": "--extrapolation",  # extrapolation.parse_extrapolation, Settings
    "room": "--room",                   # Settings.room, room.fill.RoomMapFill
    "angular_size": "--angular-size",   # Settings, filtering.exact.ExactFilter
    "engine": "--for",                  # engines
    "fmt": "--format",
    "levels": "--levels",               # export.ggx_mips
    "samples": "--samples",             # render.gl.Renderer
    "jpeg_quality": "--jpeg-quality",   # export.ultrahdr
    ("width", "height"): "--size",
    "preview": "--preview",             # render.window.PreviewWindow
    "ev": "--ev",                       # merge.parse_ev
    "scheduler": "--scheduler",         # batch.engine
    "bracket": "--bracket",             # room.capture.parse_bracket, SweepBracket
    "highlights": "--highlights",       # room.evaluation.evaluate_sweep
    "camera_effects": "--camera-effects",  # capture.CameraEffects.parse
}

#: where a command's flag for a name differs from FLAGS
COMMAND_FLAGS: dict[str, dict[str | tuple[str, ...], str]] = {
    "live": {"ev": "--bracket", "frame_linear": "--register"},   # bracketing, room.register
    "convert": {"frame_linear": "--register"},
    "eval": {"ev": "--bracket"},
    "batch": {"folder": "--out"},
    "calibrate-camera": {"model": "--model", "marker": "--marker",     # calibration
                         "dictionary": "--dictionary"},
}


def command_options(parser: argparse.ArgumentParser, command: str) -> set[str]:
    """Every option string of `command` (with those of its own subcommands: batch's)."""
    def collect(p: argparse.ArgumentParser) -> set[str]:
        found = set(p._option_string_actions)
        for action in p._actions:
            if isinstance(action, argparse._SubParsersAction):
                for sub in action.choices.values():
                    found |= collect(sub)
        return found
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction) and command in action.choices:
            return collect(action.choices[command])
    return set()


def named(exc: CamlightError, parser: argparse.ArgumentParser, command: str) -> str:
    """`exc`'s message as `command` says it: each parameter at fault named by its flag
    (``--out /x: permission denied``), or ``str(exc)`` where one has no flag in `command`."""
    pairs = exc.params
    if not pairs:
        return str(exc)
    table = {**FLAGS, **COMMAND_FLAGS.get(command, {})}
    options = command_options(parser, command)
    names = tuple(name for name, _ in pairs)
    joint = table.get(names) if len(names) > 1 else None
    if joint in options:
        values = [v for _, v in pairs]
        shown = "" if None in values else " " + "x".join(str(v) for v in values)
        return f"{joint}{shown}: {exc.message}"
    flags = [table.get(name) for name in names]
    if any(f not in options for f in flags):
        return str(exc)
    head = " ".join(f if v is None else f"{f} {v}" for f, (_, v) in zip(flags, pairs))
    return f"{head}: {exc.message}"
