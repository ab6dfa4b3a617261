"""Shared pieces of the Python client tests: configuration, the generated stubs, the
bundled run, a dump of the SQLite file, the gRPC health check and status assertions.

Configuration comes from the environment (ctest sets it, see tests/CMakeLists.txt):

  LUXPOSE_PY_PACKAGE   directory holding the luxpose Python package (build/python):
                       its luxpose/v1/*_pb2{,_grpc}.py are generated from proto/
  LUXPOSE_PY_STUBS     directory holding google/rpc/{status,error_info}_pb2.py, the
                       suite's own reading of a failed call's details
  LUXPOSE_EXAMPLES_DIR the repository's examples/ folder
  LUXPOSE_SERVER_BIN   the luxpose-server binary
  LUXPOSECTL_BIN       the luxposectl binary
  LUXPOSE_DATA_DIR     the repository's data/ folder (acteck_cw760.csv)
  LUXPOSE_SANITIZED    1 when the server is built with the sanitizers

Each defaults to the usual place in a checkout built into build/.
"""

import contextlib
import csv
import hashlib
import json
import math
import os
import sqlite3
import subprocess
import sys
import tempfile
import time
import unittest

_HERE = os.path.dirname(os.path.abspath(__file__))
_ROOT = os.path.dirname(os.path.dirname(_HERE))

PACKAGE_DIR = os.environ.get("LUXPOSE_PY_PACKAGE", os.path.join(_ROOT, "build", "python"))
STUBS_DIR = os.environ.get("LUXPOSE_PY_STUBS",
                           os.path.join(_ROOT, "build", "tests", "python_stubs"))
EXAMPLES_DIR = os.environ.get("LUXPOSE_EXAMPLES_DIR", os.path.join(_ROOT, "examples"))
SERVER_BIN = os.environ.get("LUXPOSE_SERVER_BIN",
                            os.path.join(_ROOT, "build", "server", "luxpose-server"))
CTL_BIN = os.environ.get("LUXPOSECTL_BIN",
                         os.path.join(_ROOT, "build", "client", "luxposectl"))
DATA_DIR = os.environ.get("LUXPOSE_DATA_DIR", os.path.join(_ROOT, "data"))
# The server under test was built with AddressSanitizer and UBSan (scripts/sanitize): its
# memory figures mean nothing, and it runs several times slower.
SANITIZED = os.environ.get("LUXPOSE_SANITIZED", "0").upper() in ("1", "ON", "TRUE")
ACTECK_CSV = os.path.join(DATA_DIR, "acteck_cw760.csv")

if not os.path.isfile(os.path.join(PACKAGE_DIR, "luxpose", "v1", "camera_pb2.py")):
    raise ImportError(
        f"no luxpose package in LUXPOSE_PY_PACKAGE={PACKAGE_DIR!r}: build it "
        "(target luxpose_python)")
if not os.path.isfile(os.path.join(STUBS_DIR, "google", "rpc", "status_pb2.py")):
    raise ImportError(
        f"no google.rpc stubs in LUXPOSE_PY_STUBS={STUBS_DIR!r}: build them "
        "(target luxpose_python_stubs)")
for _path in (STUBS_DIR, PACKAGE_DIR):
    if _path not in sys.path:
        sys.path.insert(0, _path)

import grpc  # noqa: E402

from luxpose.wire import pb, pb_grpc  # noqa: E402

from server import LuxposeServer  # noqa: E402,F401

# Upper bound on an error message: it names the field, the value and what is accepted,
# and never echoes unbounded input.
MAX_MESSAGE_CHARS = 400
RPC_TIMEOUT_S = 20.0


# ---------------------------------------------------------------------------
# The bundled real run
# ---------------------------------------------------------------------------

def read_run_csv(path=ACTECK_CSV):
    """The rows of a run CSV as dicts of floats (columns by header name; optional stop)."""
    rows = []
    with open(path, newline="") as f:
        for record in csv.DictReader(f):
            row = {k.strip(): float(v) for k, v in record.items() if k and k.strip() != "stop"}
            if record.get("stop") not in (None, ""):
                row["stop"] = int(record["stop"])
            rows.append(row)
    return rows


def sample_from_row(row):
    s = pb.Sample(
        measured_x_mm=row["measured_x_mm"], measured_y_mm=row["measured_y_mm"],
        measured_z_mm=row["measured_z_mm"], lux=row["lux"],
        true_x_mm=row.get("true_x_mm", 0.0), true_y_mm=row.get("true_y_mm", 0.0),
        true_z_mm=row["true_z_mm"])
    if "stop" in row:
        s.stop = row["stop"]
    return s


