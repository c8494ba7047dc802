"""Shared fixtures: the mm-sim binary (the Rust oracle) and the shipped scenarios."""

import json
import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[3]
SCENARIOS = REPO / "scenarios"


def _mm_sim() -> str:
    exe = os.environ.get("MM_SIM")
    if exe and pathlib.Path(exe).is_file():
        return exe
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    for profile in ("release", "debug"):
        p = target / profile / "mm-sim"
        if p.is_file():
            return str(p)
    raise RuntimeError("mm-sim not found: set MM_SIM or run `cargo build -p mm-cli` (scripts/test_python.sh does)")


@pytest.fixture(scope="session")
def mm_sim():
    exe = _mm_sim()

    def run(*args, check=True):
        r = subprocess.run([exe, *map(str, args)], capture_output=True, text=True)
        if check and r.returncode != 0:
            raise AssertionError(f"mm-sim {args}: {r.stderr}")
        return r

    return run


@pytest.fixture(scope="session")
def inspect(mm_sim):
    def run(model, **state):
        args = ["inspect", model]
        for k, v in state.items():
            args.append(f"--{k}={','.join(repr(float(x)) for x in v)}")
        return json.loads(mm_sim(*args).stdout)

    return run


def short_scenario(tmp_path, name="fig5_14_kd001", duration=3.0, extra=None):
    """A copy of a shipped scenario with `duration` seconds and a `name`."""
    text = (SCENARIOS / f"{name}.toml").read_text()
    lines = [f"duration = {duration}" if l.startswith("duration = ") else l for l in text.splitlines()]
    out = tmp_path / f"{name}_short.toml"
    out.write_text(f'name = "{name}_short"\n' + "\n".join(lines) + "\n" + (extra or ""))
    return out


# --- no Rust panic anywhere ---------------------------------------------------------------
# A Rust panic inside the bindings reaches Python as a PanicException (a BaseException that
# `except Exception` does not catch) and prints "thread '…' panicked at" through the panic
# hook on stderr, even when a test catches the exception. Every test phase's captured
# stderr is scanned; one panic fails the session (bad input must be a clear error instead).
_PANIC_MARKS = ("panicked at", "PanicException", "stack backtrace:")
_PANICKED: list[str] = []


def pytest_runtest_logreport(report):
    text = (report.capstderr or "") + (report.longreprtext if report.failed else "")
    if any(m in text for m in _PANIC_MARKS):
        _PANICKED.append(f"{report.nodeid} ({report.when})")


def pytest_sessionfinish(session, exitstatus):
    if _PANICKED:
        session.exitstatus = 1
        print("\nRust panics (expected none) in:\n  " + "\n  ".join(_PANICKED))

