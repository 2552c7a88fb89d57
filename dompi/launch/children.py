"""Child processes under supervision: started with subprocess (never a fork of a process that
holds a Zenoh session), their output prefixed with their name, restarted when they die."""

from __future__ import annotations

import os
import re
import shutil
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

CONFIG_ERROR_EXIT = 2           # run_service's exit status for a configuration it refused: final

_print_lock = threading.Lock()
_status = {"line": ""}          # the live status line on a terminal, redrawn under each log line


def say(line: str, stream=None) -> None:
    """One line to the terminal without tearing another child's line (or the status line)."""
    with _print_lock:
        out = stream or sys.stdout
        if _status["line"]:
            out.write("\r\033[K" + line + "\n" + _status["line"] + "\r")
        else:
            out.write(line + "\n")
        out.flush()


def show_status(line: str) -> None:
    """Draw (or with "" clear) the one-line status at the bottom of a terminal, cut to its width
    (a wrapped status line cannot be redrawn in place)."""
    width = shutil.get_terminal_size((200, 24)).columns
    if len(line) >= width:
        line = line[:max(width - 2, 1)] + "…"
    with _print_lock:
        sys.stdout.write("\r\033[K" + line + ("\r" if line else ""))
        sys.stdout.flush()
        _status["line"] = line


@dataclass
class Child:
    name: str
    argv: list[str]
    env: dict
    log_dir: Path
    restart: bool = True
    echo: bool = True
    proc: subprocess.Popen | None = None
    starts: int = 0
    restarts: int = 0
    started_at: float = 0.0
    next_start: float = 0.0
    backoff_s: float = 0.5
    last_exit: int | None = None
    failed: bool = False            # exited with CONFIG_ERROR_EXIT: restarting cannot heal it
    last_line: str = ""             # its last log line (what it said before exiting)
    _reader: threading.Thread | None = field(default=None, repr=False)

    def start(self) -> None:
        self.log_dir.mkdir(parents=True, exist_ok=True)
        self.proc = subprocess.Popen(self.argv, env=self.env, stdout=subprocess.PIPE,
                                     stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                     start_new_session=True)  # Ctrl-C reaches us; we stop them in order
        self.starts += 1
        self.started_at = time.monotonic()
        self._reader = threading.Thread(target=self._relay, args=(self.proc,), daemon=True,
                                        name=f"log-{self.name}")
        self._reader.start()

    def _relay(self, proc: subprocess.Popen) -> None:
        # "[sim] INFO x" is shown as "sim        | INFO x", and a sub-logger's "[sim.devices] INFO
        # x" as "sim        | INFO devices: x": one prefix format for every line
        own = re.compile(rf"^\[{re.escape(self.name)}(?:\.([\w.]+))?\] (\w+) (.*)$")
        with open(self.log_dir / f"{self.name}.log", "a", encoding="utf-8", errors="replace") as log:
            for raw in proc.stdout:
                line = raw.decode("utf-8", "replace").rstrip("\n")
                # the file keeps when each line came (local wall time, ms), as journald would:
                # what happened in which order across services is read from the logs
                now = time.time()
                log.write(f"{time.strftime('%H:%M:%S', time.localtime(now))}.{int(now % 1 * 1000):03d} {line}\n")
                log.flush()
                m = own.match(line)
                if m:
                    line = f"{m.group(2)} {m.group(1)}: {m.group(3)}" if m.group(1) else f"{m.group(2)} {m.group(3)}"
                self.last_line = line
                if self.echo:
                    say(f"{self.name:<11}| {self.last_line}")

    @property
    def pid(self) -> int | None:
        return self.proc.pid if self.proc else None

    def alive(self) -> bool:
        return self.proc is not None and self.proc.poll() is None

    def check(self, now: float, stopping: bool) -> str | None:
        """Restart a dead child when its back-off has passed; a line to report, if any."""
        if self.proc is None or stopping:
            return None
        if self.proc.poll() is None:
            if now - self.started_at > 30.0:
                self.backoff_s = 0.5                          # stable again: quick restarts next time
            return None
        if self.last_exit is None:
            self.last_exit = self.proc.returncode
            if self.last_exit == CONFIG_ERROR_EXIT:
                self.failed = True
                if self._reader is not None:
                    self._reader.join(timeout=1.0)    # its last words are still in the pipe
                return (f"{self.name} refused its configuration (exit {self.last_exit}): not "
                        f"restarting — {self.last_line or 'see its log'}")
            if not self.restart:
                return f"{self.name} exited with code {self.last_exit}"
            self.next_start = now + self.backoff_s
            return f"{self.name} exited with code {self.last_exit}; restarting in {self.backoff_s:g} s"
        if self.restart and not self.failed and now >= self.next_start:
            self.backoff_s = min(self.backoff_s * 2.0, 10.0)
            self.last_exit = None
            self.restarts += 1
            self.start()
            return f"{self.name} restarted (pid {self.pid}, restart {self.restarts})"
        return None

    def stop(self, timeout_s: float = 5.0) -> int | None:
        if self.proc is None:
            return None
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout_s)
            except subprocess.TimeoutExpired:
                say(f"{self.name:<11}| did not stop within {timeout_s:g} s: killed")
                self.proc.kill()
                self.proc.wait()
        if self._reader is not None:
            self._reader.join(timeout=1.0)
        return self.proc.returncode


def child_env(base: dict | None = None, **extra: str) -> dict:
    env = dict(os.environ if base is None else base)
    env["PYTHONUNBUFFERED"] = "1"
    env.update({k: str(v) for k, v in extra.items()})
    return env
