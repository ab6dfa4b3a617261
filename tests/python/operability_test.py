"""Operability under abuse, as an outside client sees it: idle connections do not block
a metrics scrape, unknown method paths mint no metric series, health answers for every
luxpose service by name."""

import re
import socket
import sys
import time
import unittest
import urllib.request

import grpc

from support import HEALTH_SERVING, SERVER_BIN, health_check
from server import LuxposeServer
import rapid_reset

SERVICES = ("luxpose.v1.CalibrationService", "luxpose.v1.ModelService",
            "luxpose.v1.PredictionService", "luxpose.v1.DiagnosticsService",
            "luxpose.v1.MonitoringService")


def _varint(data, i):
    value, shift = 0, 0
    while True:
        b = data[i]
        i += 1
        value |= (b & 0x7F) << shift
        shift += 7
        if not b & 0x80:
            return value, i


class OperabilityTest(unittest.TestCase):

    @classmethod
    def setUpClass(cls):
        cls.server = LuxposeServer(SERVER_BIN, metrics=True)
        cls.addClassCleanup(cls.server.stop)
        cls.channel = cls.server.channel()
        cls.addClassCleanup(cls.channel.close)

    def scrape(self, timeout_s=5.0):
        url = f"http://127.0.0.1:{self.server.metrics_port}/metrics"
        with urllib.request.urlopen(url, timeout=timeout_s) as r:
            self.assertEqual(r.status, 200)
            return r.read().decode()

    def test_idle_connections_do_not_block_a_scrape(self):
        idle = [socket.create_connection(("127.0.0.1", self.server.metrics_port))
                for _ in range(12)]
        try:
            start = time.monotonic()
            text = self.scrape()
            self.assertIn("luxpose_rpc_requests_total", text)
            self.assertLess(time.monotonic() - start, 5.0)
        finally:
            for s in idle:
                s.close()

    def test_128_idle_connections_delay_a_scrape_under_a_second(self):
        # Each idle connection holds one of 64 exposer threads for the 50 ms request
        # timeout, ahead of the scrape: about 0.1 s here (16 s with 16 threads and 2 s).
        idle = []
        self.addCleanup(lambda: [s.close() for s in idle])
        for _ in range(128):
            idle.append(socket.create_connection(("127.0.0.1", self.server.metrics_port)))
        seconds = []
        for _ in range(3):
            start = time.monotonic()
            self.assertIn("luxpose_runs_stored", self.scrape(timeout_s=30.0))
            seconds.append(time.monotonic() - start)
        print(f"\n  128 idle connections: scrapes took "
              f"{', '.join(f'{s:.3f}' for s in seconds)} s", file=sys.stderr)
        for s in seconds:
            self.assertLess(s, 1.0, seconds)

    def test_unknown_methods_share_one_label(self):
        for i in range(20):
            call = self.channel.unary_unary(f"/luxpose.v1.Nope{i}/Call{i}",
                                            request_serializer=lambda b: b,
                                            response_deserializer=lambda b: b)
            with self.assertRaises(grpc.RpcError) as caught:
                call(b"", timeout=5)
            self.assertEqual(caught.exception.code(), grpc.StatusCode.UNIMPLEMENTED)
        text = self.scrape()
        self.assertNotIn("Nope", text)
        series = [line for line in text.splitlines()
                  if line.startswith("luxpose_rpc_requests_total{") and
                  'method="unknown"' in line]
        self.assertEqual(len(series), 1, series)
        self.assertTrue(series[0].endswith(" 20"), series[0])

    def reflect(self, field, value):
        """One ServerReflectionInfo request (field 4: file_containing_symbol, 7:
        list_services), hand-encoded; the response's field numbers and raw bytes."""
        data = value.encode()
        request = bytes([field << 3 | 2, len(data)]) + data
        call = self.channel.stream_stream(
            "/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo",
            request_serializer=None, response_deserializer=None)
        (raw,) = list(call(iter([request]), timeout=5))
        fields, i = set(), 0
        while i < len(raw):
            tag, i = _varint(raw, i)
            size, i = _varint(raw, i)  # every field of the response is length-delimited
            fields.add(tag >> 3)
            i += size
        return fields, raw

    def test_reflection_describes_every_service_served(self):
        fields, raw = self.reflect(7, "*")
        self.assertIn(6, fields, "no list_services_response")
        for name in SERVICES + ("grpc.health.v1.Health",):
            with self.subTest(service=name):
                self.assertIn(name.encode(), raw)
                fields, _ = self.reflect(4, name)
                self.assertIn(4, fields, f"no file descriptor for {name}")
                self.assertNotIn(7, fields, f"reflection answered an error for {name}")

    def test_health_answers_for_every_service_by_name(self):
        self.assertEqual(health_check(self.channel, ""), HEALTH_SERVING)
        for name in SERVICES:
            with self.subTest(service=name):
                self.assertEqual(health_check(self.channel, name), HEALTH_SERVING)


class RapidResetTest(unittest.TestCase):
    """HTTP/2 rapid reset (CVE-2023-44487) on loopback, bounded to 2 s and 30,000
    streams: gRPC 1.51 has no defence against it (docs/security.md), so this checks what
    luxpose promises instead: the server survives, answers again once the attack stops,
    and its metrics show the attack (every reset stream counts as one UNIMPLEMENTED
    call), which the deployment's alert rule watches."""

    def test_the_server_survives_and_the_attack_shows_in_metrics(self):
        server = LuxposeServer(SERVER_BIN, metrics=True)
        self.addCleanup(server.stop)
        pid = server.proc.pid
        before = rapid_reset.proc_sample(pid)
        figures = rapid_reset.attack(int(server.address.rsplit(':', 1)[1]), seconds=2.0,
                                     streams=30000)
        sent = figures["streams_sent"]
        self.assertGreater(sent, 1000, figures)
        channel = server.channel()
        self.addCleanup(channel.close)
        deadline = time.monotonic() + 90
        while True:
            try:
                self.assertEqual(health_check(channel, ""), HEALTH_SERVING)
                break
            except grpc.RpcError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.2)
        recovered_s = time.monotonic() - (deadline - 90)
        after = rapid_reset.proc_sample(pid)
        self.assertTrue(server.running(), "the server died")
        url = f"http://127.0.0.1:{server.metrics_port}/metrics"
        counted = 0.0
        while time.monotonic() < deadline:
            with urllib.request.urlopen(url, timeout=5) as r:
                text = r.read().decode()
            m = re.search(r'luxpose_rpc_requests_total\{[^}]*code="UNIMPLEMENTED"[^}]*'
                          r'method="luxpose.v1.PredictionService/Predict"[^}]*\} (\S+)', text)
            counted = float(m.group(1)) if m else 0.0
            if counted >= 0.9 * sent:
                break
            time.sleep(0.5)
        self.assertGreaterEqual(counted, 0.9 * sent, "the attack does not show in metrics")
        print(f"\n  rapid reset: {sent} streams in {figures['send_seconds']:.1f} s, "
              f"GOAWAY {figures.get('goaway') is not None}; server CPU "
              f"{after['cpu_s'] - before['cpu_s']:.1f} s, RSS {before['rss_kb'] // 1024} -> "
              f"{after['rss_kb'] // 1024} MB; health again {recovered_s:.1f} s after; "
              f"{counted:.0f} counted as UNIMPLEMENTED", file=sys.stderr)


if __name__ == "__main__":
    unittest.main()
