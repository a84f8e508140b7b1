"""Training pairs for learned lighting estimators: simulated webcam frames and their exact truth.

For each panorama, `views` random views, seeded (the panorama's own stream of random numbers
comes from the run's seed and the file's content hash, so it does not depend on the order of the
inputs or on which worker runs it). A view draws:

- yaw: the panorama turned about +y by a whole number of columns of the truth grid (exact),
  uniform over the full turn; the room turns, the webcam stays on the display (the project's
  world frame), as in the evaluation protocol;
- pitch and roll of the webcam (Camera orientation), uniform in ``pitch_deg`` / ``roll_deg``;
- the horizontal field of view, uniform in ``fov_x_deg`` (square pixels: the vertical one
  follows from the frame's aspect);
- the exposure key (mean frame luminance), log-uniform in ``key``;
- Gaussian sensor noise, standard deviation uniform in ``noise`` (sRGB-encoded units, added
  before 8-bit quantization).

Each sample (one view) holds, all in the project's world frame and linear units of the frame's
exposure (the panorama's radiance times the view's exposure k, as the evaluation scores them):

- ``frame.png``: the simulated 8-bit sRGB webcam frame (what the camera delivers), H x W RGB;
- ``diffuse.npy``, ``glossy.npy``: float32 (N, N, 3) angular maps, exact (brute-force lobe
  integrals over the truth grid; 0 outside the disk);
- ``alpha.npy``: float32 (N, N), the fraction of each diffuse lobe the camera does not see;
- ``sh.npy``: float32 (9, 3), radiance SH, three.js order;
- ``json``: the view's parameters, the camera, the exposure k, the dominant light (unit
  direction toward it, irradiance rgb) and the panorama it came from.

Storage: WebDataset-style tar shards, one per panorama (``shards/<name>.tar``; samples keyed
``<name>-<view>``, files ``<key>.<field>``), and ``manifest.json`` listing shards, counts and
the spec. Why tar shards and not Parquet: a training loop reads them sequentially with nothing
but the standard library (or the ``webdataset`` package, torchdata, tf.data), the frame stays a
PNG any tool opens, arrays stay .npy, shards are appended and resumed per panorama with atomic
renames, and one shard a panorama makes leave-one-panorama-out splits a matter of choosing
files. Parquet would need pyarrow and buys columnar queries a training loop does not make.
"""

from __future__ import annotations

import io
import json
import math
import os
import tarfile
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Iterator, Sequence

import numpy as np

from ._cache import KeyedCache
from .camera import Camera
from .capture import simulate_webcam
from .envmap import EnvMap, rotation_y
from .errors import InputError, UsageError
from .evaluation import PanoramaTruth, truth_operator
from .filtering.exact import ExactFilter
from .io import atomic_write, content_digest, read_json, write_json
from .lights import dominant_light
from .projections import get_projection
from .sh import sh_project_envmap

__all__ = ["DatasetSpec", "TrainingSet", "read_shard", "view_parameters", "write_manifest",
           "write_panorama_shard", "FORMAT"]

FORMAT = "camlight-pairs/webdataset-1"
#: the fields of a sample, in the order they are written into a shard
FIELDS = ("frame.png", "diffuse.npy", "glossy.npy", "alpha.npy", "sh.npy", "json")
FIELD_DOCS = {
    "frame.png": "uint8 (H, W, 3) sRGB: the simulated webcam frame",
    "diffuse.npy": "float32 (N, N, 3) angular map, world frame, linear x exposure: exact D(n)",
    "glossy.npy": "float32 (N, N, 3) angular map, world frame, linear x exposure: exact Phong "
                  "G(r), exponent glossy_exponent",
    "alpha.npy": "float32 (N, N): unseen fraction of each diffuse lobe",
    "sh.npy": "float32 (9, 3): radiance SH, three.js order, world frame, linear x exposure",
    "json": "view parameters (degrees), camera, exposure k, dominant light, panorama",
}


