"""Every command refuses every bad input of the corpus (tests/bad_inputs.py) cleanly: exit code 1
or 2, exactly one line on stderr, no traceback, and the pre-filled output folder, the working
folder and the folder around them left exactly as they were."""

from __future__ import annotations

import signal

import pytest

from bad_inputs import (ALLOWED_CODES, cases, make_corpus, make_output_folder, problems,
                        run_in_process, snapshot)

CASES = cases()
#: seconds a case may take (each is refused in well under one; the alarm only keeps a hang from
#: stopping the suite)
LIMIT_S = 60


@pytest.fixture(scope="session")
def corpus(tmp_path_factory):
    return make_corpus(tmp_path_factory.mktemp("corpus"))


def test_the_corpus_covers_every_command_and_is_large():
    from bad_inputs import BASE, subparsers

    commands = set(subparsers())
    assert {c for c, _, _ in CASES} == commands
    missing = sorted(commands - set(BASE))
    assert not missing, (f"commands without a case table in tests/bad_inputs.py BASE: {missing}; "
                         "add a valid command line and its input slots there")
    assert len(CASES) >= 400


@pytest.mark.parametrize("command,case_id,argv", CASES, ids=[f"{c}:{i}" for c, i, _ in CASES])
def test_bad_input_is_refused_cleanly(command, case_id, argv, corpus, tmp_path, monkeypatch,
                                      capfd):
    out = make_output_folder(tmp_path / "out")
    cwd = tmp_path / "cwd"
    cwd.mkdir()
    (cwd / "mine.txt").write_text("the user's own file\n")
    monkeypatch.chdir(cwd)
    monkeypatch.setenv("CAMLIGHT_CONFIG", str(tmp_path / "no-config.toml"))
    words = [w.replace("{C}", str(corpus)).replace("{OUT}", str(out)) for w in argv]
    before = snapshot(tmp_path)
    capfd.readouterr()

    def too_long(signum, frame):  # a bad input taken for a good one may run for ever
        raise TimeoutError(f"still running after {LIMIT_S} s: the bad input was accepted")
    previous = signal.signal(signal.SIGALRM, too_long)
    signal.alarm(LIMIT_S)
    try:
        code, escaped = run_in_process([command, *words])
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
    captured = capfd.readouterr()
    found = problems(code, captured.err, escaped, before, snapshot(tmp_path),
                     (1, 2) + ALLOWED_CODES.get((command, case_id), ()))
    assert not found, (f"camlight {command} {' '.join(words)}: {'; '.join(found)}\n"
                       f"exit {code}, escaped {escaped!r}\nstderr:\n{captured.err}")
