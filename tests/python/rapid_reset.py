#!/usr/bin/env python3
"""HTTP/2 "rapid reset" (CVE-2023-44487) against a luxpose-server on loopback, bounded.

One cleartext prior-knowledge HTTP/2 connection to 127.0.0.1:PORT: the preface, a
SETTINGS frame, an ACK of the server's SETTINGS, then, until --seconds have passed or
--streams streams have been sent, a HEADERS frame (END_HEADERS; HPACK literals without
indexing, no Huffman: a gRPC Predict call) immediately followed by RST_STREAM(CANCEL) on
each new odd stream id. A reader thread reads and discards everything the server sends
(answering SETTINGS and PING so that the connection does not stall) and records a
GOAWAY and whether the server closed the connection. Frames are hand-written: stdlib
only. Only loopback addresses are accepted.

With --tls the same frames go over TLS (stdlib ssl, ALPN "h2", no certificate check):
the way to attack a TLS-terminating front proxy, such as deploy/haproxy.cfg's.

Usage:

  # against a running server (optionally measuring its process):
  python3 rapid_reset.py --port 50051 --seconds 3 [--pid PID] [--health]
  # start a server of its own (tests/python/server.py), measure it, stop it:
  python3 rapid_reset.py --spawn build/server/luxpose-server --seconds 3 --runs 3
  # the same with deploy/haproxy.cfg in front of it, attacked over TLS:
  python3 rapid_reset.py --spawn build/server/luxpose-server --proxy --seconds 3 --runs 3
  # at a TLS front proxy on 8443, measuring the server behind it, health probed direct:
  python3 rapid_reset.py --port 8443 --tls --pid PID --health --health-port 50051

Importable:

  attack(port, seconds=3.0, tls=False) -> dict  the figures of one attack
  proc_sample(pid) -> dict                      CPU seconds, RSS of a process
  health_latency(address) -> (seconds, status)  one grpc.health.v1.Health/Check
  tls_credentials(ca_file) -> (credentials, options)  a TLS channel's, for the two above
  measure(port, pid, seconds=3.0) -> dict       attack + CPU/RSS + health during/after
  measure_spawned(binary, seconds=3.0) -> dict  the same against a fresh server
                                                (proxy=True: behind deploy/haproxy.cfg)

The gRPC parts (health checks, --spawn) need Debian's python3-grpcio; the attack alone
does not.
"""

import argparse
import json
import os
import select
import socket
import ssl
import struct
import sys
import threading
import time

PREFACE = b"PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n"

DATA, HEADERS, PRIORITY, RST_STREAM, SETTINGS, PUSH_PROMISE, PING, GOAWAY, \
    WINDOW_UPDATE, CONTINUATION = range(10)
FRAME_NAMES = {0: "DATA", 1: "HEADERS", 2: "PRIORITY", 3: "RST_STREAM", 4: "SETTINGS",
               5: "PUSH_PROMISE", 6: "PING", 7: "GOAWAY", 8: "WINDOW_UPDATE",
               9: "CONTINUATION"}
FLAG_ACK = 0x1
FLAG_END_STREAM = 0x1
FLAG_END_HEADERS = 0x4

ERROR_NAMES = {0x0: "NO_ERROR", 0x1: "PROTOCOL_ERROR", 0x2: "INTERNAL_ERROR",
               0x3: "FLOW_CONTROL_ERROR", 0x4: "SETTINGS_TIMEOUT", 0x5: "STREAM_CLOSED",
               0x6: "FRAME_SIZE_ERROR", 0x7: "REFUSED_STREAM", 0x8: "CANCEL",
               0x9: "COMPRESSION_ERROR", 0xA: "CONNECT_ERROR", 0xB: "ENHANCE_YOUR_CALM",
               0xC: "INADEQUATE_SECURITY", 0xD: "HTTP_1_1_REQUIRED"}
CANCEL = 0x8
SETTING_NAMES = {1: "HEADER_TABLE_SIZE", 2: "ENABLE_PUSH", 3: "MAX_CONCURRENT_STREAMS",
                 4: "INITIAL_WINDOW_SIZE", 5: "MAX_FRAME_SIZE", 6: "MAX_HEADER_LIST_SIZE",
                 0xFE03: "GRPC_ALLOW_TRUE_BINARY_METADATA"}