@dataclass(frozen=True)
class DatasetSpec:
    """What to generate: views per panorama, the ranges they are drawn from, the seed.

    Angles in degrees (as the command line takes them); `key` is the mean frame luminance the
    exposure brings the frame to; `noise` the sensor noise's standard deviation in encoded
    (sRGB, 0..1) units. Each range is (low, high), drawn uniformly (`key` log-uniformly).

    Attributes
    ----------
    views : views per panorama (>= 1).
    seed : the run's seed (with each panorama's content hash it seeds that panorama's views).
    width, height : the webcam frame's size in pixels (>= 8 each).
    fov_x_deg : range of the horizontal field of view, degrees, within (0, 180).
    pitch_deg, roll_deg : ranges of the webcam's pitch and roll, degrees.
    key : range of the exposure key (mean frame luminance), > 0.
    noise : range of the noise's standard deviation, sRGB-encoded units, >= 0.
    output_size : N of the (N, N) angular truth maps.
    glossy_exponent : the Phong exponent of the glossy truth.
    truth_rows : rows of the lat-long grid the truth is integrated over.
    alpha_angular_size : M of the M x M angular map on which alpha is computed.

    Raises
    ------
    UsageError
        On construction, for a value outside the ranges above.
    """

    views: int = 100
    seed: int = 0
    width: int = 320
    height: int = 240
    fov_x_deg: tuple[float, float] = (50.0, 90.0)
    pitch_deg: tuple[float, float] = (-15.0, 15.0)
    roll_deg: tuple[float, float] = (-10.0, 10.0)
    key: tuple[float, float] = (0.09, 0.36)
    noise: tuple[float, float] = (0.0, 0.02)
    output_size: int = 64
    glossy_exponent: float = 32.0
    truth_rows: int = 128
    alpha_angular_size: int = 300

    def __post_init__(self) -> None:
        if self.views < 1:
            raise UsageError(f"views must be >= 1, got {self.views}")
        if self.width < 8 or self.height < 8:
            raise UsageError(f"frames must be at least 8x8, got {self.width}x{self.height}")
        for name in ("fov_x_deg", "pitch_deg", "roll_deg", "key", "noise"):
            lo, hi = getattr(self, name)
            if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
                raise UsageError(f"{name}: expected a range LO,HI with LO <= HI, got {lo},{hi}")
        if not (0 < self.fov_x_deg[0] and self.fov_x_deg[1] < 180):
            raise UsageError(f"fov_x_deg: a pinhole webcam's field of view is in (0, 180) deg, "
                             f"got {self.fov_x_deg}")
        if self.key[0] <= 0 or self.noise[0] < 0:
            raise UsageError("key must be > 0 and noise >= 0")

    def to_dict(self) -> dict:
        """The spec as JSON-ready values (ranges as lists), keyed by field name.

        Returns
        -------
        dict : field name -> value; `from_dict` reads it back.
        """
        return {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(self).items()}

    @classmethod
    def from_dict(cls, d: dict) -> "DatasetSpec":
        """The spec `to_dict` wrote (unknown keys are ignored, missing ones take defaults).

        Parameters
        ----------
        d : field name -> value (lists become tuples).

        Returns
        -------
        DatasetSpec

        Examples
        --------
        >>> spec = DatasetSpec(views=3, fov_x_deg=(60.0, 70.0))
        >>> DatasetSpec.from_dict(spec.to_dict()) == spec
        True
        """
        names = {f.name for f in fields(cls)}
        return cls(**{k: tuple(v) if isinstance(v, list) else v for k, v in d.items()
                      if k in names})


