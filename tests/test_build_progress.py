"""scripts/build_progress.py: colcon's event log read into progress lines, and a run that reports
while its command is still going (a first build must not look hung)."""

from __future__ import annotations

import importlib.util
import sys
import time
from pathlib import Path
from types import ModuleType

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _module() -> ModuleType:
    spec = importlib.util.spec_from_file_location("build_progress", ROOT / "scripts" / "build_progress.py")
    assert spec and spec.loader
    module = importlib.util.module_from_spec(spec)
    sys.modules["build_progress"] = module
    spec.loader.exec_module(module)
    return module


bp = _module()

_GEN_C = "CMakeFiles/foresight_interfaces__rosidl_generator_c.dir/rosidl_generator_c/foresight_interfaces/msg/a.c.o"
EVENTS = f"""\
[0.000000] (-) TimerEvent: {{}}
[0.000080] (foresight) JobQueued: {{'identifier': 'foresight', 'dependencies': OrderedDict()}}
[0.000112] (foresight_interfaces) JobQueued: {{'identifier': 'foresight_interfaces', 'dependencies': OrderedDict()}}
[0.000167] (foresight_ros) JobQueued: {{'identifier': 'foresight_ros', 'dependencies': OrderedDict()}}
[0.000191] (foresight) JobStarted: {{'identifier': 'foresight'}}
[0.017813] (foresight_interfaces) JobStarted: {{'identifier': 'foresight_interfaces'}}
[0.944705] (foresight_interfaces) StdoutLine: {{'line': b'-- Found ament_cmake: 2.5.4 (/v/share/ament_cmake)\\n'}}
[6.425942] (foresight) JobEnded: {{'identifier': 'foresight', 'rc': 0}}
[37.10] (foresight_interfaces) StdoutLine: {{'line': b'[ 12%] Building C object {_GEN_C}\\n'}}
[39.00] (foresight_interfaces) StdoutLine: {{'line': b'[ 39%] Generating C type support for eProsima Fast-RTPS\\n'}}
"""


def _fed(text: str) -> object:
    state = bp.BuildState()
    for line in text.splitlines():
        state.feed(line)
    return state


def test_the_event_log_gives_packages_done_running_and_how_far() -> None:
    state = _fed(EVENTS)
    line = state.status(40.0, None)
    assert line == (
        "0:40 elapsed; 1 of 3 packages done; "
        "foresight_interfaces (39%, generating C type support for eProsima Fast-RTPS)"
    )
    state.feed(
        "[41.0] (foresight_interfaces) StdoutLine: {'line': b'[ 45%] Linking CXX shared library "
        "libforesight_interfaces__rosidl_typesupport_fastrtps_c.so\\n'}"
    )
    assert "(45%, linking rosidl_typesupport_fastrtps_c)" in state.status(41.0, None)
    assert state.status(41.0, 100.0).endswith("about 0:59 left")
    assert state.status(130.0, 100.0).endswith("past the estimated 1:40")
    assert state.feed("[50.0] (foresight_interfaces) JobEnded: {'identifier': 'foresight_interfaces', 'rc': 2}")
    assert state.status(50.0, None) == "0:50 elapsed; 2 of 3 packages done; failed: foresight_interfaces"


@pytest.mark.parametrize(
    ("output", "step"),
    [
        (
            b"[ 30%] Building CXX object CMakeFiles/p__rosidl_typesupport_c.dir/rosidl_typesupport_c/p/msg/a.cpp.o",
            "compiling rosidl_typesupport_c",
        ),
        (b"[ 88%] Generating Python code for ROS interfaces", "generating Python code"),
        (
            b"[ 98%] Linking C shared module rosidl_generator_py/p/p_s__rosidl_typesupport_c.so",
            "linking rosidl_typesupport_c",
        ),
        (b'-- Install configuration: "Release"', None),
    ],
)
def test_make_lines_name_the_step(output: bytes, step: str | None) -> None:
    assert bp.step_of(output) == step


def test_a_run_reports_while_the_command_still_runs(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """A stand-in for colcon writes an event log slowly; progress lines come before it ends."""
    monkeypatch.setattr(bp, "HEARTBEAT", 1.0)
    fake = tmp_path / "fake_colcon.py"
    fake.write_text(
        "import os, sys, time\n"
        f"d = {str(tmp_path / 'log' / 'build_1')!r}\n"
        "os.makedirs(d)\n"
        f"os.symlink(d, {str(tmp_path / 'log' / 'latest_build')!r})\n"
        "f = open(os.path.join(d, 'events.log'), 'w')\n"
        "f.write(\"[0.0] (a) JobQueued: {'identifier': 'a'}\\n\")\n"
        "f.write(\"[0.1] (a) JobStarted: {'identifier': 'a'}\\n\"); f.flush()\n"
        "print('colcon output'); sys.stdout.flush()\n"
        "time.sleep(3.5)\n"
        "f.write(\"[3.5] (a) JobEnded: {'identifier': 'a', 'rc': 0}\\n\"); f.flush()\n"
        "sys.exit(3)\n"
    )
    started = time.monotonic()
    rc = bp.run([sys.executable, str(fake)], tmp_path / "out.txt", tmp_path / "log", 60.0)
    assert rc == 3  # colcon's status
    assert time.monotonic() - started >= 3.0
    lines = [line for line in capsys.readouterr().err.splitlines() if line.startswith("[setup]")]
    assert any("0 of 1 packages done; a (started)" in line for line in lines), lines
    assert sum("a (started)" in line for line in lines) >= 2, lines  # heartbeats while it ran
    assert "1 of 1 packages done" in lines[-1]
    assert (tmp_path / "out.txt").read_text() == "colcon output\n"


def test_without_an_event_log_the_last_output_line_is_shown(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """pip's step: no event log, so the heartbeat shows what the command printed last."""
    monkeypatch.setattr(bp, "HEARTBEAT", 1.0)
    script = "import sys, time\nprint('Collecting numpy'); sys.stdout.flush(); time.sleep(2.5)\nprint('x' * 300)\n"
    assert bp.run([sys.executable, "-c", script], tmp_path / "out.txt", None, None) == 0
    lines = capsys.readouterr().err.splitlines()
    assert any(line.endswith("elapsed; Collecting numpy") for line in lines), lines
    assert bp.last_line(tmp_path / "out.txt") == "x" * 97 + "..."
