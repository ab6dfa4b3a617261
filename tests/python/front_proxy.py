"""deploy/haproxy.cfg's front proxy as a process of the Python tests (front_proxy_test.py,
rapid_reset.py --spawn --proxy).

FrontProxy runs `haproxy -db -f deploy/haproxy.cfg`, the shipped file as it is, in the
foreground, with its environment pointing it at an upstream luxpose-server and at a
certificate, on a free 127.0.0.1 port; it waits until the proxy listens and always stops
it. make_cert makes a throwaway self-signed certificate with openssl, in a directory of
the caller's (a temporary one: keys are never kept). Stdlib only.
"""

import os
import resource
import shutil
import socket
import subprocess
import time

from server import ChildProcess, spawn

_ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CONFIG = os.path.join(_ROOT, "deploy", "haproxy.cfg")
HAPROXY = shutil.which("haproxy") or next(
    (p for p in ("/usr/sbin/haproxy",) if os.access(p, os.X_OK)), None)
CERT_NAME = "localhost"


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def make_cert(directory, name=CERT_NAME):
    """A self-signed P-256 certificate for CN=name (SAN name and 127.0.0.1), valid one
    day: (certificate PEM path, certificate + key PEM path, the proxy's `crt`)."""
    cert = os.path.join(directory, "cert.pem")
    key = os.path.join(directory, "key.pem")
    subprocess.run(
        ["openssl", "req", "-x509", "-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:P-256",
         "-nodes", "-days", "1", "-subj", f"/CN={name}",
         "-addext", f"subjectAltName=DNS:{name},IP:127.0.0.1",
         "-keyout", key, "-out", cert],
        check=True, capture_output=True, timeout=30)
    bundle = os.path.join(directory, "proxy.pem")
    fd = os.open(bundle, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    with os.fdopen(fd, "wb") as out:
        for path in (cert, key):
            with open(path, "rb") as f:
                out.write(f.read())
    return cert, bundle


class FrontProxy(ChildProcess):
    """haproxy -db -f deploy/haproxy.cfg on a free 127.0.0.1 port, forwarding to
    upstream (HOST:PORT), serving the certificate + key PEM cert_bundle; its log in
    directory. Unprivileged (LUXPOSE_PROXY_UNPRIVILEGED); every other LUXPOSE_PROXY_*
    variable of the caller's environment is dropped, so the file's defaults apply (but
    for a smaller maxconn where the file-descriptor limit is low)."""

    def __init__(self, upstream, cert_bundle, directory, start_timeout_s=10.0,
                 config=CONFIG):
        if not HAPROXY:
            raise RuntimeError("haproxy is not installed (scripts/setup installs it)")
        self.port = free_port()
        self.address = f"127.0.0.1:{self.port}"
        self.log_path = os.path.join(directory, f"haproxy-{self.port}.log")
        env = {k: v for k, v in os.environ.items() if not k.startswith("LUXPOSE_PROXY_")}
        env.update(LUXPOSE_PROXY_UNPRIVILEGED="1", LUXPOSE_PROXY_BIND=self.address,
                   LUXPOSE_PROXY_CERT=cert_bundle, LUXPOSE_UPSTREAM=upstream)
        # HAProxy wants about 2 file descriptors per connection of its maxconn and will
        # not start short of them: fewer connections where the limit is low.
        fds = resource.getrlimit(resource.RLIMIT_NOFILE)[1]
        if fds != resource.RLIM_INFINITY and fds < 2 * 4000 + 100:
            env["LUXPOSE_PROXY_MAXCONN"] = str(max(50, (fds - 100) // 2))
        self._log = open(self.log_path, "wb")
        self.proc = None
        try:
            self.proc = spawn([HAPROXY, "-db", "-f", config], env=env,
                              stdin=subprocess.DEVNULL, stdout=self._log,
                              stderr=self._log, close_fds=True)
            self._wait_until_listening(start_timeout_s)
        except BaseException:
            self.stop()
            raise

    def _wait_until_listening(self, timeout_s):
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"haproxy exited with {self.proc.returncode}: "
                                   f"{self.log()[-2000:]}")
            try:
                socket.create_connection(("127.0.0.1", self.port), timeout=1).close()
                return
            except OSError:
                time.sleep(0.05)
        raise RuntimeError(f"haproxy does not listen on {self.port}: {self.log()[-2000:]}")

    def stop(self, grace_s=5.0):
        """SIGTERM (haproxy -db stops at once), SIGKILL after grace_s. Idempotent."""
        self._terminate(grace_s)