PREDICT_PATH = "/luxpose.v1.PredictionService/Predict"
HEALTH_PATH = "/grpc.health.v1.Health/Check"
MAX_STREAM_ID = 2**31 - 1
MAX_SECONDS = 120.0  # hard bound on one attack, whatever is asked
STUCK_S = 10.0  # a write that makes no progress this long ends the attack
LOOPBACK = ("127.0.0.1", "::1", "localhost")


# ---------------------------------------------------------------------------
# Frames and HPACK
# ---------------------------------------------------------------------------

def frame(ftype, flags, stream_id, payload=b""):
    n = len(payload)
    return struct.pack(">BHBBI", n >> 16, n & 0xFFFF, ftype, flags,
                       stream_id & 0x7FFFFFFF) + payload


def hpack_int(value, prefix_bits, first=0):
    """An HPACK integer with an N-bit prefix (RFC 7541 5.1), OR-ed into `first`."""
    limit = (1 << prefix_bits) - 1
    if value < limit:
        return bytes([first | value])
    out = bytearray([first | limit])
    value -= limit
    while value >= 128:
        out.append((value & 0x7F) | 0x80)
        value >>= 7
    out.append(value)
    return bytes(out)


def hpack_string(text):
    data = text.encode("ascii")
    return hpack_int(len(data), 7, 0x00) + data  # H = 0: no Huffman


def hpack_literal(name, value):
    """Literal header field without indexing, new name (RFC 7541 6.2.2)."""
    return b"\x00" + hpack_string(name) + hpack_string(value)


def request_headers(authority, path=PREDICT_PATH, scheme="http"):
    # Literals without indexing leave the dynamic table untouched, so one block serves
    # every stream of the connection.
    return b"".join(hpack_literal(n, v) for n, v in (
        (":method", "POST"), (":scheme", scheme), (":path", path),
        (":authority", authority), ("content-type", "application/grpc"),
        ("te", "trailers")))


# ---------------------------------------------------------------------------
# The attack
# ---------------------------------------------------------------------------

class _Tls:
    """TLS on the connection's socket through memory BIOs (ssl.SSLObject): the socket
    I/O stays the non-blocking poll loops of the cleartext path, and the one SSLObject,
    shared by the sender and the reader thread, is only used under a lock (an OpenSSL
    connection must not be used by two threads at once). Never verifies the
    certificate: loopback only, it attacks, it does not trust."""

    def __init__(self, sock, server_name=None, timeout_s=5.0):
        ctx = ssl.SSLContext(ssl.PROTOCOL_TLS_CLIENT)
        ctx.check_hostname = False
        ctx.verify_mode = ssl.CERT_NONE
        ctx.set_alpn_protocols(["h2"])
        self.incoming, self.outgoing = ssl.MemoryBIO(), ssl.MemoryBIO()
        self.obj = ctx.wrap_bio(self.incoming, self.outgoing, server_hostname=server_name)
        self.lock = threading.Lock()
        sock.settimeout(timeout_s)
        while True:
            try:
                self.obj.do_handshake()
                break
            except ssl.SSLWantReadError:
                pending = self.outgoing.read()
                if pending:
                    sock.sendall(pending)
                data = sock.recv(1 << 16)
                if not data:
                    raise ConnectionError("TLS handshake: the server closed the "
                                          "connection")
                self.incoming.write(data)
        pending = self.outgoing.read()
        if pending:
            sock.sendall(pending)
        sock.settimeout(None)
        self.alpn = self.obj.selected_alpn_protocol()
        self.version = self.obj.version()

    def encrypt(self, data):
        """The TLS records of data (and of anything OpenSSL left to send before it)."""
        view = memoryview(data)
        with self.lock:
            while view:
                view = view[self.obj.write(view):]
            return self.outgoing.read()

    def decrypt(self, data):
        """(plaintext, closed): what data (received bytes) decrypts to, and whether the
        server ended TLS (close_notify)."""
        out = []
        with self.lock:
            self.incoming.write(data)
            while True:
                try:
                    chunk = self.obj.read(1 << 16)
                except ssl.SSLWantReadError:
                    return b"".join(out), False
                except ssl.SSLZeroReturnError:
                    return b"".join(out), True
                if not chunk:
                    return b"".join(out), True
                out.append(chunk)


