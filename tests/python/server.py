"""A real luxpose-server process for the Python client tests.

LuxposeServer starts the server binary on a fresh SQLite file in its own temporary
directory, on a free loopback port (``--listen 127.0.0.1:0`` and ``--port-file``), waits
until it answers, and always stops it: ``stop()`` sends SIGTERM, then SIGKILL after a
grace period. The child also gets SIGKILL from the kernel if the test process dies
(PR_SET_PDEATHSIG), and every server still running at interpreter exit is killed, so no
test leaves a process behind.
"""

import atexit
import ctypes
import os
import shutil
import signal
import subprocess
import tempfile
import time

import grpc

_PR_SET_PDEATHSIG = 1
_running = set()
_TEST_PROCESS = os.getpid()


def _die_with_parent():
    # Runs in the child between fork and exec: SIGKILL when the test process goes. A
    # test process that died before the signal was asked for (it crashed in the fork
    # itself) sends none, so the child checks and goes at once.
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    except Exception:  # pragma: no cover - best effort only
        pass
    if os.getppid() != _TEST_PROCESS:
        os._exit(1)


# setpriv (util-linux) asks for the signal in the child itself, so that the child is
# started without preexec_fn: Python then uses vfork, which runs no fork handlers. A
# fork() runs gRPC's, whose thread pool can abort the test process in the middle of it
# ("thread_pool.cc: assertion failed: state_ == State::kRunning", grpc/grpc#31885).
_SETPRIV = shutil.which("setpriv")


def spawn(args, **kwargs):
    """Starts `args` (subprocess.Popen's other arguments as given) so that it is killed
    when the test process goes."""
    if _SETPRIV:
        return subprocess.Popen([_SETPRIV, "--pdeathsig", "KILL", "--", *args], **kwargs)
    return subprocess.Popen(args, preexec_fn=_die_with_parent, **kwargs)


@atexit.register
def _kill_leftovers():
    for server in list(_running):
        server.stop(grace_s=0)


class ServerError(RuntimeError):
    pass


class ChildProcess:
    """What every process a test starts has: its log (self.log_path, written through
    self._log), whether it runs, a stop by SIGTERM then SIGKILL, and use as a context."""

    proc = None

    def log(self):
        try:
            with open(self.log_path, "rb") as f:
                return f.read().decode("utf-8", "replace")
        except OSError:
            return ""

    def running(self):
        return self.proc is not None and self.proc.poll() is None

    def _terminate(self, grace_s):
        """SIGTERM, SIGKILL after grace_s, and the log closed. Idempotent."""
        if self.running():
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=grace_s)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        if not self._log.closed:
            self._log.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.stop()
        return False


class LuxposeServer(ChildProcess):
    """One luxpose-server on 127.0.0.1 with its own temp dir and database."""

    def __init__(self, binary, extra_args=(), start_timeout_s=20.0, metrics=False):
        if not binary or not os.access(binary, os.X_OK):
            raise ServerError(f"luxpose-server binary not executable: {binary!r}")
        self.binary = binary
        self.dir = tempfile.mkdtemp(prefix="luxpose-pytest-")
        self.db_path = os.path.join(self.dir, "luxpose.db")
        self.port_file = os.path.join(self.dir, "port")
        self.log_path = os.path.join(self.dir, "server.log")
        self.metrics_port_file = os.path.join(self.dir, "metrics-port")
        self.address = None
        self.proc = None
        args = [
            binary,
            "--listen", "127.0.0.1:0",
            "--port-file", self.port_file,
            "--db", self.db_path,
            "--metrics-listen", "127.0.0.1:0" if metrics else "",
            "--metrics-port-file", self.metrics_port_file,
            "--log-level", "warn",
            "--shutdown-grace-ms", "1000",
        ]
        args.extend(extra_args)
        self._log = open(self.log_path, "wb")
        try:
            self.proc = spawn(args, stdin=subprocess.DEVNULL, stdout=self._log,
                              stderr=self._log, close_fds=True)
            _running.add(self)
            self._wait_until_listening(start_timeout_s)
        except BaseException:
            self.stop()
            raise

    def _wait_until_listening(self, timeout_s):
        deadline = time.monotonic() + timeout_s
        port = 0
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise ServerError(
                    f"luxpose-server exited at start with {self.proc.returncode}: "
                    f"{self.log()[-2000:]}")
            try:
                with open(self.port_file) as f:
                    text = f.read().strip()
                port = int(text) if text else 0
            except (OSError, ValueError):
                port = 0
            if port > 0:
                break
            time.sleep(0.02)
        if port <= 0:
            raise ServerError(f"luxpose-server did not write its port within {timeout_s} s")
        self.address = f"127.0.0.1:{port}"
        # The port file is written once the server listens; make sure it answers.
        channel = grpc.insecure_channel(self.address)
        try:
            grpc.channel_ready_future(channel).result(
                timeout=max(0.1, deadline - time.monotonic()))
        except grpc.FutureTimeoutError:
            raise ServerError(f"luxpose-server on {self.address} does not answer")
        finally:
            channel.close()

    @property
    def metrics_port(self):
        """The port of /metrics (a server started with metrics=True)."""
        with open(self.metrics_port_file) as f:
            return int(f.read().strip())

    def channel(self, options=()):
        return grpc.insecure_channel(self.address, options=list(options))

    def kill(self):
        if self.proc is not None and self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()

    def stop(self, grace_s=5.0):
        """SIGTERM, then SIGKILL after grace_s; removes the temp dir. Idempotent."""
        self._terminate(grace_s)
        _running.discard(self)
        if os.path.isdir(self.dir):
            shutil.rmtree(self.dir, ignore_errors=True)