def view_parameters(spec: DatasetSpec, digest: str, truth_width: int) -> list[dict]:
    """The `spec.views` random views of the panorama whose content hash is `digest` (hex).

    Deterministic in (spec.seed, digest): the same panorama gets the same views wherever and
    whenever it is processed. Each view: panorama_yaw_deg (the panorama's turn, a whole
    number `panorama_yaw_columns` of truth-grid columns), the webcam's pitch_deg, roll_deg,
    fov_x_deg, fov_y_deg, key, noise_std, noise_seed.

    Parameters
    ----------
    spec : the ranges and the seed.
    digest : the panorama's content hash, hex (its first 16 digits seed the stream).
    truth_width : columns of the truth grid (the yaw's step is 360 / truth_width degrees).

    Returns
    -------
    list of dict : `spec.views` views, angles in degrees (fov_y_deg follows from fov_x_deg and
        the frame's aspect, square pixels).
    """
    rng = np.random.default_rng(np.random.SeedSequence([int(spec.seed), int(digest[:16], 16)]))
    aspect = spec.height / spec.width
    out = []
    for i in range(spec.views):
        cols = int(rng.integers(0, truth_width))
        fov_x = float(rng.uniform(*spec.fov_x_deg))
        fov_y = math.degrees(2 * math.atan(math.tan(math.radians(fov_x) / 2) * aspect))
        out.append({
            "view": i,
            "panorama_yaw_columns": cols,
            "panorama_yaw_deg": 360.0 * cols / truth_width,
            "pitch_deg": float(rng.uniform(*spec.pitch_deg)),
            "roll_deg": float(rng.uniform(*spec.roll_deg)),
            "fov_x_deg": fov_x,
            "fov_y_deg": fov_y,
            "key": float(math.exp(rng.uniform(math.log(spec.key[0]), math.log(spec.key[1])))),
            "noise_std": float(rng.uniform(*spec.noise)),
            "noise_seed": int(rng.integers(0, 2**63 - 1)),
        })
    return out


# ----------------------------------------------------------------------------------------------
# the unseen fraction of a camera (the exact truth of many turned copies at once:
# evaluation.TruthOperator.maps_many, one panorama size kept at a time)

#: one geometry at a time: bounded memory per worker
_ALPHA: KeyedCache[tuple] = KeyedCache(maxsize=1)


def _alpha(camera, spec: DatasetSpec) -> np.ndarray:
    """The unseen fraction of each diffuse lobe for `camera` (depends on the camera only)."""
    m = int(spec.alpha_angular_size)

    def build() -> tuple:
        dirs, valid = get_projection("angular").pixel_directions(m, m)
        return (ExactFilter(spec.output_size, spec.glossy_exponent, angular_size=m), dirs,
                valid, np.zeros((m, m, 3), np.float32))

    filt, dirs, valid, zeros = _ALPHA.get((m, spec.output_size, spec.glossy_exponent), build)
    _, _, seen = camera.direction_to_pixel(dirs)
    return filt.filter(zeros, (valid & seen).astype(np.float32)).alpha_diffuse


# ----------------------------------------------------------------------------------------------
# one panorama -> one shard


def _npy(array: np.ndarray) -> bytes:
    buf = io.BytesIO()
    np.save(buf, np.ascontiguousarray(array), allow_pickle=False)
    return buf.getvalue()


def _png(rgb8: np.ndarray) -> bytes:
    import cv2
    ok, data = cv2.imencode(".png", np.ascontiguousarray(rgb8[..., ::-1]))
    if not ok:
        raise InputError("the frame could not be encoded as PNG")
    return data.tobytes()


def _safe_key(name: str) -> str:
    """WebDataset splits a file name at its first dot: keys carry no dots (or slashes)."""
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in name)


def _add(tar: tarfile.TarFile, name: str, data: bytes) -> None:
    info = tarfile.TarInfo(name)
    info.size, info.mtime, info.mode = len(data), 0, 0o644  # reproducible shards
    info.uname = info.gname = ""
    tar.addfile(info, io.BytesIO(data))