class _Connection:
    """The socket, a send lock, and what the reader thread saw."""

    def __init__(self, sock, ack_settings, tls=None):
        self.sock = sock
        self.tls = tls  # a _Tls, or None for cleartext
        self.ack_settings = ack_settings
        self.lock = threading.Lock()
        self.stop = threading.Event()
        self.server_settings_seen = threading.Event()
        self.server_settings = {}
        self.frames_received = {}
        self.bytes_received = 0
        self.goaway = None  # the first GOAWAY
        self.goaways = []  # the first few
        self.closed_by_server = False
        self.close_reason = None
        self.send_error = None  # a write given up on, the connection still open
        self.t0 = time.monotonic()

    def mark_closed(self, reason):
        if not self.closed_by_server:
            self.closed_by_server = True
            self.close_reason = reason

    def send_all(self, data, deadline=None):
        """Writes all of data (non-blocking sends + poll); False when the connection is
        gone. A frame begun is finished if at all possible, so `deadline` only bounds
        the wait for the socket to become writable before the first byte; a server that
        reads nothing for STUCK_S fails the write (and the attack) instead. Over TLS
        the data is encrypted once the socket is writable: records made are sent."""
        poller = select.poll()
        poller.register(self.sock, select.POLLOUT)
        if self.tls is not None:
            if deadline is not None:
                wait_ms = max(0, int((deadline - time.monotonic()) * 1000))
                if not poller.poll(wait_ms):
                    return None  # not writable before the deadline: nothing sent
                deadline = None
            try:
                data = self.tls.encrypt(data)
            except ssl.SSLError as e:
                self.mark_closed(f"TLS: {e}")
                return False
        view = memoryview(data)
        sent_any = False
        stuck_at = time.monotonic() + STUCK_S
        while view:
            if time.monotonic() > stuck_at:
                self.send_error = f"the server read nothing for {STUCK_S:g} s"
                return False
            if not sent_any and deadline is not None:
                wait_ms = max(0, int((deadline - time.monotonic()) * 1000))
                if not poller.poll(wait_ms):
                    return None  # not writable before the deadline: nothing sent
            else:
                poller.poll(200)
            if self.closed_by_server and self.stop.is_set():
                return False
            try:
                n = self.sock.send(view, socket.MSG_DONTWAIT | socket.MSG_NOSIGNAL)
            except (BlockingIOError, InterruptedError):
                continue
            except OSError as e:
                self.mark_closed(f"send: {e.__class__.__name__}: {e}")
                return False
            if n:
                sent_any = True
                stuck_at = time.monotonic() + STUCK_S
            view = view[n:]
        return True


def _reader(conn):
    buf = bytearray()
    poller = select.poll()
    poller.register(conn.sock, select.POLLIN)
    # Over TLS, records read along with the handshake's wait in the BIO: decrypt them
    # first (the server's SETTINGS may be among them).
    buffered = conn.tls is not None
    while not conn.stop.is_set():
        if buffered:
            buffered, chunk = False, b""
        else:
            if not poller.poll(100):
                continue
            try:
                chunk = conn.sock.recv(1 << 16)
            except (BlockingIOError, InterruptedError):
                continue
            except OSError as e:
                conn.mark_closed(f"recv: {e.__class__.__name__}: {e}")
                return
            if not chunk:
                conn.mark_closed("EOF from server")
                return
        tls_closed = False
        if conn.tls is not None:
            try:
                chunk, tls_closed = conn.tls.decrypt(chunk)
            except ssl.SSLError as e:
                conn.mark_closed(f"TLS: {e}")
                return
        conn.bytes_received += len(chunk)
        buf += chunk
        while len(buf) >= 9:
            length = (buf[0] << 16) | (buf[1] << 8) | buf[2]
            if len(buf) < 9 + length:
                break
            ftype, flags = buf[3], buf[4]
            payload = bytes(buf[9:9 + length])
            del buf[:9 + length]
            name = FRAME_NAMES.get(ftype, f"type{ftype}")
            conn.frames_received[name] = conn.frames_received.get(name, 0) + 1
            if ftype == SETTINGS and not flags & FLAG_ACK:
                for i in range(0, len(payload) - 5, 6):
                    key, value = struct.unpack_from(">HI", payload, i)
                    conn.server_settings[SETTING_NAMES.get(key, str(key))] = value
                if conn.ack_settings:
                    with conn.lock:
                        conn.send_all(frame(SETTINGS, FLAG_ACK, 0))
                conn.server_settings_seen.set()
            elif ftype == PING and not flags & FLAG_ACK:
                with conn.lock:
                    conn.send_all(frame(PING, FLAG_ACK, 0, payload))
            elif ftype == GOAWAY and len(payload) >= 8:
                last, code = struct.unpack_from(">II", payload, 0)
                goaway = {
                    "last_stream_id": last & 0x7FFFFFFF,
                    "error_code": code,
                    "error_name": ERROR_NAMES.get(code, hex(code)),
                    "debug_data": payload[8:200].decode("utf-8", "replace"),
                    "after_s": round(time.monotonic() - conn.t0, 3),
                }
                if conn.goaway is None:
                    conn.goaway = goaway
                if len(conn.goaways) < 10:
                    conn.goaways.append(goaway)
        if tls_closed:
            conn.mark_closed("TLS close_notify from server")
            return


