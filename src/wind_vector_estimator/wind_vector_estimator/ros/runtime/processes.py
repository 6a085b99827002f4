"""Node processes: start them, always stop them (SIGINT, then SIGKILL), read their logs.

Pure standard library: no rclpy import, so it also serves scripts and benchmarks.
"""

from __future__ import annotations

import contextlib
import os
import re
import shutil
import signal
import subprocess
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

#: Lines of a node's stderr that count as errors in :meth:`NodeProcess.assert_clean_exit`.
ERROR_PATTERN = re.compile(r"Traceback \(most recent call last\)|\[ERROR\]|\[FATAL\]")


def isolated_ros_env(domain_id: int, base: dict[str, str] | None = None) -> dict[str, str]:
    """Environment for node processes: own ROS_DOMAIN_ID, discovery on loopback only."""
    env = dict(os.environ if base is None else base)
    env["ROS_DOMAIN_ID"] = str(domain_id)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env.pop("ROS_STATIC_PEERS", None)
    env["PYTHONUNBUFFERED"] = "1"
    return env


@dataclass
class NodeProcess:
    """One node (or any program) running as a subprocess, output captured to files."""

    name: str
    cmd: list[str]
    env: dict[str, str]
    log_dir: Path
    popen: subprocess.Popen | None = field(default=None, init=False)

    def start(self) -> NodeProcess:
        self.log_dir.mkdir(parents=True, exist_ok=True)
        exe = shutil.which(self.cmd[0], path=self.env.get("PATH")) or self.cmd[0]
        self._out = open(self.stdout_path, "wb")  # noqa: SIM115 - closed in stop()
        self._err = open(self.stderr_path, "wb")  # noqa: SIM115 - closed in stop()
        self.popen = subprocess.Popen(
            [exe, *self.cmd[1:]], env=self.env, stdout=self._out, stderr=self._err,
            start_new_session=True,
        )
        return self

    @property
    def stdout_path(self) -> Path:
        return self.log_dir / f"{self.name}.stdout"

    @property
    def stderr_path(self) -> Path:
        return self.log_dir / f"{self.name}.stderr"

    @property
    def returncode(self) -> int | None:
        return None if self.popen is None else self.popen.poll()

    def is_running(self) -> bool:
        return self.popen is not None and self.popen.poll() is None

    def wait(self, timeout: float) -> int | None:
        """Wait for the process to exit by itself; its exit code, or None on timeout."""
        assert self.popen is not None
        try:
            return self.popen.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            return None

    def stop(self, sigint_timeout: float = 10.0, sigkill_timeout: float = 5.0) -> int:
        """Stop the process: SIGINT, wait, then SIGKILL its whole process group."""
        assert self.popen is not None
        if self.popen.poll() is None:
            self._signal(signal.SIGINT)
            if self.wait(sigint_timeout) is None:
                self._signal(signal.SIGKILL)
                self.wait(sigkill_timeout)
        # Children of the node (e.g. wind_stack's node processes) must not outlive it.
        self._signal(signal.SIGKILL)
        for stream in (getattr(self, "_out", None), getattr(self, "_err", None)):
            if stream is not None and not stream.closed:
                stream.close()
        return self.popen.returncode

    def _signal(self, sig: int) -> None:
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(self.popen.pid, sig)

    def stdout(self) -> str:
        return self.stdout_path.read_text(errors="replace") if self.stdout_path.exists() else ""

    def stderr(self) -> str:
        return self.stderr_path.read_text(errors="replace") if self.stderr_path.exists() else ""

    def error_lines(self) -> list[str]:
        return [line for line in self.stderr().splitlines() if ERROR_PATTERN.search(line)]

    def assert_clean_exit(self, allowed: tuple[int, ...] = (0,)) -> None:
        """Assert the process has exited with an allowed code and logged no error."""
        code = self.returncode
        assert code in allowed, (
            f"{self.name} exited with {code}, expected one of {allowed}\n"
            f"--- stderr ---\n{self.stderr()[-4000:]}"
        )
        errors = self.error_lines()
        assert not errors, f"{self.name} logged errors:\n" + "\n".join(errors[:20])


class ProcessGraph:
    """The node processes of one test; :meth:`shutdown` stops all of them, always."""

    def __init__(self, env: dict[str, str], log_dir: Path | None = None):
        self.env = env
        self.log_dir = Path(log_dir or tempfile.mkdtemp(prefix="windvec-graph-"))
        self.processes: list[NodeProcess] = []

    def start(self, name: str, *cmd: str, params_file: str | Path | None = None,
              ros_args: tuple[str, ...] = (), env: dict[str, str] | None = None) -> NodeProcess:
        """Start ``cmd`` as a node process named ``name`` (also its log file name)."""
        args = list(cmd)
        extra = list(ros_args)
        if params_file is not None:
            extra += ["--params-file", str(params_file)]
        if extra:
            args += ["--ros-args", *extra]
        proc = NodeProcess(name, args, env or self.env, self.log_dir)
        self.processes.append(proc)
        return proc.start()

    def shutdown(self, sigint_timeout: float = 10.0) -> dict[str, int]:
        """Stop every process still running (latest first); exit codes by name."""
        for proc in reversed(self.processes):
            proc.stop(sigint_timeout=sigint_timeout)
        return {proc.name: proc.returncode for proc in self.processes}
