"""What the refusal suites share (refusals_test.py, refusal_guards_test.py): the cameras
they register, the measurements they send, and assertions on a failed call's
google.rpc.Status and ErrorInfo, read with the suite's own google.rpc stubs."""

import re
import struct
import zlib

import grpc

from support import ClientTestCase, pb, read_run_csv

from google.rpc import error_info_pb2, status_pb2  # noqa: E402 (support's sys.path)

Code = grpc.StatusCode
DOMAIN = "luxpose.v1"
CAMERA = "acteck-cw760"
FRESH = "untrained"
VISION = "vision-cam"
SKIPPING = "skipping-cam"
LEGACY = "legacy-cam"
MARKER_ID = 3
MAX_FRAME_BYTES = 4096
OUTSIDE = ("OUTSIDE_LUX_SPAN", "OUTSIDE_DEPTH_SPAN", "OUTSIDE_IMAGE_SPAN",
           "OUTSIDE_LATERAL_SPAN")


def measurement(x=-10.7, y=33.3, z=547.0, lux=185.0):
    return pb.Measurement(x_mm=x, y_mm=y, z_mm=z, lux=lux)


def run_measurements():
    return [measurement(r["measured_x_mm"], r["measured_y_mm"], r["measured_z_mm"],
                        r["lux"]) for r in read_run_csv()]


def png(width, height, gray=255):
    """An 8-bit gray PNG of one shade."""
    def chunk(kind, data):
        return (struct.pack(">I", len(data)) + kind + data
                + struct.pack(">I", zlib.crc32(kind + data)))
    rows = b"".join(b"\x00" + bytes([gray]) * width for _ in range(height))
    return (b"\x89PNG\r\n\x1a\n"
            + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b""))


def shortest(v):
    """The shortest decimal text that reads back as v, as the server writes numbers."""
    text = repr(float(v))
    return text[:-2] if text.endswith(".0") else text


def status_details(err):
    """(google.rpc.Status, google.rpc.ErrorInfo) of a failed call, or AssertionError."""
    found = [v for k, v in (err.trailing_metadata() or ()) if k == "grpc-status-details-bin"]
    if len(found) != 1:
        raise AssertionError(f"{err.code().name} ({err.details()[:120]}): "
                             f"{len(found)} grpc-status-details-bin trailers")
    status = status_pb2.Status.FromString(found[0])
    infos = []
    for detail in status.details:
        info = error_info_pb2.ErrorInfo()
        if detail.Is(error_info_pb2.ErrorInfo.DESCRIPTOR) and detail.Unpack(info):
            infos.append(info)
    if len(status.details) != 1 or len(infos) != 1:
        raise AssertionError(f"details hold {len(status.details)} entries, "
                             f"{len(infos)} ErrorInfo: {status}")
    return status, infos[0]


def metric(text, name, **labels):
    """The sum of a metric's series whose labels include `labels`."""
    total = 0.0
    for line in text.splitlines():
        m = re.match(rf"{re.escape(name)}(?:\{{(.*)\}})? (\S+)$", line)
        if not m:
            continue
        have = dict(re.findall(r'(\w+)="([^"]*)"', m.group(1) or ""))
        if all(have.get(k) == v for k, v in labels.items()):
            total += float(m.group(2))
    return total


class _ErrorInfoCase(ClientTestCase):
    """Assertions on a failed call's status details."""

    def assertReason(self, err, code, reason, **metadata):
        """err failed with code, a bounded message and ErrorInfo(reason, domain
        luxpose.v1) whose metadata holds every given key=value. Returns the metadata."""
        self.check_error(err, code)
        status, info = status_details(err)
        self.assertEqual(status.code, code.value[0], "google.rpc.Status.code")
        self.assertEqual(status.message, err.details(), "google.rpc.Status.message")
        self.assertEqual(info.domain, DOMAIN)
        self.assertEqual(info.reason, reason, f"{err.details()[:200]} {dict(info.metadata)}")
        for key, value in metadata.items():
            self.assertEqual(info.metadata.get(key), value,
                             f"metadata {key}: {dict(info.metadata)}")
        return dict(info.metadata)

    def assertFails(self, code, reason, call, *args, **metadata):
        """call(*args) fails (a stream when its answers are read) as assertReason says."""
        with self.assertRaises(grpc.RpcError) as ctx:
            result = call(*args, timeout=20)
            if hasattr(result, "__iter__") and not hasattr(result, "ListFields"):
                list(result)
        return self.assertReason(ctx.exception, code, reason, **metadata)

    def assertOutside(self, meta, value=None):
        """An outside-span refusal's facts: the value outside [lo, hi], each number in
        shortest round-trip text, the version and the 0-based range."""
        for key in ("axis", "value", "lo", "hi", "version", "range"):
            self.assertIn(key, meta, meta)
        for key in ("value", "lo", "hi"):
            self.assertEqual(meta[key], shortest(float(meta[key])), f"{key}: {meta}")
        lo, hi, v = float(meta["lo"]), float(meta["hi"]), float(meta["value"])
        self.assertLess(lo, hi, meta)
        self.assertTrue(v < lo or v > hi, f"value inside [lo, hi]: {meta}")
        if value is not None:
            self.assertAlmostEqual(v, value, delta=1e-9 * max(1.0, abs(value)))
        self.assertGreaterEqual(int(meta["version"]), 1)
        self.assertGreaterEqual(int(meta["range"]), 0)

    # -- one measurement on each prediction RPC ----------------------------------------

    def paths(self, camera, m, **kwargs):
        """(name, call) for Predict, PredictBatch and PredictStream of one measurement;
        each call(timeout) returns the answer or raises."""
        req = pb.PredictRequest(camera_id=camera, measurement=m, **kwargs)
        return [
            ("Predict", lambda timeout: self.predict.Predict(req, timeout=timeout)),
            ("PredictBatch", lambda timeout: self.predict.PredictBatch(
                pb.PredictBatchRequest(camera_id=camera, measurements=[m], **kwargs),
                timeout=timeout).predictions[0]),
            ("PredictStream", lambda timeout: list(self.predict.PredictStream(
                iter([req]), timeout=timeout))[0]),
        ]

    def assertEveryPathFails(self, code, reason, camera, m, request=None, per_item=True,
                             **metadata):
        """The same reason and metadata (holding every given key=value) on all three
        paths, the requests with the fields of `request`. PredictBatch adds index 0
        where the measurement failed (per_item), none where the batch did before any
        measurement was looked at (no such camera, version, model; a bad confidence).
        Returns Predict's metadata."""
        seen = {}
        for name, call in self.paths(camera, m, **(request or {})):
            with self.subTest(rpc=name, reason=reason):
                meta = self.assertFails(code, reason, call, **metadata)
                if name == "PredictBatch":
                    self.assertEqual(meta.pop("index", None), "0" if per_item else None,
                                     meta)
                seen[name] = meta
        self.assertEqual(len({tuple(sorted(m.items())) for m in seen.values()}), 1, seen)
        return seen.get("Predict", {})
