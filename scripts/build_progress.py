"""Run a long setup step with its output in a log file and say how it goes every few seconds.

    python scripts/build_progress.py --log LOG --log-base DIR [--estimate SECONDS] -- colcon ... build ...
    python scripts/build_progress.py --log LOG -- python -m pip install ...

For colcon, its own event log (``<log-base>/latest_build/events.log``, written and flushed per
event) tells which packages are queued, running and finished and carries each package's make
output, whose ``[ NN%]`` lines give the share of a CMake package's targets built. Without
``--log-base`` the line shows the command's last line of output. A line goes to stderr when a
package starts or ends and at least every :data:`HEARTBEAT` seconds in between. Exits with the
command's status. Standard library only: it runs before the workspace exists.
"""

from __future__ import annotations

import argparse
import ast
import re
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

HEARTBEAT = 20.0
"""Seconds between two progress lines while nothing starts or ends."""

_EVENT = re.compile(r"^\[(?P<time>[\d.]+)\] \((?P<package>[^)]*)\) (?P<kind>\w+): (?P<data>.*)$")
_PERCENT = re.compile(rb"\[\s*(\d+)%\]")
_TARGET = re.compile(rb"__(rosidl_[a-z_]+?)(?:\.dir|\.so|$)")
_GENERATING = re.compile(rb"Generating (.+?)(?: for ROS interfaces)?$")


def step_of(output: bytes) -> str | None:
    """What a make output line says is being done ("compiling rosidl_typesupport_c"), if anything."""
    line = _PERCENT.sub(b"", output).strip()
    generating = _GENERATING.match(line)
    if generating:
        return "generating " + generating.group(1).decode(errors="replace")
    target = _TARGET.search(line.split(b" ")[-1] if line.startswith(b"Linking") else line)
    if target and line.startswith((b"Building", b"Linking")):
        verb = "linking" if line.startswith(b"Linking") else "compiling"
        return f"{verb} {target.group(1).decode()}"
    return None


@dataclass
class Package:
    """What the event log said about one package."""

    name: str
    started: float | None = None
    ended: float | None = None
    returncode: int | None = None
    percent: int | None = None
    step: str = ""


@dataclass
class BuildState:
    """The build as its event log tells it, line by line."""

    packages: dict[str, Package] = field(default_factory=dict)

    def feed(self, line: str) -> bool:
        """Take one events.log line; True when a package started or ended."""
        match = _EVENT.match(line.rstrip("\n"))
        if not match or match["package"] == "-":
            return False
        name, kind, at = match["package"], match["kind"], float(match["time"])
        if kind == "JobQueued":
            self.packages.setdefault(name, Package(name))
            return False
        package = self.packages.get(name)
        if package is None:
            return False
        if kind == "JobStarted":
            package.started = at
            return True
        if kind == "JobEnded":
            package.ended = at
            package.returncode = _returncode(match["data"])
            return True
        if kind == "StdoutLine":
            output = _line_bytes(match["data"])
            percent = _PERCENT.search(output)
            if percent:
                package.percent = int(percent.group(1))
            step = step_of(output)
            if step:
                package.step = step
        return False

    def status(self, elapsed: float, estimate: float | None) -> str:
        """One line: elapsed time, packages done of all, what is building and how far."""
        done = [p for p in self.packages.values() if p.ended is not None]
        running = [p for p in self.packages.values() if p.started is not None and p.ended is None]
        parts = [f"{_clock(elapsed)} elapsed", f"{len(done)} of {len(self.packages) or '?'} packages done"]
        for package in running:
            detail = f"{package.percent}%" if package.percent is not None else "started"
            if package.step:
                detail += f", {package.step}"
            parts.append(f"{package.name} ({detail})")
        failed = [p.name for p in done if p.returncode]
        if failed:
            parts.append("failed: " + ", ".join(failed))
        if estimate is not None and running:
            left = estimate - elapsed
            parts.append(f"about {_clock(left)} left" if left > 0 else f"past the estimated {_clock(estimate)}")
        return "; ".join(parts)