def write_panorama_shard(path: str | os.PathLike, name: str, spec: DatasetSpec,
                         out_dir: str | os.PathLike, chunk: int = 32) -> dict:
    """Generate the views of one panorama into ``out_dir/shards/<name>.tar`` (atomically).

    Memory: the panorama, its truth-grid copy and `chunk` turned copies. The same shard byte
    for byte on any machine needs OpenCV and BLAS on one thread (a product split over threads
    may sum in another order): `camlight dataset` and `camlight batch dataset` run it inside
    `camlight.threads.one_thread_per_call`.

    Parameters
    ----------
    path : the panorama file (lat-long HDR).
    name : the panorama's name (the shard's and the samples' key, dots and slashes replaced).
    spec : what to generate.
    out_dir : the training set's folder.
    chunk : turned copies whose truth is computed in one product.

    Returns
    -------
    dict : the manifest entry: path (relative to `out_dir`), panorama, digest, samples, bytes,
        sha256 of the shard.

    Raises
    ------
    InputError
        If the panorama cannot be read or the shard cannot be written.
    """
    digest = content_digest(path)
    pano = PanoramaTruth.load(path, spec.truth_rows)
    small = pano.small.data
    shape = pano.small.shape
    truth = truth_operator(shape, spec.output_size, spec.glossy_exponent)
    views = view_parameters(spec, digest, shape[1])
    light = dominant_light(pano.small)
    key = _safe_key(name)
    rel = f"shards/{key}.tar"

    def write(tmp: str) -> None:
        with tarfile.open(tmp, "w", format=tarfile.USTAR_FORMAT) as tar:
            for start in range(0, len(views), chunk):
                part = views[start:start + chunk]
                # turning by +yaw moves a light at +z toward +x: toward lower columns
                turned = np.stack([np.roll(small, -v["panorama_yaw_columns"], axis=1)
                                   for v in part])
                maps = truth.maps_many(turned)
                for v, data, (true_d, true_g) in zip(part, turned, maps):
                    yaw = math.radians(v["panorama_yaw_deg"])
                    cam = Camera.from_degrees(spec.width, spec.height, v["fov_x_deg"],
                                              v["fov_y_deg"], pitch_deg=v["pitch_deg"],
                                              roll_deg=v["roll_deg"])
                    frame = simulate_webcam(pano.full, cam, yaw_rad=yaw, key=v["key"],
                                            noise_std=v["noise_std"],
                                            rng=np.random.default_rng(v["noise_seed"]))
                    k = np.float32(frame.exposure)
                    sh = sh_project_envmap(EnvMap(data, "latlong")) * float(k)
                    direction = rotation_y(yaw) @ light.direction
                    meta = {**v, "panorama": pano.name, "digest": digest,
                            "exposure": float(k), "camera": cam.to_dict(),
                            "light": {"direction": [float(x) for x in direction],
                                      "rgb": [float(x) * float(k) for x in light.rgb],
                                      "intensity": float(light.intensity) * float(k),
                                      "cone_deg": math.degrees(light.cone_rad)}}
                    sample = f"{key}-{v['view']:05d}"
                    _add(tar, f"{sample}.frame.png", _png(frame.encoded))
                    _add(tar, f"{sample}.diffuse.npy", _npy(true_d * k))
                    _add(tar, f"{sample}.glossy.npy", _npy(true_g * k))
                    _add(tar, f"{sample}.alpha.npy", _npy(_alpha(cam, spec)))
                    _add(tar, f"{sample}.sh.npy", _npy(sh.astype(np.float32)))
                    _add(tar, f"{sample}.json",
                         json.dumps(meta, sort_keys=True).encode())
                del turned, maps

    target = Path(out_dir) / rel
    atomic_write(target, write)
    return {"path": rel, "panorama": pano.name, "digest": digest, "samples": len(views),
            "bytes": target.stat().st_size, "sha256": content_digest(target)}


def write_manifest(out_dir: str | os.PathLike, spec: DatasetSpec, entries: Sequence[dict]
                   ) -> Path:
    """``out_dir/manifest.json``: the format, the spec, the fields, every shard (input order).

    Parameters
    ----------
    out_dir : the training set's folder.
    spec : the spec the shards were made with.
    entries : the shards' manifest entries (`write_panorama_shard`'s), in input order.

    Returns
    -------
    Path : the manifest written (atomically).
    """
    return write_json(Path(out_dir) / "manifest.json", {
        "format": FORMAT,
        "spec": spec.to_dict(),
        "fields": FIELD_DOCS,
        "samples": int(sum(e["samples"] for e in entries)),
        "shards": list(entries),
    })


# ----------------------------------------------------------------------------------------------
# reading


def _decode(field: str, data: bytes):
    if field.endswith(".npy"):
        return np.load(io.BytesIO(data), allow_pickle=False)
    if field.endswith(".png"):
        import cv2
        img = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_COLOR)
        if img is None:
            raise InputError("a frame in the shard is not a readable PNG")
        return np.ascontiguousarray(img[..., ::-1])
    if field == "json":
        return json.loads(data)
    return data