def _check_loopback(host):
    if host not in LOOPBACK and not host.startswith("127."):
        raise ValueError(f"refusing a non-loopback host {host!r}: loopback only")


def attack(port, host="127.0.0.1", seconds=3.0, streams=0, batch=100,
           ack_settings=True, end_stream=False, linger_s=1.0, path=PREDICT_PATH,
           on_send_end=None, tls=False, server_name=None):
    """One rapid-reset connection; returns a dict of figures.

    seconds: how long to send (at most MAX_SECONDS); streams: stop after this many
    (0: no count bound); batch: streams written per send; ack_settings: ACK the server's
    SETTINGS (without the ACK its MAX_CONCURRENT_STREAMS never applies); end_stream: set
    END_STREAM on HEADERS; linger_s: how long to keep reading after the last stream, to
    see a GOAWAY or the close; on_send_end: called with no argument when the last
    stream has been written (measure() samples the server there); tls: speak TLS
    (ALPN h2, the certificate not checked; ValueError unless the server picks h2);
    server_name: the TLS SNI (default none)."""
    _check_loopback(host)
    seconds = min(float(seconds), MAX_SECONDS)
    if seconds <= 0 and streams <= 0:
        raise ValueError("bound the attack: --seconds and/or --streams")
    if seconds <= 0:
        seconds = MAX_SECONDS
    max_streams = (MAX_STREAM_ID + 1) // 2
    streams = min(streams, max_streams) if streams > 0 else max_streams
    batch = max(1, min(int(batch), 10000))

    sock = socket.create_connection((host, port), timeout=5)
    sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    session = None
    if tls:
        try:
            session = _Tls(sock, server_name)
        except BaseException:
            sock.close()
            raise
        if session.alpn != "h2":
            sock.close()
            raise ValueError(f"TLS to {host}:{port}: ALPN chose {session.alpn!r}, not h2")
    sock.settimeout(None)
    conn = _Connection(sock, ack_settings, session)
    reader = threading.Thread(target=_reader, args=(conn,), daemon=True)
    result = {"host": host, "port": port, "seconds_asked": seconds,
              "ack_settings": ack_settings, "end_stream": end_stream, "tls": bool(tls)}
    if session is not None:
        result.update(tls_version=session.version, alpn=session.alpn)
    sent, next_id, unit = 0, 1, 0
    t_start = t_end = time.monotonic()
    try:
        with conn.lock:
            # SETTINGS_ENABLE_PUSH = 0
            ok = conn.send_all(PREFACE + frame(SETTINGS, 0, 0, struct.pack(">HI", 2, 0)))
        reader.start()
        conn.server_settings_seen.wait(2.0)
        if ack_settings:
            time.sleep(0.05)  # let the reader's ACK go out first

        # One batch: `batch` x (HEADERS + RST_STREAM), stream ids patched in place.
        block = request_headers(f"{host}:{port}", path, "https" if tls else "http")
        hflags = FLAG_END_HEADERS | (FLAG_END_STREAM if end_stream else 0)
        one = frame(HEADERS, hflags, 1, block) + frame(RST_STREAM, 0, 1,
                                                       struct.pack(">I", CANCEL))
        unit = len(one)
        h_id_off, r_id_off = 5, 9 + len(block) + 5
        template = bytearray(one * batch)
        t_start = time.monotonic()
        deadline = t_start + seconds
        while ok and sent < streams and not conn.closed_by_server:
            if time.monotonic() >= deadline:
                break
            n = min(batch, streams - sent)
            if n < batch:
                template = bytearray(one * n)
            for i in range(n):
                sid = next_id + 2 * i
                struct.pack_into(">I", template, i * unit + h_id_off, sid)
                struct.pack_into(">I", template, i * unit + r_id_off, sid)
            with conn.lock:
                ok = conn.send_all(template, deadline=deadline)
            if ok is None:  # not writable before the deadline
                result["send_stalled_at_deadline"] = True
                ok = True
                break
            if ok:
                sent += n
                next_id += 2 * n
        t_end = time.monotonic()
        if on_send_end is not None:
            on_send_end()
        # Tell the server we are done, then read for a while.
        if not conn.closed_by_server:
            with conn.lock:
                conn.send_all(frame(GOAWAY, 0, 0, struct.pack(">II", 0, 0)),
                              deadline=time.monotonic() + 0.5)
        until = time.monotonic() + linger_s
        while time.monotonic() < until and not conn.closed_by_server:
            time.sleep(0.02)
    finally:
        conn.stop.set()
        if reader.is_alive():
            reader.join(1.0)
        try:
            sock.close()
        except OSError:
            pass
    elapsed = max(1e-9, t_end - t_start)
    result.update({
        "streams_sent": sent,
        "last_stream_id": max(0, next_id - 2),
        "bytes_sent_per_stream": unit,
        "send_seconds": round(elapsed, 3),
        "streams_per_second": round(sent / elapsed),
        "server_settings": conn.server_settings,
        "frames_received": conn.frames_received,
        "bytes_received": conn.bytes_received,
        "attack_ended_after_s": round(t_end - conn.t0, 3),
        "goaway": conn.goaway,  # after_s: since the connection was opened
        "goaways": conn.goaways,
        "closed_by_server": conn.closed_by_server,
        "close_reason": conn.close_reason,
        "send_error": conn.send_error,
    })
    return result


