"""luxpose.Client: one typed method per thing a robot controller or operator script
does, over one gRPC channel.

Failures raise luxpose.Error; refusals of a measurement (outside what the version was
trained on, no interval at that confidence, no model yet, ...) raise luxpose.Refused,
its subclass, with the reason, axis, value and accepted domain the server sent
(errors.py). The streams and batches that go on past a refusal answer it in place
instead, as a Refused (or Error) value in the answers, never raised.

Measurements may be given as dicts, tuples (x, y, z, lux[, timestamp_us]) or objects
with attributes; x_mm or measured_x_mm (and so on) are both read, so a run CSV's rows
(files.read_run_csv) serve as measurements too.

Thread-safety: a Client may be shared between threads (gRPC channels and stubs are
thread-safe, and the client keeps no other state). Each iterator predict_stream returns
is one stream: consume it from one thread. close() ends the channel.
"""

import collections.abc
import os

import grpc

from . import errors
from .answers import FrameAnswer, Prediction
from .files import read_frame_manifest, read_run_csv
from .wire import pb, pb_grpc

DEFAULT_TARGET = "127.0.0.1:50051"
MAX_BATCH = 10_000            # measurements per PredictBatch (docs/api.md, Limits)
LONG_TIMEOUT_S = 300.0        # uploads and training

# As luxpose::Client (client/client.cc): calls spread over every address the target
# resolves to, and the idempotent ones are retried on UNAVAILABLE.
_IDEMPOTENT = [("luxpose.v1.PredictionService", m) for m in
               ("Predict", "PredictBatch", "PredictFrame")] + \
              [("luxpose.v1.CalibrationService", m) for m in ("GetCamera", "ListRuns")] + \
              [("grpc.health.v1.Health", "Check")]
SERVICE_CONFIG = (
    '{"loadBalancingConfig": [{"round_robin": {}}], "methodConfig": [{"name": ['
    + ", ".join(f'{{"service": "{s}", "method": "{m}"}}' for s, m in _IDEMPOTENT)
    + '], "retryPolicy": {"maxAttempts": 5, "initialBackoff": "0.01s", '
      '"maxBackoff": "0.3s", "backoffMultiplier": 2, '
      '"retryableStatusCodes": ["UNAVAILABLE"]}}]}')


def measurement_of(m):
    """(pb.Measurement, timestamp_us) of a measurement in any accepted form."""
    if isinstance(m, pb.Measurement):
        return m, 0
    if isinstance(m, (tuple, list)):
        if len(m) not in (4, 5):
            raise ValueError(f"a measurement tuple is (x, y, z, lux[, timestamp_us]), "
                             f"not {len(m)} values")
        return (pb.Measurement(x_mm=m[0], y_mm=m[1], z_mm=m[2], lux=m[3]),
                int(m[4]) if len(m) == 5 else 0)
    if isinstance(m, collections.abc.Mapping):
        get = m.get
    else:
        def get(name):
            return getattr(m, name, None)

    def read(*names):
        for name in names:
            if get(name) is not None:
                return float(get(name))
        raise ValueError(f"the measurement has no {names[0]}")

    return (pb.Measurement(x_mm=read("x_mm", "measured_x_mm"),
                           y_mm=read("y_mm", "measured_y_mm"),
                           z_mm=read("z_mm", "measured_z_mm"), lux=read("lux")),
            int(get("timestamp_us") or 0))


def _message(cls, value):
    """A proto message of type cls from itself or a dict of its fields."""
    return value if isinstance(value, cls) else cls(**value)


def _health_request(service):
    """HealthCheckRequest {string service = 1;}, encoded by hand (no grpc_health)."""
    data, size = service.encode(), bytearray()
    n = len(data)
    while True:
        size.append((n & 0x7F) | (0x80 if n > 0x7F else 0))
        n >>= 7
        if not n:
            break
    return (b"\x0a" + bytes(size) + data) if data else b""


def _health_status(raw):
    """HealthCheckResponse {ServingStatus status = 1;}: the server sends it alone, as
    one byte (values 0 to 3)."""
    return raw[1] if len(raw) == 2 and raw[0] == 0x08 else 0