def acteck_samples():
    return [sample_from_row(r) for r in read_run_csv()]


# Whether the proto ends an UploadRun stream with a RunEnd message (UploadRunRequest.end,
# carrying samples_sent). The stubs and the server come from the same proto, so the
# suite follows whichever protocol it was built with.
HAS_RUN_END = "end" in pb.UploadRunRequest.DESCRIPTOR.fields_by_name


def end_message(samples_sent):
    return pb.UploadRunRequest(end=pb.RunEnd(samples_sent=samples_sent))


def upload_messages(camera_id, samples, batch_size=16, note="", source_file="", end=True,
                    idempotency_key=""):
    """A header, the samples in batches and, where the proto has it, the end message
    with the count: a complete UploadRun stream. end=False leaves the end off."""
    msgs = [pb.UploadRunRequest(header=pb.RunHeader(
        camera_id=camera_id, note=note, source_file=source_file,
        idempotency_key=idempotency_key))]
    for i in range(0, len(samples), batch_size):
        msgs.append(pb.UploadRunRequest(
            samples=pb.SampleBatch(samples=samples[i:i + batch_size])))
    if end and HAS_RUN_END:
        msgs.append(end_message(len(samples)))
    return msgs


# ---------------------------------------------------------------------------
# The stored state
# ---------------------------------------------------------------------------

COUNTED_TABLES = ("cameras", "runs", "samples", "model_versions", "aliases",
                  "verifications", "verification_answers")


def db_dump(db_path):
    """Tables, row counts, the aliases and runs, and PRAGMA integrity_check of the
    SQLite file, read through a read-only connection while the server runs."""
    con = sqlite3.connect(f"file:{db_path}?mode=ro", uri=True, timeout=10)
    try:
        tables = sorted(r[0] for r in con.execute(
            "SELECT name FROM sqlite_master WHERE type = 'table'"))
        counts = {t: con.execute(f"SELECT count(*) FROM {t}").fetchone()[0]
                  for t in COUNTED_TABLES}
        aliases = sorted(con.execute("SELECT camera_id, name, version FROM aliases"))
        runs = sorted(con.execute("SELECT id, camera_id, sample_count FROM runs"))
        versions = sorted(con.execute("SELECT camera_id, version FROM model_versions"))
        integrity = [r[0] for r in con.execute("PRAGMA integrity_check")]
    finally:
        con.close()
    return {"tables": tables, "counts": counts, "aliases": aliases, "runs": runs,
            "versions": versions, "integrity": integrity}


def describe_change(before, after):
    """What differs between two db_dump()s, in a line."""
    parts = []
    for table in COUNTED_TABLES:
        b, a = before["counts"][table], after["counts"][table]
        if a != b:
            parts.append(f"{table} {b} -> {a}")
    new_runs = sorted(set(after["runs"]) - set(before["runs"]))
    if new_runs:
        parts.append("new runs (id, camera, samples): " + ", ".join(map(str, new_runs)))
    if before["aliases"] != after["aliases"]:
        parts.append(f"aliases {before['aliases']} -> {after['aliases']}")
    if before["tables"] != after["tables"]:
        parts.append(f"tables {before['tables']} -> {after['tables']}")
    return "; ".join(parts) or "no difference"


def api_state(channel):
    """What the API says is stored: cameras (with aliases), runs, versions and
    extrinsics."""
    cal = pb_grpc.CalibrationServiceStub(channel)
    models = pb_grpc.ModelServiceStub(channel)
    state = {}
    for cam in cal.ListCameras(pb.ListCamerasRequest(), timeout=RPC_TIMEOUT_S).cameras:
        runs = cal.ListRuns(pb.ListRunsRequest(camera_id=cam.id), timeout=RPC_TIMEOUT_S)
        versions = models.ListModels(pb.ListModelsRequest(camera_id=cam.id),
                                     timeout=RPC_TIMEOUT_S)
        state[cam.id] = {
            "serving_version": cam.serving_version,
            "aliases": dict(cam.aliases),
            "runs": [(r.id, r.samples) for r in runs.runs],
            "versions": [(v.version, sorted(v.aliases)) for v in versions.versions],
            "extrinsics": cal.GetExtrinsics(pb.ExtrinsicsRequest(camera_id=cam.id),
                                            timeout=RPC_TIMEOUT_S).extrinsics.id,
        }
    return state