# ---------------------------------------------------------------------------
# The server process, from /proc
# ---------------------------------------------------------------------------

_CLK_TCK = os.sysconf("SC_CLK_TCK")


def proc_sample(pid):
    """CPU seconds (utime + stime), VmRSS and VmHWM (kB) and thread count of a process."""
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    # fields[0] is field 3 (state): utime is field 14, stime field 15.
    cpu_s = (int(fields[11]) + int(fields[12])) / _CLK_TCK
    status = {}
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            key, _, value = line.partition(":")
            status[key] = value.strip()
    kb = lambda key: int(status.get(key, "0 kB").split()[0])  # noqa: E731
    return {"t": time.monotonic(), "cpu_s": cpu_s, "rss_kb": kb("VmRSS"),
            "hwm_kb": kb("VmHWM"), "threads": int(status.get("Threads", "0"))}


# ---------------------------------------------------------------------------
# A normal call still answering
# ---------------------------------------------------------------------------

def tls_credentials(ca_file, server_name="localhost"):
    """(credentials, channel options) of a TLS channel that trusts the certificate(s) in
    ca_file and checks the name server_name (a self-signed one's CN or SAN) whatever
    the address dialled: for health_latency, HealthProbe and measure()."""
    import grpc
    with open(ca_file, "rb") as f:
        credentials = grpc.ssl_channel_credentials(root_certificates=f.read())
    return credentials, (("grpc.ssl_target_name_override", server_name),)


def _channel(address, credentials=None, options=()):
    import grpc
    if credentials is None:
        return grpc.insecure_channel(address, options=list(options))
    return grpc.secure_channel(address, credentials, options=list(options))