class Client:
    """A connection to a luxpose server.

    target: any gRPC target ("host:port", "dns:///replicas:50051"); default the
    environment's LUXPOSE_SERVER, else 127.0.0.1:50051. token: sent on every call as
    ``authorization: Bearer <token>``. tls: None (plaintext), True (TLS, the system's
    roots) or the PEM bytes of the CA to trust; client_cert=(cert_pem, key_pem) for
    mutual TLS; tls_server_name overrides the name checked in the server's
    certificate. timeout: seconds per unary call (uploads and training take
    LONG_TIMEOUT_S; streams have no deadline unless given one).
    """

    def __init__(self, target=None, token=None, tls=None, timeout=10.0, client_cert=None,
                 tls_server_name=None, options=()):
        self.target = target or os.environ.get("LUXPOSE_SERVER") or DEFAULT_TARGET
        self.timeout = timeout
        self._metadata = (("authorization", f"Bearer {token}"),) if token else ()
        opts = [("grpc.service_config", SERVICE_CONFIG), ("grpc.enable_retries", 1)]
        if tls_server_name:
            opts.append(("grpc.ssl_target_name_override", tls_server_name))
        opts += list(options)
        if tls is None or tls is False:
            self.channel = grpc.insecure_channel(self.target, options=opts)
        else:
            cert, key = client_cert or (None, None)
            creds = grpc.ssl_channel_credentials(
                root_certificates=None if tls is True else tls, private_key=key,
                certificate_chain=cert)
            self.channel = grpc.secure_channel(self.target, creds, options=opts)
        self._calibration = pb_grpc.CalibrationServiceStub(self.channel)
        self._models = pb_grpc.ModelServiceStub(self.channel)
        self._prediction = pb_grpc.PredictionServiceStub(self.channel)

    def close(self):
        self.channel.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def __repr__(self):  # never the token
        return f"luxpose.Client({self.target!r})"

    def _call(self, method, request, timeout=None):
        try:
            return method(request, timeout=self.timeout if timeout is None else timeout,
                          metadata=self._metadata)
        except grpc.RpcError as err:
            raise errors.from_rpc_error(err) from None

    # -- prediction ---------------------------------------------------------------

    def predict(self, camera_id, x_mm, y_mm, z_mm, lux, *, version=0, alias="",
                confidence=0.0, allow_extrapolation=False, timeout=None):
        """The corrected position of one measurement (Prediction); raises Refused.
        version 0 and alias "": production. confidence 0: 0.95."""
        req = pb.PredictRequest(
            camera_id=camera_id, version=version, alias=alias, confidence=confidence,
            allow_extrapolation=allow_extrapolation,
            measurement=pb.Measurement(x_mm=x_mm, y_mm=y_mm, z_mm=z_mm, lux=lux))
        return Prediction.from_proto(self._call(self._prediction.Predict, req, timeout))

    def predict_stream(self, camera_id, measurements, *, version=0, alias="",
                       confidence=0.0, allow_extrapolation=False, filter=None,
                       timeout=None):
        """Streams measurements (any iterable, consumed as the stream sends, so it may
        be endless) and yields one item per measurement, in order: a Prediction, or a
        Refused (an Error for a failure that is no refusal) *value* for a measurement
        the server refused; the stream goes on past it (continue_on_refusal). An item
        answered in place carries reason, code and message only (axis, value and
        domain are empty). A failure of the stream itself raises Error. filter: a
        OneEuroFilter (or dict of its fields) to smooth z; a measurement's
        timestamp_us paces it (0: 1/30 s after the previous)."""
        failed = []

        def requests():
            first = True
            try:
                for m in measurements:
                    meas, ts = measurement_of(m)
                    req = pb.PredictRequest(
                        camera_id=camera_id, measurement=meas, version=version,
                        alias=alias, confidence=confidence, timestamp_us=ts,
                        allow_extrapolation=allow_extrapolation)
                    if first:
                        req.continue_on_refusal = True
                        if filter is not None:
                            req.filter.CopyFrom(_message(pb.OneEuroFilter, filter))
                        first = False
                    yield req
            except Exception as e:  # raised to the caller once the answers are read
                failed.append(e)

        call = self._prediction.PredictStream(requests(), timeout=timeout,
                                              metadata=self._metadata)
        try:
            for p in call:
                if p.error_code:
                    yield errors.from_answer(p.error_code, p.error_message,
                                             p.error_reason, sequence=p.sequence)
                else:
                    yield Prediction.from_proto(p)
        except grpc.RpcError as err:
            raise errors.from_rpc_error(err) from None
        finally:
            call.cancel()  # a no-op once it ended; ends it when the caller stops early
        if failed:
            raise failed[0]

    def predict_batch(self, camera_id, measurements, *, version=0, alias="",
                      confidence=0.0, allow_extrapolation=False,
                      continue_on_refusal=False, timeout=None):
        """A list of Predictions, one per measurement, all from one version. Without
        continue_on_refusal the first refused measurement raises Refused (its
        ``index`` says which); with it, that item is a Refused value in place. More
        than 10,000 go in several calls, pinned to the version of the first answer."""
        ms = [measurement_of(m)[0] for m in measurements]
        out = []
        for start in range(0, max(len(ms), 1), MAX_BATCH):
            req = pb.PredictBatchRequest(
                camera_id=camera_id, measurements=ms[start:start + MAX_BATCH],
                version=version, alias=alias, confidence=confidence,
                allow_extrapolation=allow_extrapolation,
                continue_on_refusal=continue_on_refusal)
            try:
                resp = self._call(self._prediction.PredictBatch, req, timeout)
            except errors.Error as e:
                if e.index is not None:
                    e.index += start
                raise
            for p in resp.predictions:
                p.sequence += start
                out.append(errors.from_answer(p.error_code, p.error_message,
                                              p.error_reason, sequence=p.sequence)
                           if p.error_code else Prediction.from_proto(p))
            answered = [a for a in out if isinstance(a, Prediction)]
            if answered and not version:
                version, alias = answered[0].version, ""
        return out

    def predict_frame(self, camera_id, image, lux, *, version=0, alias="",
                      confidence=0.0, allow_extrapolation=False, timeout=None):
        """Detects the camera's tracked markers in a frame (encoded PNG/JPEG bytes, or
        a path to such a file) and corrects each: a FrameAnswer."""
        if isinstance(image, (str, os.PathLike)):
            with open(image, "rb") as f:
                image = f.read()
        req = pb.FramePredictRequest(
            camera_id=camera_id, frame=pb.Frame(encoded=bytes(image)), lux=lux,
            version=version, alias=alias, confidence=confidence,
            allow_extrapolation=allow_extrapolation)
        return FrameAnswer.from_proto(self._call(self._prediction.PredictFrame, req,
                                                 timeout))

    # -- calibration --------------------------------------------------------------

    def register_camera(self, camera_id, *, boundaries_lux=None, single_range=False,
                        cell_id="", description="", min_samples_per_range=0,
                        intrinsics=None, marker=None, timeout=None):
        """Registers a camera (pb.Camera). boundaries_lux None: 100, 200 lux (or one
        range with single_range). A camera that sends frames takes intrinsics (a
        pb.Intrinsics or dict: fx, fy, cx, cy, width, height, distortion) and marker
        (pb.MarkerSpec or dict: dictionary, side_mm, marker_ids)."""
        camera = pb.Camera(id=camera_id, cell_id=cell_id, description=description,
                           boundaries_lux=boundaries_lux or [],
                           min_samples_per_range=min_samples_per_range)
        if intrinsics is not None:
            camera.intrinsics.CopyFrom(_message(pb.Intrinsics, intrinsics))
        if marker is not None:
            camera.marker.CopyFrom(_message(pb.MarkerSpec, marker))
        req = pb.RegisterCameraRequest(camera=camera, single_range=single_range)
        return self._call(self._calibration.RegisterCamera, req, timeout)

    def get_camera(self, camera_id, timeout=None):
        return self._call(self._calibration.GetCamera,
                          pb.GetCameraRequest(camera_id=camera_id), timeout)

    def _upload(self, header, samples, timeout):
        """One UploadRun: the header, the samples in batches (any iterable of
        (pb.Sample, size)), then the end with the count. A failure while reading the
        samples ends the stream without its end (nothing is stored) and is raised."""
        failed = []

        def stream():
            yield pb.UploadRunRequest(header=header)
            batch, size, sent = [], 0, 0
            try:
                for sample, nbytes in samples:
                    batch.append(sample)
                    size += nbytes
                    if len(batch) >= 512 or size >= 4 << 20:
                        yield pb.UploadRunRequest(samples=pb.SampleBatch(samples=batch))
                        sent, batch, size = sent + len(batch), [], 0
            except Exception as e:
                failed.append(e)
                return
            if batch:
                yield pb.UploadRunRequest(samples=pb.SampleBatch(samples=batch))
                sent += len(batch)
            yield pb.UploadRunRequest(end=pb.RunEnd(samples_sent=sent))

        try:
            resp = self._calibration.UploadRun(stream(), metadata=self._metadata,
                                               timeout=timeout or LONG_TIMEOUT_S)
        except grpc.RpcError as err:
            if failed:
                raise failed[0] from None
            raise errors.from_rpc_error(err) from None
        if failed:  # pragma: no cover - the server answers a stream without end ABORTED
            raise failed[0]
        return resp

    def upload_csv(self, camera_id, path, *, note="", skip_invalid=False,
                   idempotency_key="", timeout=None):
        """Uploads a run CSV (files.read_run_csv) as one run: pb.UploadRunResponse
        (run_id, accepted, rejected, errors). Stored whole or not at all unless
        skip_invalid."""
        rows = read_run_csv(path)
        header = pb.RunHeader(camera_id=camera_id, note=note, skip_invalid=skip_invalid,
                              source_file=os.path.basename(path),
                              idempotency_key=idempotency_key)
        return self._upload(header, ((pb.Sample(**row), 64) for row in rows), timeout)

    def upload_frames(self, camera_id, folder, *, drop_first_frames=None, note="",
                      skip_invalid=False, idempotency_key="", timeout=None):
        """Uploads a frame run (FOLDER/manifest.csv, files.read_frame_manifest): the
        server finds the marker in each stop's frames. drop_first_frames None: the
        server finds each stop's settled frames itself. Frames are read as they are
        sent; a missing one is named before anything is sent."""
        stops = read_frame_manifest(folder)
        for stop in stops:
            for path in stop.files:
                if not os.path.isfile(path):
                    raise FileNotFoundError(f"{folder}/manifest.csv line {stop.line}: "
                                            f"no frame {path}")
        header = pb.RunHeader(camera_id=camera_id, note=note, skip_invalid=skip_invalid,
                              source_file="manifest.csv",
                              idempotency_key=idempotency_key)
        if drop_first_frames is not None:
            header.drop_first_frames = drop_first_frames

        def samples():
            for stop in stops:
                s = pb.Sample(true_x_mm=stop.true_x_mm, true_y_mm=stop.true_y_mm,
                              true_z_mm=stop.true_z_mm, lux=stop.lux, source=stop.source)
                if stop.stop is not None:
                    s.stop = stop.stop
                for path in stop.files:
                    with open(path, "rb") as f:
                        s.frames.add(encoded=f.read())
                yield s, s.ByteSize()

        return self._upload(header, samples(), timeout)

    # -- models -------------------------------------------------------------------

    def train(self, camera_id, *, run_ids=(), boundaries_lux=None, activate=False,
              activate_if_better=False, method="", features=(), confidence=0.0,
              interval_scale="", timeout=None):
        """Trains a new version on the camera's runs (or run_ids): pb.ModelVersion.
        boundaries_lux None: the camera's ranges ([] for one range). The first version
        serves at once; later ones with activate=True, with activate_if_better=True when
        it is no worse than production and answers all production answers (the answer's
        .activation says whether and why), or activate(). Its .warnings name a
        misconfigured camera (a marker side or focal length registered wrong)."""
        req = pb.TrainRequest(camera_id=camera_id, run_ids=run_ids, activate=activate,
                              activate_if_better=activate_if_better, method=method,
                              features=features, confidence=confidence,
                              interval_scale=interval_scale)
        if boundaries_lux is not None:
            req.boundaries.CopyFrom(pb.LightRanges(boundaries_lux=boundaries_lux))
        return self._call(self._models.Train, req, timeout or LONG_TIMEOUT_S)

    def activate(self, camera_id, version, alias="", timeout=None):
        """Points alias (default production) at version: pb.AliasState."""
        req = pb.ActivateModelRequest(camera_id=camera_id, version=version, alias=alias)
        return self._call(self._models.ActivateModel, req, timeout)

    def health(self, service="", timeout=None):
        """The gRPC health status: "SERVING", "NOT_SERVING", "SERVICE_UNKNOWN" or
        "UNKNOWN" ("" for the whole server, or a service such as
        "luxpose.v1.PredictionService")."""
        check = self.channel.unary_unary("/grpc.health.v1.Health/Check")
        raw = self._call(check, _health_request(service), timeout)
        return {1: "SERVING", 2: "NOT_SERVING", 3: "SERVICE_UNKNOWN"}.get(
            _health_status(raw), "UNKNOWN")
