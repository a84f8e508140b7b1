"""Build the Blender add-on's zip: ``python clients/blender/build_addon.py [OUT.zip]``
(default camlight_live.zip here), to install through Blender's Preferences > Add-ons >
Install. The zip holds the package folder camlight_live/ as Blender expects it."""

from __future__ import annotations

import sys
import zipfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
PACKAGE = HERE / "camlight_live"


def build(out: Path) -> Path:
    """Write the add-on zip to `out`; returns `out`."""
    out = Path(out)
    tmp = out.with_name(out.name + ".tmp")
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
        for path in sorted(PACKAGE.rglob("*.py")):
            z.write(path, path.relative_to(HERE).as_posix())
    tmp.replace(out)
    return out


if __name__ == "__main__":
    print(build(Path(sys.argv[1]) if len(sys.argv) > 1 else HERE / "camlight_live.zip"))
