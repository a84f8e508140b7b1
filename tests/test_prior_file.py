"""The prior extrapolation's model file (camlight.extrapolation.read_prior / write_prior,
beside the model): the shipped file
reads to the model, a written one holds the very arrays of the shipped format (the same keys,
dtypes and values), a failed write leaves nothing, and every bad file is one line naming it."""

from __future__ import annotations

import numpy as np
import pytest

from camlight import extrapolation, io
from camlight.errors import InputError
from camlight.extrapolation import FEATURES, LightingPrior

#: the keys of a prior file, in order (those camlight has always written)
KEYS = ["weights", "ridge", "iters", "names", "digests", "features", "stats_panorama",
        "stats_a", "stats_gy", "stats_gs", "stats_ts", "stats_ss"]


def _shipped_file() -> dict:
    with np.load(io.data_file(io.PRIOR_FILE), allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


def test_written_prior_holds_the_shipped_files_arrays(tmp_path):
    raw = _shipped_file()
    assert list(raw) == KEYS
    prior = extrapolation.shipped_prior()
    assert prior is extrapolation.shipped_prior() is LightingPrior.shipped()  # read once
    assert np.array_equal(prior.weights, raw["weights"]) and prior.weights.shape == (9, 9)
    assert prior.stats["a"].shape[1:] == (81, 81)
    assert np.array_equal(prior.stats["a"], prior.stats["a"].transpose(0, 2, 1))

    written = extrapolation.write_prior(prior, tmp_path / "copy")  # numpy's rule: .npz is added
    assert written == tmp_path / "copy.npz" and sorted(tmp_path.iterdir()) == [written]
    with np.load(written, allow_pickle=False) as z:
        assert z.files == KEYS
        for k in KEYS:
            assert z[k].dtype == raw[k].dtype and np.array_equal(z[k], raw[k]), k
    again = extrapolation.read_prior(written)
    assert again.to_arrays().keys() == prior.to_arrays().keys()
    for k, v in prior.to_arrays().items():
        assert np.array_equal(again.to_arrays()[k], v), k
    with open(written, "rb") as f:  # a file object reads the same
        assert np.array_equal(extrapolation.read_prior(f).weights, prior.weights)


def test_model_without_statistics_round_trips(tmp_path):
    prior = LightingPrior(np.ones((9, len(FEATURES))), 0.5, 2, ("a",), ("0" * 16,))
    back = extrapolation.read_prior(extrapolation.write_prior(prior, tmp_path / "p.npz"))
    assert back.stats is None and (back.ridge, back.iters, back.names) == (0.5, 2, ("a",))
    assert LightingPrior.from_arrays(prior.to_arrays()).digests == ("0" * 16,)


def test_failed_write_leaves_the_old_file(tmp_path, monkeypatch):
    path = tmp_path / "p.npz"
    path.write_bytes(b"the old file")

    def broken(file, **arrays):
        file.write(b"half")
        raise OSError(28, "No space left on device")
    monkeypatch.setattr(np, "savez_compressed", broken)
    with pytest.raises(InputError, match="cannot be written"):
        extrapolation.write_prior(extrapolation.shipped_prior(), path)
    assert path.read_bytes() == b"the old file" and sorted(tmp_path.iterdir()) == [path]


def _bad(folder, name: str):
    prior = extrapolation.shipped_prior()
    arrays = {k: extrapolation._upper_triangles(v) if k == "stats_a" else v
              for k, v in prior.to_arrays().items()}
    path = folder / f"{name}.npz"
    if name == "text":
        path.write_bytes(b"not a numpy archive")
    elif name == "one-array":
        with open(path, "wb") as f:
            np.save(f, np.zeros(3))
    elif name == "truncated":
        extrapolation.write_prior(prior, path)
        path.write_bytes(path.read_bytes()[:5000])
    elif name == "missing":
        pass
    elif name == "folder":
        path.mkdir()
    else:
        changed = {"no-weights": {"weights": None},
                   "weights-shape": {"weights": np.zeros((9, 4))},
                   "weights-nan": {"weights": np.full((9, 9), np.nan)},
                   "other-features": {"features": np.array(["one", "u"])},
                   "stats-shape": {"stats_a": np.zeros((2, 7), np.float32)},
                   "ridge-array": {"ridge": np.zeros(3)}}[name]
        arrays.update(changed)
        np.savez(path, **{k: v for k, v in arrays.items() if v is not None})
    return path


@pytest.mark.parametrize("name", ["text", "one-array", "truncated", "missing", "folder",
                                  "no-weights", "weights-shape", "weights-nan",
                                  "other-features", "stats-shape", "ridge-array"])
def test_bad_prior_file_is_one_line_naming_it(tmp_path, name):
    path = _bad(tmp_path, name)
    with pytest.raises(InputError) as err:
        extrapolation.read_prior(path)
    text = str(err.value)
    assert text.startswith(f"{path}: ") and "\n" not in text and len(text) < 240, text
