"""The front proxy of deploy/haproxy.cfg, as a client sees it: HAProxy ends TLS (HTTP/2,
ALPN h2) and forwards gRPC as h2c to a luxpose-server on loopback, and an HTTP/2 rapid
reset (CVE-2023-44487) at the proxy no longer reaches the server.

The proxy runs the shipped file as it is, in the foreground (`haproxy -db`), with its
environment pointing it at the test's server and a throwaway self-signed certificate
made with openssl in a temporary directory (tests/python/front_proxy.py). Everything
is on 127.0.0.1, on free ports, and every process is stopped in cleanup. Skipped only
where haproxy is not installed (scripts/setup installs it)."""

import re
import shutil
import sys
import tempfile
import time
import unittest
import urllib.request

import grpc

from support import HEALTH_SERVING, SANITIZED, SERVER_BIN, health_check
from server import LuxposeServer
from front_proxy import CERT_NAME, HAPROXY, FrontProxy, make_cert
import rapid_reset

ATTACK_S = 2.5  # at the proxy
END_STREAM_S = 1.5  # at the proxy, with END_STREAM on each HEADERS
STRAIGHT_S, STRAIGHT_STREAMS = 2.0, 30000  # straight at the server, as RapidResetTest
RSS_LIMIT_MB = 150
REQUESTS_PER_CONNECTION = 2000  # deploy/haproxy.cfg's default, requests a second


def reset_streams_served(server):
    """Reset streams the server took as calls: each counts as one UNIMPLEMENTED Predict
    in luxpose_rpc_requests_total (see RapidResetTest)."""
    url = f"http://127.0.0.1:{server.metrics_port}/metrics"
    with urllib.request.urlopen(url, timeout=5) as r:
        text = r.read().decode()
    m = re.search(r'luxpose_rpc_requests_total\{[^}]*code="UNIMPLEMENTED"[^}]*'
                  r'method="luxpose.v1.PredictionService/Predict"[^}]*\} (\S+)', text)
    return int(float(m.group(1))) if m else 0


def mb(sample, key="rss_kb"):
    return round(sample[key] / 1024, 1)


def attack_for(port, seconds, **kw):
    """Rapid reset over TLS at a proxy for `seconds`, on a new connection whenever the
    proxy ends one: streams sent, connections made, connections refused."""
    sent, connections, refused = 0, 0, 0
    end = time.monotonic() + seconds
    while time.monotonic() < end - 0.1:
        try:
            figures = rapid_reset.attack(port, seconds=end - time.monotonic(), tls=True,
                                         linger_s=0.2, **kw)
        except (OSError, ValueError):
            refused += 1  # a connection the proxy would not take
            time.sleep(0.05)
            continue
        connections += 1
        sent += figures["streams_sent"]
    return sent, connections, refused


def health(h):
    return f"p50 {h['p50_ms']} ms, max {h['max_ms']} ms, {h['serving']}/{h['calls']} SERVING"