def health_latency(address, timeout_s=1.0, channel=None, credentials=None, options=()):
    """One grpc.health.v1.Health/Check (service ""): (seconds, status or error name).
    Status 1 is SERVING. Without a channel, one of its own: cleartext, or TLS with
    credentials (and options, see tls_credentials). Needs python3-grpcio."""
    import grpc
    own = channel is None
    if own:
        channel = _channel(address, credentials, options)
    try:
        call = channel.unary_unary(HEALTH_PATH, request_serializer=None,
                                   response_deserializer=None)
        t = time.monotonic()
        try:
            raw = call(b"", timeout=timeout_s)  # HealthCheckRequest{} is empty
        except grpc.RpcError as e:
            return time.monotonic() - t, e.code().name
        dt = time.monotonic() - t
        # HealthCheckResponse{status = 1 (varint)}: b"\x08\x01" when SERVING.
        status = raw[1] if len(raw) >= 2 and raw[0] == 0x08 else 0
        return dt, status
    finally:
        if own:
            channel.close()


class HealthProbe:
    """Health/Check every interval_s on its own connection, in a thread."""

    def __init__(self, address, interval_s=0.1, timeout_s=1.0, credentials=None,
                 options=()):
        self.address, self.interval_s, self.timeout_s = address, interval_s, timeout_s
        # Its own subchannel: not sharing a connection with any other channel.
        self.channel = _channel(address, credentials,
                                (("grpc.use_local_subchannel_pool", 1),) + tuple(options))
        self.samples = []
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def _run(self):
        while not self._stop.is_set():
            t = time.monotonic()
            self.samples.append(health_latency(self.address, self.timeout_s, self.channel))
            self._stop.wait(max(0.0, self.interval_s - (time.monotonic() - t)))

    def __enter__(self):
        health_latency(self.address, 5.0, self.channel)  # connect first
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join(self.timeout_s + 1)
        self.channel.close()
        return False

    def summary(self):
        return summarize_health(self.samples, self.timeout_s)


def summarize_health(samples, timeout_s=1.0):
    lat = sorted(s for s, status in samples if status == 1)
    failed = [status for _, status in samples if status != 1]
    pick = lambda q: round(lat[min(len(lat) - 1, int(q * len(lat)))] * 1000, 1)  # noqa
    return {"calls": len(samples), "serving": len(lat), "failed": len(failed),
            "failures": sorted(set(map(str, failed))),
            "p50_ms": pick(0.5) if lat else None, "p99_ms": pick(0.99) if lat else None,
            "max_ms": round(lat[-1] * 1000, 1) if lat else None,
            f"all_within_{timeout_s:g}s": not failed and (not lat or lat[-1] < timeout_s)}


# ---------------------------------------------------------------------------
# Measurement
# ---------------------------------------------------------------------------

def measure(port, pid, seconds=3.0, streams=0, settle_s=5.0, health=True,
            health_address=None, health_credentials=None, health_options=(), **attack_kw):
    """Attack a running server on 127.0.0.1:port and measure its process pid: CPU
    seconds during the attack and the settle_s after it, RSS before / right after /
    settle_s after, health latency during the attack and after it.

    Health goes to health_address (default: the attacked port), cleartext or with
    health_credentials and health_options (tls_credentials); pid may be a server behind
    the attacked port (a front proxy: attack_kw tls=True)."""
    address = health_address or f"127.0.0.1:{port}"
    hkw = {"credentials": health_credentials, "options": health_options}
    if health:
        # Warm: the first call's costs are not the attack's.
        health_latency(address, 5.0, **hkw)
    before = proc_sample(pid)
    at_end = []
    attack_kw["on_send_end"] = lambda: at_end.append(proc_sample(pid))
    if health:
        probe = HealthProbe(address, **hkw)
        with probe:
            figures = attack(port, seconds=seconds, streams=streams, **attack_kw)
        during = probe.summary()
    else:
        figures, during = attack(port, seconds=seconds, streams=streams, **attack_kw), None
    after = proc_sample(pid)
    after_health = None
    if health:
        dt, status = health_latency(address, 1.0, **hkw)
        after_health = {"ms": round(dt * 1000, 1), "status": status}
    time.sleep(settle_s)
    settled = proc_sample(pid)
    settled_health = None
    if health:
        dt, status = health_latency(address, 1.0, **hkw)
        settled_health = {"ms": round(dt * 1000, 1), "status": status}
    end = at_end[0] if at_end else after
    wall = end["t"] - before["t"]
    figures["server"] = {
        # While streams were being sent; then from there to the end of the linger and
        # the health probe; then the settle_s after.
        "cpu_s_attack": round(end["cpu_s"] - before["cpu_s"], 2),
        "attack_wall_s": round(wall, 2),
        "cores_busy": round((end["cpu_s"] - before["cpu_s"]) / wall, 2),
        "cpu_s_linger": round(after["cpu_s"] - end["cpu_s"], 2),
        "rss_mb_send_end": round(end["rss_kb"] / 1024, 1),
        f"cpu_s_next_{settle_s:g}s": round(settled["cpu_s"] - after["cpu_s"], 2),
        "rss_mb_before": round(before["rss_kb"] / 1024, 1),
        "rss_mb_after": round(after["rss_kb"] / 1024, 1),
        f"rss_mb_after_{settle_s:g}s": round(settled["rss_kb"] / 1024, 1),
        "hwm_mb": round(settled["hwm_kb"] / 1024, 1),
        "threads_before": before["threads"], "threads_after": after["threads"],
        "alive": os.path.exists(f"/proc/{pid}"),
    }
    figures["health_during"] = during
    figures["health_right_after"] = after_health
    figures[f"health_after_{settle_s:g}s"] = settled_health
    return figures