# ---------------------------------------------------------------------------
# gRPC health, without grpc_health: HealthCheckRequest {string service = 1;} and
# HealthCheckResponse {ServingStatus status = 1;}, encoded by hand.
# ---------------------------------------------------------------------------

HEALTH_UNKNOWN, HEALTH_SERVING, HEALTH_NOT_SERVING, HEALTH_SERVICE_UNKNOWN = 0, 1, 2, 3
HEALTH_NAMES = {0: "UNKNOWN", 1: "SERVING", 2: "NOT_SERVING", 3: "SERVICE_UNKNOWN"}


def _varint(n):
    out = bytearray()
    while True:
        b = n & 0x7F
        n >>= 7
        if n:
            out.append(b | 0x80)
        else:
            out.append(b)
            return bytes(out)


def encode_health_request(service):
    data = service.encode("utf-8")
    return (b"\x0a" + _varint(len(data)) + data) if data else b""


def decode_health_response(data):
    """The status field (1) of a HealthCheckResponse; 0 when absent."""
    status, i = 0, 0

    def read_varint():
        nonlocal i
        shift, value = 0, 0
        while True:
            if i >= len(data):
                raise ValueError("truncated varint")
            b = data[i]
            i += 1
            value |= (b & 0x7F) << shift
            if not b & 0x80:
                return value
            shift += 7

    while i < len(data):
        key = read_varint()
        field, wire = key >> 3, key & 7
        if wire == 0:
            value = read_varint()
            if field == 1:
                status = value
        elif wire == 1:
            i += 8
        elif wire == 2:
            i += read_varint()
        elif wire == 5:
            i += 4
        else:
            raise ValueError(f"unsupported wire type {wire}")
    return status


def health_check(channel, service="", metadata=None):
    call = channel.unary_unary("/grpc.health.v1.Health/Check",
                               request_serializer=None, response_deserializer=None)
    raw = call(encode_health_request(service), timeout=RPC_TIMEOUT_S, metadata=metadata)
    return decode_health_response(raw)


# ---------------------------------------------------------------------------
# luxposectl
# ---------------------------------------------------------------------------

def run_ctl(address, *args, timeout_s=30):
    """luxposectl --server ADDRESS --json ARGS...; returns (exit code, stdout, stderr)."""
    proc = subprocess.run([CTL_BIN, "--server", address, "--json", *args],
                          capture_output=True, text=True, timeout=timeout_s)
    return proc.returncode, proc.stdout, proc.stderr


def ctl_json(address, *args):
    code, out, err = run_ctl(address, *args)
    if code != 0:
        raise AssertionError(f"luxposectl {' '.join(args)} exited {code}: {err.strip()}")
    return json.loads(out)


# ---------------------------------------------------------------------------
# Assertions
# ---------------------------------------------------------------------------

# The upper bound of the last light range is +inf by contract (proto/luxpose/v1): the one
# double an answer may hold that is not finite.
OPEN_ENDED_FIELDS = ("range_lux_hi", "lux_hi")


def non_finite_fields(message, prefix=""):
    """The double/float fields of a message (recursively) that are NaN or infinite,
    besides the open upper bound of the last light range."""
    from google.protobuf.descriptor import FieldDescriptor as FD
    found = []
    for field, value in message.ListFields():
        values = value if field.label == FD.LABEL_REPEATED else [value]
        for v in values:
            name = prefix + field.name
            if field.type == FD.TYPE_MESSAGE:
                if not field.message_type.GetOptions().map_entry:
                    found += non_finite_fields(v, name + ".")
            elif field.type in (FD.TYPE_DOUBLE, FD.TYPE_FLOAT) and not math.isfinite(v):
                if not (field.name in OPEN_ENDED_FIELDS and v == math.inf):
                    found.append(f"{name}={v}")
    return found