@unittest.skipUnless(HAPROXY, "haproxy is not installed (scripts/setup installs it)")
class FrontProxyTest(unittest.TestCase):

    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="luxpose-proxy-")
        cls.addClassCleanup(shutil.rmtree, cls.dir, True)
        cls.cert, cls.bundle = make_cert(cls.dir)
        cls.credentials, cls.tls_options = rapid_reset.tls_credentials(cls.cert, CERT_NAME)

    def start_server(self):
        server = LuxposeServer(SERVER_BIN, metrics=True)
        self.addCleanup(server.stop)
        return server

    def start_proxy(self, server):
        proxy = FrontProxy(server.address, self.bundle, self.dir)
        self.addCleanup(proxy.stop)
        return proxy

    def assertRssHeld(self, before, after, what):
        """The server's peak RSS stays under RSS_LIMIT_MB. Not under the sanitizers:
        there the server's memory is ASan's allocator's (its quarantine holds what a
        thousand served calls freed, 180 MB measured), not the server's; the plain
        build's run of this test checks it, and both check what reached the server."""
        if SANITIZED:
            return
        self.assertLess(mb(after, "hwm_kb"), RSS_LIMIT_MB,
                        f"server RSS peaked at {mb(after, 'hwm_kb')} MB {what}")

    def tls_channel(self, proxy):
        channel = grpc.secure_channel(proxy.address, self.credentials,
                                      options=list(self.tls_options))
        self.addCleanup(channel.close)
        return channel

    def test_grpc_health_through_the_proxy_over_tls(self):
        server = self.start_server()
        proxy = self.start_proxy(server)
        self.assertEqual(health_check(self.tls_channel(proxy), ""), HEALTH_SERVING)
        # Only TLS is served to clients: a cleartext HTTP/2 client gets no answer.
        plain = grpc.insecure_channel(proxy.address)
        self.addCleanup(plain.close)
        call = plain.unary_unary("/grpc.health.v1.Health/Check",
                                 request_serializer=None, response_deserializer=None)
        with self.assertRaises(grpc.RpcError) as caught:
            call(b"", timeout=3)
        self.assertEqual(caught.exception.code(), grpc.StatusCode.UNAVAILABLE)
        # A bidirectional stream passes too: reflection's list_services (field 7).
        reflect = self.tls_channel(proxy).stream_stream(
            "/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo",
            request_serializer=None, response_deserializer=None)
        (raw,) = list(reflect(iter([b"\x3a\x01*"]), timeout=5))
        self.assertIn(b"luxpose.v1.PredictionService", raw)

    def test_a_rapid_reset_at_the_proxy_does_not_reach_the_server(self):
        # Through the proxy: the attack over TLS for ATTACK_S, reconnecting if the proxy
        # ends a connection, health probed through the proxy (TLS) and straight at the
        # server all along.
        server = self.start_server()
        proxy = self.start_proxy(server)
        pid = server.proc.pid
        direct = server.address
        rapid_reset.health_latency(proxy.address, 5.0, credentials=self.credentials,
                                   options=self.tls_options)
        rapid_reset.health_latency(direct, 5.0)
        before = rapid_reset.proc_sample(pid)
        proxy_before = rapid_reset.proc_sample(proxy.proc.pid)
        via = rapid_reset.HealthProbe(proxy.address, credentials=self.credentials,
                                      options=self.tls_options)
        straight = rapid_reset.HealthProbe(direct)
        with via, straight:
            sent, connections, refused = attack_for(proxy.port, ATTACK_S)
        via_health, straight_health = via.summary(), straight.summary()
        time.sleep(1.0)  # what reached the server is worked off, or piles up, by now
        after = rapid_reset.proc_sample(pid)
        proxy_after = rapid_reset.proc_sample(proxy.proc.pid)
        reached = reset_streams_served(server)
        self.assertTrue(server.running(), "the server died")
        self.assertTrue(proxy.running(), f"haproxy died: {proxy.log()[-2000:]}")
        self.assertEqual(health_check(self.tls_channel(proxy), ""), HEALTH_SERVING)

        # With END_STREAM on each HEADERS a request is whole at once, so the proxy
        # forwards it; its per-connection request rate is then what bounds the attack.
        es_sent, es_connections, es_refused = attack_for(proxy.port, END_STREAM_S,
                                                         end_stream=True)
        time.sleep(1.0)
        es_after = rapid_reset.proc_sample(pid)
        es_reached = reset_streams_served(server) - reached
        self.assertTrue(server.running(), "the server died")
        self.assertEqual(health_check(self.tls_channel(proxy), ""), HEALTH_SERVING)

        # Straight at the server, the figure to compare with: only measured.
        bare = self.start_server()
        bare_before = rapid_reset.proc_sample(bare.proc.pid)
        with rapid_reset.HealthProbe(bare.address) as bare_probe:
            bare_figures = rapid_reset.attack(int(bare.address.rsplit(":", 1)[1]),
                                              seconds=STRAIGHT_S, streams=STRAIGHT_STREAMS)
        time.sleep(1.0)
        bare_after = rapid_reset.proc_sample(bare.proc.pid)
        bare_health = bare_probe.summary()
        bare_reached = reset_streams_served(bare)
        bare.stop(grace_s=2.0)

        print(f"\n  rapid reset through the proxy (TLS): {sent} streams in {ATTACK_S:g} s on "
              f"{connections} connection(s) ({refused} refused); {reached} reached the "
              f"server; server RSS {mb(before)} -> {mb(after)} MB (peak "
              f"{mb(after, 'hwm_kb')}), CPU {after['cpu_s'] - before['cpu_s']:.1f} s; haproxy "
              f"RSS {mb(proxy_before)} -> {mb(proxy_after)} MB, CPU "
              f"{proxy_after['cpu_s'] - proxy_before['cpu_s']:.1f} s; health via the proxy "
              f"{health(via_health)}, straight {health(straight_health)}\n"
              f"  with END_STREAM: {es_sent} streams in {END_STREAM_S:g} s on "
              f"{es_connections} connection(s) ({es_refused} refused); {es_reached} reached "
              f"the server; server RSS {mb(after)} -> {mb(es_after)} MB (peak "
              f"{mb(es_after, 'hwm_kb')})\n"
              f"  the same attack straight at the server: {bare_figures['streams_sent']} "
              f"streams in {bare_figures['send_seconds']:.1f} s, {bare_reached} served; "
              f"server RSS {mb(bare_before)} -> {mb(bare_after)} MB (peak "
              f"{mb(bare_after, 'hwm_kb')}), CPU "
              f"{bare_after['cpu_s'] - bare_before['cpu_s']:.1f} s; health "
              f"{health(bare_health)}", file=sys.stderr)

        self.assertGreater(sent, 10000, "the attack hardly ran")
        self.assertRssHeld(before, after, "behind the proxy")
        self.assertLessEqual(reached, 0.01 * sent, "reset streams reached the server")
        self.assertRssHeld(before, es_after, "with END_STREAM")
        self.assertLessEqual(es_reached, REQUESTS_PER_CONNECTION * (END_STREAM_S + 1) *
                             es_connections, "the proxy's request rate limit did not hold")
        for name, h in (("through the proxy", via_health), ("straight", straight_health)):
            with self.subTest(health=name):
                self.assertGreater(h["calls"], 5, h)
                self.assertGreaterEqual(h["serving"], 0.8 * h["calls"], h)


if __name__ == "__main__":
    unittest.main()