def read_shard(path: str | os.PathLike) -> Iterator[dict]:
    """The samples of one shard, in order: dicts {"key", "frame", "diffuse", "glossy",
    "alpha", "sh", "meta"} (frame uint8 RGB; see the module docstring for the rest).

    Parameters
    ----------
    path : a shard (.tar) of a training set.

    Yields
    ------
    dict : one sample: frame (H, W, 3) uint8 RGB, diffuse and glossy (N, N, 3) float32,
        alpha (N, N) float32, sh (9, 3) float32, meta (the view's JSON).

    Raises
    ------
    InputError
        If the shard is not a readable tar file, or a frame is not a readable PNG.
    """
    names = {"frame.png": "frame", "diffuse.npy": "diffuse", "glossy.npy": "glossy",
             "alpha.npy": "alpha", "sh.npy": "sh", "json": "meta"}
    try:
        tar = tarfile.open(path, "r")
    except (OSError, tarfile.TarError) as exc:
        raise InputError(f"{path}: not a readable shard ({exc})") from None
    with tar:
        current, sample = None, {}
        for member in tar:
            if not member.isfile():
                continue
            base = os.path.basename(member.name)
            key, _, field = base.partition(".")
            if key != current:
                if sample:
                    yield sample
                current, sample = key, {"key": key}
            data = tar.extractfile(member).read()
            sample[names.get(field, field)] = _decode(field, data)
        if sample:
            yield sample


class TrainingSet:
    """A generated set of training pairs (a folder with manifest.json and shards/).

    ``samples()`` iterates over every sample in manifest order; ``panoramas`` /``exclude``
    select shards by panorama name (leave-one-panorama-out: ``exclude=[name]``).

    Parameters
    ----------
    folder : the set's folder, or its manifest.json.

    Attributes
    ----------
    manifest : the manifest as read (dict).
    folder : the folder the shards' paths are relative to (Path).
    spec : the `DatasetSpec` the set was made with.

    Raises
    ------
    InputError
        If the manifest cannot be read or is not of this `FORMAT`.
    """

    def __init__(self, folder: str | os.PathLike):
        folder = Path(folder)
        manifest = folder / "manifest.json" if folder.is_dir() else folder
        self.manifest = read_json(manifest, "a camlight training-set manifest")
        if self.manifest.get("format") != FORMAT:
            raise InputError(f"{manifest}: format {self.manifest.get('format')!r}, "
                             f"expected {FORMAT!r}")
        self.folder = manifest.parent
        self.spec = DatasetSpec.from_dict(self.manifest["spec"])

    @property
    def panoramas(self) -> list[str]:
        """The panorama names of the shards, in manifest order."""
        return [s["panorama"] for s in self.manifest["shards"]]

    def __len__(self) -> int:
        return int(self.manifest["samples"])

    def shard_paths(self, panoramas: Sequence[str] | None = None,
                    exclude: Sequence[str] = ()) -> list[Path]:
        """The shards of the selected panoramas, in manifest order.

        Parameters
        ----------
        panoramas : names to keep (None: all).
        exclude : names to leave out.

        Returns
        -------
        list of Path
        """
        return [self.folder / s["path"] for s in self.manifest["shards"]
                if (panoramas is None or s["panorama"] in panoramas)
                and s["panorama"] not in exclude]

    def samples(self, panoramas: Sequence[str] | None = None, exclude: Sequence[str] = ()
                ) -> Iterator[dict]:
        """Every sample of the selected shards (`read_shard`'s dicts), in manifest order.

        Parameters
        ----------
        panoramas : names to keep (None: all).
        exclude : names to leave out.

        Yields
        ------
        dict : one sample.
        """
        for path in self.shard_paths(panoramas, exclude):
            yield from read_shard(path)

    def verify(self) -> None:
        """Check every shard's size and SHA-256 against the manifest (InputError if not)."""
        for s in self.manifest["shards"]:
            p = self.folder / s["path"]
            if not p.exists() or p.stat().st_size != s["bytes"] or content_digest(p) != s["sha256"]:
                raise InputError(f"{p}: missing or changed since the manifest was written")