def _returncode(data: str) -> int | None:
    try:
        value = ast.literal_eval(data)
    except (SyntaxError, ValueError):
        return None
    return value.get("rc") if isinstance(value, dict) else None


def _line_bytes(data: str) -> bytes:
    """The ``line`` of a StdoutLine event's data (a dict repr holding a bytes literal)."""
    start = data.find("'line': ")
    if start < 0:
        return b""
    literal = data[start + len("'line': ") :].rstrip("}").strip()
    try:
        value = ast.literal_eval(literal)
    except (SyntaxError, ValueError):
        return literal.encode(errors="replace")
    return value if isinstance(value, bytes) else str(value).encode()


def _clock(seconds: float) -> str:
    minutes, secs = divmod(int(max(seconds, 0.0) + 0.5), 60)
    return f"{minutes}:{secs:02d}"


class EventFollower:
    """Reads the events.log of the build that started after ``since``, as it grows."""

    def __init__(self, log_base: Path, since: float) -> None:
        self.latest = log_base / "latest_build"
        self.since = since
        self.path: Path | None = None
        self.offset = 0
        self.partial = ""

    def new_lines(self) -> list[str]:
        """Whole lines written since the last call."""
        if self.path is None:
            candidate = self.latest / "events.log"
            try:
                fresh = candidate.resolve().stat().st_mtime >= self.since - 1.0
            except OSError:
                return []
            if not fresh:
                return []
            self.path = candidate.resolve()
        try:
            with self.path.open("r", errors="replace") as handle:
                handle.seek(self.offset)
                chunk = handle.read()
                self.offset = handle.tell()
        except OSError:
            return []
        text = self.partial + chunk
        lines = text.split("\n")
        self.partial = lines.pop()
        return lines


def last_line(log: Path, width: int = 100) -> str:
    """The last non-empty line of ``log``, cut to ``width`` characters."""
    try:
        with log.open("rb") as handle:
            handle.seek(max(0, log.stat().st_size - 4096))
            tail = handle.read().decode(errors="replace")
    except OSError:
        return ""
    lines = [line.strip() for line in tail.replace("\r", "\n").splitlines() if line.strip()]
    if not lines:
        return ""
    return lines[-1] if len(lines[-1]) <= width else lines[-1][: width - 3] + "..."


def run(command: list[str], log: Path, log_base: Path | None, estimate: float | None) -> int:
    """Run ``command`` with its output in ``log``, reporting progress on stderr; its exit status."""
    started = time.monotonic()
    state = BuildState()
    follower = EventFollower(log_base, time.time()) if log_base is not None else None
    last_said = started
    with log.open("wb") as out:
        process = subprocess.Popen(command, stdout=out, stderr=subprocess.STDOUT)
        try:
            while True:
                finished = process.poll() is not None
                changed = False
                for line in follower.new_lines() if follower else []:
                    changed |= state.feed(line)
                now = time.monotonic()
                if changed or (now - last_said >= HEARTBEAT and not finished):
                    if follower:
                        said = state.status(now - started, estimate)
                    else:
                        said = f"{_clock(now - started)} elapsed; {last_line(log)}"
                    print(f"[setup]   {said}", file=sys.stderr, flush=True)
                    last_said = now
                if finished:
                    return process.returncode
                time.sleep(1.0)
        except KeyboardInterrupt:
            process.terminate()
            process.wait(30)
            raise


def main(argv: list[str] | None = None) -> int:
    """The command line (see the module docstring)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--log", type=Path, required=True, help="file for colcon's output")
    parser.add_argument("--log-base", type=Path, help="colcon's --log-base (without it: no event log)")
    parser.add_argument("--estimate", type=float, help="seconds the build is expected to take")
    parser.add_argument("command", nargs=argparse.REMAINDER, help="-- then the command")
    args = parser.parse_args(argv)
    command = args.command[1:] if args.command[:1] == ["--"] else args.command
    if not command:
        parser.error("no command given")
    return run(command, args.log, args.log_base, args.estimate)


if __name__ == "__main__":
    sys.exit(main())