def measure_spawned(binary, seconds=3.0, extra_args=(), proxy=False, **kw):
    """measure() against a fresh luxpose-server (tests/python/server.py) that is always
    stopped afterwards. proxy: put deploy/haproxy.cfg in front of it (a throwaway
    certificate, tests/python/front_proxy.py), attack the proxy over TLS and probe
    health through it; figures["proxy"] has the proxy's CPU and RSS."""
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from server import LuxposeServer
    with LuxposeServer(binary, extra_args=extra_args) as srv:
        port = int(srv.address.rsplit(":", 1)[1])
        if not proxy:
            time.sleep(1.0)  # idle baseline
            figures = measure(port, srv.proc.pid, seconds=seconds, **kw)
            figures["server"]["alive"] = srv.running()
            return figures
        import shutil
        import tempfile
        from front_proxy import CERT_NAME, FrontProxy, make_cert
        directory = tempfile.mkdtemp(prefix="luxpose-proxy-")
        try:
            cert, bundle = make_cert(directory)
            credentials, options = tls_credentials(cert, CERT_NAME)
            with FrontProxy(srv.address, bundle, directory) as front:
                time.sleep(1.0)  # idle baseline
                before = proc_sample(front.proc.pid)
                figures = measure(front.port, srv.proc.pid, seconds=seconds,
                                  health_address=front.address,
                                  health_credentials=credentials, health_options=options,
                                  tls=True, **kw)
                after = proc_sample(front.proc.pid)
                figures["server"]["alive"] = srv.running()
                figures["proxy"] = {"cpu_s": round(after["cpu_s"] - before["cpu_s"], 2),
                                    "rss_mb_before": round(before["rss_kb"] / 1024, 1),
                                    "rss_mb_after": round(after["rss_kb"] / 1024, 1),
                                    "alive": front.running()}
                return figures
        finally:
            shutil.rmtree(directory, ignore_errors=True)