class ClientTestCase(unittest.TestCase):
    """Stubs on one channel to self.server, and status assertions."""

    server = None

    @classmethod
    def start_server(cls, *extra_args, metrics=False):
        cls.server = LuxposeServer(SERVER_BIN, extra_args, metrics=metrics)
        cls.addClassCleanup(cls.server.stop)
        cls.channel = cls.server.channel()
        cls.addClassCleanup(cls.channel.close)
        cls.cal = pb_grpc.CalibrationServiceStub(cls.channel)
        cls.models = pb_grpc.ModelServiceStub(cls.channel)
        cls.predict = pb_grpc.PredictionServiceStub(cls.channel)
        cls.monitoring = pb_grpc.MonitoringServiceStub(cls.channel)

    @classmethod
    def register(cls, camera_id, **camera_fields):
        single_range = camera_fields.pop("single_range", False)
        return cls.cal.RegisterCamera(pb.RegisterCameraRequest(
            camera=pb.Camera(id=camera_id, **camera_fields), single_range=single_range),
            timeout=RPC_TIMEOUT_S)

    @classmethod
    def add_trained_camera(cls, camera_id):
        """The bundled run's camera (ranges 165, 200 lux) with its run and a first version."""
        cls.register(camera_id, boundaries_lux=[165.0, 200.0])
        cls.upload(upload_messages(camera_id, acteck_samples()))
        return cls.models.Train(pb.TrainRequest(camera_id=camera_id), timeout=60)

    @classmethod
    def upload(cls, messages, metadata=None):
        return cls.cal.UploadRun(iter(messages), timeout=RPC_TIMEOUT_S, metadata=metadata)

    def snapshot(self):
        return db_dump(self.server.db_path), api_state(self.channel)

    @contextlib.contextmanager
    def assertNothingStored(self, settle_s=0.0, api=True):
        """The body changes neither the SQLite file (tables, row counts, aliases, runs,
        versions) nor, with api, what the API lists, and leaves the file intact.
        settle_s waits before looking, so that a late commit is caught too."""
        before_db = db_dump(self.server.db_path)
        before_api = api_state(self.channel) if api else None
        yield
        if settle_s:
            time.sleep(settle_s)
        after_db = db_dump(self.server.db_path)
        self.assertEqual(after_db["integrity"], ["ok"], "PRAGMA integrity_check")
        if before_db != after_db:
            self.fail("the SQLite file changed: " + describe_change(before_db, after_db))
        if before_api is not None:
            after_api = api_state(self.channel)
            if before_api != after_api:
                self.fail(f"what the API lists changed: {before_api} -> {after_api}")

    def assertRpcError(self, code, call, *args, forbidden=(), fragments=(), **kwargs):
        """Runs call(*args, **kwargs) and asserts it fails with exactly `code`, with a
        short message that contains every fragment and none of `forbidden`. Returns the
        message."""
        kwargs.setdefault("timeout", RPC_TIMEOUT_S)
        with self.assertRaises(grpc.RpcError) as ctx:
            result = call(*args, **kwargs)
            # Streaming calls fail when their answers are read.
            if hasattr(result, "__iter__") and not hasattr(result, "ListFields"):
                list(result)
        return self.check_error(ctx.exception, code, forbidden=forbidden,
                                fragments=fragments)

    def check_error(self, err, code, forbidden=(), fragments=()):
        details = err.details() or ""
        self.assertEqual(err.code(), code,
                         f"expected {code.name}, got {err.code().name}: {details[:300]}")
        self.assertTrue(details, "the error has no message")
        self.assertLess(len(details), MAX_MESSAGE_CHARS,
                        f"message of {len(details)} chars: {details[:300]}...")
        for text in forbidden:
            if text in details:
                self.fail(f"the message echoes a {len(text)}-character input in full "
                          f"({len(details)} chars): {details[:120]}...")
        for text in fragments:
            self.assertIn(text, details)
        return details


def write_tokens_file(directory, tokens):
    """A --tokens file (docs/security.md) for (name, role, token) triples, every cell."""
    path = os.path.join(directory, "tokens.json")
    with open(path, "w") as f:
        json.dump({"tokens": [
            {"name": name, "role": role, "cells": [],
             "sha256": hashlib.sha256(token.encode()).hexdigest()}
            for name, role, token in tokens]}, f)
    return path


class TokenServerTestCase(ClientTestCase):
    """A server started with --tokens: an admin and a viewer token."""

    ADMIN = "admin-token-for-python-tests"
    VIEWER = "viewer-token-for-python-tests"

    @classmethod
    def setUpClass(cls):
        cls.token_dir = tempfile.TemporaryDirectory(prefix="luxpose-pytest-tokens-")
        cls.addClassCleanup(cls.token_dir.cleanup)
        path = write_tokens_file(cls.token_dir.name, [("admin-1", "admin", cls.ADMIN),
                                                      ("viewer-1", "viewer", cls.VIEWER)])
        cls.start_server("--tokens", path)

    @staticmethod
    def bearer(token):
        return [("authorization", f"Bearer {token}")]
