"""Failed calls as exceptions: luxpose.Error, and luxpose.Refused for refusals.

Every call the server fails carries, in the trailing metadata
``grpc-status-details-bin``, a google.rpc.Status whose details hold one
google.rpc.ErrorInfo (domain "luxpose.v1"): an UPPER_SNAKE reason and metadata such as
axis, value, lo, hi, version and range (docs/api.md). This module reads it.

- ``Error`` is any failed call. It is a ``grpc.RpcError`` and answers ``code()`` and
  ``details()`` as gRPC's own error does, so code written against plain grpc keeps
  working. A failure that carries no ErrorInfo (a deadline passed on the client, no
  server listening) gets its code's name as reason ("DEADLINE_EXCEEDED"), as the server
  names its own failures that have no reason of their own.
- ``Refused`` (a subclass) is a measurement the version will not answer: one of
  ``REFUSAL_REASONS`` (outside the trained span, no interval at that confidence, no
  model, ...). Catch ``Refused`` to act on refusals, ``Error`` for everything.

The two google.rpc messages are read with descriptors shipped in the package
(error_details.binpb) loaded into a private DescriptorPool: nothing is registered under
google.rpc in the process's default pool, so a program may also use
googleapis-common-protos. Loading happens once, under a lock; the exceptions are plain
values. Thread-safe.
"""

import math
import os
import threading

import grpc
from google.protobuf import descriptor_pb2, descriptor_pool, message_factory

DOMAIN = "luxpose.v1"
STATUS_DETAILS_KEY = "grpc-status-details-bin"

# The reasons that are refusals of a measurement (model/refusal.h); each has one code.
REFUSAL_REASONS = frozenset({
    "INVALID_MEASUREMENT", "OUTSIDE_LUX_SPAN", "OUTSIDE_DEPTH_SPAN",
    "OUTSIDE_IMAGE_SPAN", "OUTSIDE_LATERAL_SPAN", "NON_FINITE", "SKIPPED_RANGE",
    "VERSION_QUARANTINED", "NO_INTERVAL", "NO_MODEL",
})

_CODES = {c.value[0]: c for c in grpc.StatusCode}
_lock = threading.Lock()
_classes = None


def _message_classes():
    """(Status, ErrorInfo) message classes from the private pool, loaded once."""
    global _classes
    with _lock:
        if _classes is None:
            path = os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                "error_details.binpb")
            with open(path, "rb") as f:
                files = descriptor_pb2.FileDescriptorSet.FromString(f.read())
            pool = descriptor_pool.DescriptorPool()
            for file_proto in files.file:  # protoc writes imports first
                pool.Add(file_proto)
            status = pool.FindMessageTypeByName("google.rpc.Status")
            info = pool.FindMessageTypeByName("google.rpc.ErrorInfo")
            get_class = getattr(message_factory, "GetMessageClass", None)
            if get_class is None:  # protobuf before 4.24
                factory = message_factory.MessageFactory(pool)
                get_class = factory.GetPrototype
            _classes = (get_class(status), get_class(info))
        return _classes


def status_code(number):
    """The grpc.StatusCode of a numeric code (UNKNOWN for one gRPC does not define)."""
    return _CODES.get(number, grpc.StatusCode.UNKNOWN)


def _number(text):
    try:
        v = float(text)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def _whole(text):
    try:
        return int(text)
    except (TypeError, ValueError):
        return None


class Error(grpc.RpcError):
    """A failed luxpose call (or a failed item of a stream or batch, as a value).

    Attributes: ``status_code`` (grpc.StatusCode), ``message`` (the server's text),
    ``reason`` (ErrorInfo's UPPER_SNAKE reason), ``error_domain`` ("luxpose.v1" when
    the server sent ErrorInfo), ``metadata`` (ErrorInfo's whole map, str -> str),
    ``axis`` (what was outside or invalid, or None), ``value`` (float or None),
    ``domain`` (what is accepted: "lo" and "hi" as floats, "version" and "range" as
    ints, where given), ``index`` (the PredictBatch item that failed the batch),
    ``sequence`` (the request a stream or batch answered in place, else None).
    """

    def __init__(self, code, message, reason="", metadata=None, error_domain="",
                 trailing_metadata=(), sequence=None):
        self.status_code = code
        self.message = message or ""
        self.reason = reason or code.name
        self.error_domain = error_domain
        self.metadata = dict(metadata or {})
        self.sequence = sequence
        self._trailing = tuple(trailing_metadata or ())
        self.axis = self.metadata.get("axis") or None
        self.value = _number(self.metadata.get("value"))
        self.domain = {}
        for key in ("lo", "hi"):
            if _number(self.metadata.get(key)) is not None:
                self.domain[key] = _number(self.metadata[key])
        for key in ("version", "range"):
            if _whole(self.metadata.get(key)) is not None:
                self.domain[key] = _whole(self.metadata[key])
        self.index = _whole(self.metadata.get("index"))
        super().__init__(str(self))

    # grpc.Call's accessors, so that an Error reads like gRPC's own RpcError.
    def code(self):
        return self.status_code

    def details(self):
        return self.message

    def trailing_metadata(self):
        return self._trailing

    def initial_metadata(self):
        return ()

    @property
    def is_refusal(self):
        return self.reason in REFUSAL_REASONS

    def __str__(self):
        return f"{self.status_code.name} {self.reason}: {self.message}"

    def __repr__(self):
        return (f"{type(self).__name__}({self.status_code.name}, reason={self.reason!r}, "
                f"axis={self.axis!r}, value={self.value!r}, domain={self.domain!r})")


class Refused(Error):
    """The version refused the measurement: ``reason`` is one of REFUSAL_REASONS."""


def _make(code, message, reason, **kwargs):
    cls = Refused if reason in REFUSAL_REASONS else Error
    return cls(code, message, reason, **kwargs)


def decode_status_details(data):
    """(reason, domain, metadata) from a serialized google.rpc.Status; None when it
    holds no ErrorInfo or cannot be parsed."""
    status_cls, info_cls = _message_classes()
    try:
        status = status_cls.FromString(data)
    except Exception:  # a malformed trailer: read as no details
        return None
    for any_msg in status.details:
        if any_msg.type_url.rsplit("/", 1)[-1] == "google.rpc.ErrorInfo":
            info = info_cls.FromString(any_msg.value)
            return info.reason, info.domain, dict(info.metadata)
    return None


def from_rpc_error(err):
    """The Error (or Refused) a grpc.RpcError stands for."""
    if isinstance(err, Error):
        return err
    code = err.code() if callable(getattr(err, "code", None)) else grpc.StatusCode.UNKNOWN
    details = err.details() if callable(getattr(err, "details", None)) else str(err)
    trailing = ()
    if callable(getattr(err, "trailing_metadata", None)):
        trailing = err.trailing_metadata() or ()
    decoded = None
    for key, value in trailing:
        if key == STATUS_DETAILS_KEY:
            decoded = decode_status_details(value)
    reason, domain, metadata = decoded or ("", "", {})
    return _make(code, details, reason, metadata=metadata, error_domain=domain,
                 trailing_metadata=trailing)


def from_answer(code_number, message, reason, sequence=None):
    """The Error (or Refused) of an item answered in place (error_code != 0). Such an
    answer carries the code, message and reason only: axis, value and domain are
    empty."""
    return _make(status_code(code_number), message, reason, sequence=sequence)