def _row(run, f):
    s, h = f["server"], f.get("health_during") or {}
    g = f["goaway"]
    goaway = f"{g['error_name']} {g['debug_data']!r}" if g else "no"
    return (f"{run:>3} {f['streams_sent']:>8} {f['streams_per_second']:>7} "
            f"{goaway:<14} {str(f['closed_by_server']):<6} {s['cpu_s_attack']:>6} "
            f"{s['rss_mb_before']:>7} {s['rss_mb_after']:>7} "
            f"{s[[k for k in s if k.startswith('rss_mb_after_')][0]]:>7} "
            f"{str(h.get('p50_ms')):>7} {str(h.get('max_ms')):>7} {h.get('failed', '-')!s:>5}"
            + (f" {f['proxy']['cpu_s']:>6} {f['proxy']['rss_mb_after']:>6}"
               if "proxy" in f else ""))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    target = p.add_mutually_exclusive_group(required=True)
    target.add_argument("--port", type=int, help="a server already on 127.0.0.1:PORT")
    target.add_argument("--spawn", metavar="BINARY",
                        help="start luxpose-server BINARY (temp db, free port), measure "
                             "it, stop it")
    p.add_argument("--host", default="127.0.0.1", help="loopback only")
    p.add_argument("--seconds", type=float, default=3.0,
                   help=f"attack duration (default 3, at most {MAX_SECONDS:g})")
    p.add_argument("--streams", type=int, default=0, help="stop after N streams (0: none)")
    p.add_argument("--batch", type=int, default=100, help="streams per write (default 100)")
    p.add_argument("--no-settings-ack", action="store_true",
                   help="never ACK the server SETTINGS (its stream limit then never applies)")
    p.add_argument("--end-stream", action="store_true", help="END_STREAM on each HEADERS")
    p.add_argument("--tls", action="store_true",
                   help="attack over TLS (ALPN h2, certificate not checked): a TLS front "
                        "proxy such as deploy/haproxy.cfg's")
    p.add_argument("--server-name", default=None,
                   help="with --tls: the SNI sent; with --ca: the name checked "
                        "(default localhost)")
    p.add_argument("--pid", type=int, help="with --port: measure this server process")
    p.add_argument("--health", action="store_true",
                   help="with --port --pid: probe grpc health during and after")
    p.add_argument("--health-port", type=int,
                   help="with --health: probe 127.0.0.1:PORT instead of --port (e.g. the "
                        "server behind the proxy)")
    p.add_argument("--ca", metavar="PEM",
                   help="with --health: probe over TLS trusting this certificate (e.g. the "
                        "proxy's self-signed one)")
    p.add_argument("--settle", type=float, default=5.0,
                   help="seconds to wait before the last RSS sample (default 5)")
    p.add_argument("--runs", type=int, default=1, help="with --spawn: fresh servers in turn")
    p.add_argument("--proxy", action="store_true",
                   help="with --spawn: deploy/haproxy.cfg's HAProxy in front (a throwaway "
                        "certificate); attack it over TLS, probe health through it")
    p.add_argument("--server-arg", action="append", default=[],
                   help="with --spawn: one more luxpose-server argument (repeatable)")
    p.add_argument("--json", action="store_true", help="print the figures as JSON")
    a = p.parse_args(argv)
    kw = dict(streams=a.streams, batch=a.batch, ack_settings=not a.no_settings_ack,
              end_stream=a.end_stream)
    if a.tls:
        kw.update(tls=True, server_name=a.server_name)
    if a.tls and a.spawn:
        p.error("--tls attacks a TLS port: --port (a front proxy, or a server with "
                "--tls-cert), or --spawn with --proxy")
    if a.proxy and not a.spawn:
        p.error("--proxy goes with --spawn")
    if a.tls and a.health and not (a.ca or a.health_port):
        p.error("--tls --health: give --ca PEM (probe over TLS) or --health-port PORT")
    try:
        _check_loopback(a.host)
    except ValueError as e:
        p.error(str(e))
    results = []
    if a.spawn:
        for _ in range(max(1, a.runs)):
            results.append(measure_spawned(a.spawn, a.seconds, extra_args=a.server_arg,
                                           proxy=a.proxy, settle_s=a.settle, **kw))
    elif a.pid:
        hkw = {}
        if a.health_port:
            hkw["health_address"] = f"127.0.0.1:{a.health_port}"
        if a.ca:
            hkw["health_credentials"], hkw["health_options"] = tls_credentials(
                a.ca, a.server_name or "localhost")
        results.append(measure(a.port, a.pid, a.seconds, settle_s=a.settle,
                               health=a.health, **hkw, **kw))
    else:
        results.append(attack(a.port, host=a.host, seconds=a.seconds, **kw))
    if a.json or "server" not in results[0]:
        print(json.dumps(results if len(results) > 1 else results[0], indent=2))
        return 0
    print("run  streams  per_s   goaway         closed  cpu_s  rss_MB  after  +settle "
          "hp50_ms hmax_ms hfail" + (" px_cpu  px_MB" if a.proxy else ""))
    for i, f in enumerate(results, 1):
        print(_row(i, f))
    return 0


if __name__ == "__main__":
    sys.exit(main())
