"""The contract at its edges: physical limits, never NaN, uploads all or nothing, health
per service, no unbounded echo, and the authorization header as RFC 7235 reads it.

A class marked @defect states a part of the contract that is not met yet; it is skipped
unless LUXPOSE_DEFECT_TESTS=1 and joins the suite once its fix lands. None is marked
today. To run them:

  LUXPOSE_DEFECT_TESTS=1 LUXPOSE_PY_STUBS=DIR python3 -m unittest contract_edges_test -v

(from tests/python, or with discover as in luxpose_client_test.py).
"""

import os
import sys
import threading
import time
import unittest

import grpc

from support import (HAS_RUN_END, HEALTH_NAMES, HEALTH_SERVING, ClientTestCase,
                     TokenServerTestCase, acteck_samples, end_message, non_finite_fields,
                     health_check, pb, upload_messages)

Code = grpc.StatusCode
CAMERA = "acteck-cw760"
MAX_MESSAGE_BYTES = 65536

defect = unittest.skipUnless(
    os.environ.get("LUXPOSE_DEFECT_TESTS") == "1",
    "a known contract defect; set LUXPOSE_DEFECT_TESTS=1 to run it")


def measurement(x=-10.7, y=33.3, z=547.0, lux=185.0):
    return pb.Measurement(x_mm=x, y_mm=y, z_mm=z, lux=lux)


class _TrainedCamera(ClientTestCase):
    """A server (messages up to 64 KiB) with the bundled run uploaded and trained."""

    @classmethod
    def setUpClass(cls):
        cls.start_server("--max-message-bytes", str(MAX_MESSAGE_BYTES))
        cls.model = cls.add_trained_camera(CAMERA)

    def assertUploadRefused(self, code, messages, fragments=()):
        try:
            resp = self.cal.UploadRun(iter(messages), timeout=20)
        except grpc.RpcError as err:
            self.check_error(err, code, fragments=fragments)
        else:
            self.fail(f"expected {code.name}, got OK: stored run {resp.run_id} with "
                      f"{resp.accepted} samples")

    def paths(self, m, **kwargs):
        """(name, call) for Predict, PredictBatch and PredictStream of one measurement."""
        req = pb.PredictRequest(camera_id=CAMERA, measurement=m, **kwargs)
        return [
            ("Predict", lambda timeout=20: self.predict.Predict(req, timeout=timeout)),
            ("PredictBatch", lambda timeout=20: self.predict.PredictBatch(
                pb.PredictBatchRequest(camera_id=CAMERA, measurements=[m], **kwargs),
                timeout=timeout).predictions[0]),
            ("PredictStream", lambda timeout=20: list(self.predict.PredictStream(
                iter([req]), timeout=timeout))[0]),
        ]


class TrainedSpanTest(_TrainedCamera):
    """Every measured coordinate outside what the version was tested on is OUT_OF_RANGE:
    lux and z per light range, and where in the image (x/z, y/z) over all its ranges,
    accepted up to 0.005 beyond (a rail run moves along z only)."""

    def test_x_outside_trained_span_is_out_of_range(self):
        # The bundled run's measured x lies within a few mm of -12; 5000 mm is far out.
        m = measurement(x=5000.0)
        for name, call in self.paths(m):
            with self.subTest(rpc=name):
                try:
                    p = call()
                except grpc.RpcError as err:
                    self.check_error(err, Code.OUT_OF_RANGE, fragments=("5000",))
                else:
                    self.fail(f"expected OUT_OF_RANGE, got OK: z {p.z_mm:.3f} mm, "
                              f"extrapolated={p.extrapolated}, version {p.version}")
        for name, call in self.paths(m, allow_extrapolation=True):
            with self.subTest(rpc=name, allow_extrapolation=True):
                p = call()
                self.assertTrue(p.extrapolated, "x = 5000 mm answered as not extrapolated")
                self.assertEqual(non_finite_fields(p), [])

    def fit_of(self, lux):
        for r in self.model.ranges:
            if r.lux_lo <= lux < r.lux_hi:
                return r.fit
        self.fail(f"no range holds lux {lux}")

    def image_span(self):
        """The version's x/z and y/z span: the union of its fitted ranges'."""
        fits = [r.fit for r in self.model.ranges if r.HasField("fit")]
        for f in fits:
            self.assertTrue(f.HasField("image_x_min"), "the version has no image span")
        return (min(f.image_x_min for f in fits), max(f.image_x_max for f in fits),
                min(f.image_y_min for f in fits), max(f.image_y_max for f in fits))

    def test_every_input_is_checked_and_named(self):
        fit = self.fit_of(185.0)
        u_lo, u_hi, v_lo, v_hi = self.image_span()
        z = 547.0
        cases = {
            "x/z": measurement(x=(u_hi + 0.0055) * z, z=z),
            "y/z": measurement(y=(v_lo - 0.0055) * z, z=z),
            "z": measurement(z=fit.measured_z_max_mm + 1),
            "lux": measurement(lux=fit.lux_max + 1),
        }
        for field, m in cases.items():
            with self.subTest(field=field):
                details = self.assertRpcError(Code.OUT_OF_RANGE, self.predict.Predict,
                                              pb.PredictRequest(camera_id=CAMERA,
                                                                measurement=m))
                self.assertIn(f"was tested on, in {field} (", details)
                self.assertIn("allow_extrapolation", details)
                self.assertLess(len(details), 600)

    def test_x_and_y_within_the_margin_are_inside(self):
        u_lo, u_hi, v_lo, v_hi = self.image_span()
        z = 547.0
        for m in (measurement(x=(u_hi + 0.0045) * z, z=z),
                  measurement(y=(v_lo - 0.0045) * z, z=z)):
            p = self.predict.Predict(pb.PredictRequest(camera_id=CAMERA, measurement=m),
                                     timeout=20)
            self.assertFalse(p.extrapolated)

    def test_range_numbers_in_messages_are_the_range_field(self):
        m = measurement(lux=185.0)
        p = self.predict.Predict(pb.PredictRequest(camera_id=CAMERA, measurement=m),
                                 timeout=20)
        far = measurement(lux=185.0, z=5000.0)
        details = self.assertRpcError(Code.OUT_OF_RANGE, self.predict.Predict,
                                      pb.PredictRequest(camera_id=CAMERA, measurement=far))
        self.assertIn(f"light range {p.range} [", details)
        self.assertNotIn("#", details)


class NeverNanTest(_TrainedCamera):
    """No answer is ever NaN or infinite."""

    def test_huge_z_never_answers_nan(self):
        m = measurement(z=1e308)
        for name, call in self.paths(m, allow_extrapolation=True):
            with self.subTest(rpc=name):
                try:
                    p = call()
                except grpc.RpcError as err:
                    self.assertIn(err.code(), (Code.OUT_OF_RANGE, Code.INVALID_ARGUMENT),
                                  err.details())
                    details = self.check_error(err, err.code())
                    self.assertRegex(details, r"\bz(_mm)?\b", "the message does not name z")
                else:
                    self.assertEqual(non_finite_fields(p), [], "OK with a non-finite number")


# Field 1 (length-delimited) claiming 2^35 bytes: no protobuf parser accepts it.
UNPARSEABLE = b"\x0a\xff\xff\xff\xff\x7f"


class BoundsTest(_TrainedCamera):
    """Everything a client can make large is bounded, refused with INVALID_ARGUMENT
    naming the limit, and stores nothing."""

    def test_long_run_note_and_source_file_are_refused(self):
        for field in ("note", "source_file"):
            messages = upload_messages(CAMERA, acteck_samples(), **{field: "n" * 2000})
            with self.subTest(field=field), self.assertNothingStored(settle_s=0.3):
                self.assertUploadRefused(
                    Code.INVALID_ARGUMENT, messages,
                    fragments=(f"{field} is 2000 bytes long; accepted: at most 1024",))

    def test_camera_limits(self):
        marker = pb.MarkerSpec(dictionary="DICT_4X4_50", side_mm=40, marker_ids=[50])
        intrinsics = pb.Intrinsics(fx=1000, fy=1000, cx=320, cy=240, width=640, height=480)
        cases = {
            "marker id beyond the dictionary": (
                pb.Camera(id="bounds", marker=marker, intrinsics=intrinsics),
                "marker id 50 is not in DICT_4X4_50; accepted: 0 to 49"),
            "min_samples_per_range of 2^32 - 1": (
                pb.Camera(id="bounds", min_samples_per_range=2**32 - 1),
                "min_samples_per_range 4294967295 is not accepted"),
        }
        for name, (camera, fragment) in cases.items():
            with self.subTest(case=name), self.assertNothingStored():
                self.assertRpcError(Code.INVALID_ARGUMENT, self.cal.RegisterCamera,
                                    pb.RegisterCameraRequest(camera=camera),
                                    fragments=(fragment,))

    def test_filter_parameters_are_bounded(self):
        cases = {
            "reset_after_ms": pb.OneEuroFilter(min_cutoff_hz=1, reset_after_ms=2**62),
            "min_cutoff_hz": pb.OneEuroFilter(min_cutoff_hz=1e9),
            "beta": pb.OneEuroFilter(min_cutoff_hz=1, beta=1e12),
            "d_cutoff_hz": pb.OneEuroFilter(min_cutoff_hz=1, d_cutoff_hz=1e300),
        }
        for field, params in cases.items():
            req = pb.PredictRequest(camera_id=CAMERA, measurement=measurement(),
                                    filter=params)
            with self.subTest(field=field):
                self.assertRpcError(Code.INVALID_ARGUMENT, self.predict.PredictStream,
                                    iter([req]), fragments=(f"filter.{field}", "accepted"))

    def test_unparseable_first_upload_message_is_not_called_empty(self):
        raw = self.channel.stream_unary(
            "/luxpose.v1.CalibrationService/UploadRun", request_serializer=lambda b: b,
            response_deserializer=pb.UploadRunResponse.FromString)
        with self.assertNothingStored(settle_s=0.3):
            details = self.assertRpcError(Code.INVALID_ARGUMENT, raw, iter([UNPARSEABLE]))
        self.assertIn("not a parseable UploadRunRequest", details)
        self.assertNotIn("is empty;", details)

    def test_unparseable_stream_message_ends_the_reading_as_documented(self):
        # gRPC 1.51 ends the server's reading at a message it cannot parse as if the
        # client had half-closed (docs/api.md): the answers before it, then OK. A client
        # sees fewer answers than requests, in order.
        good = pb.PredictRequest(camera_id=CAMERA, measurement=measurement())
        raw = self.channel.stream_stream(
            "/luxpose.v1.PredictionService/PredictStream", request_serializer=lambda b: b,
            response_deserializer=pb.Prediction.FromString)
        sent = [good.SerializeToString()] * 2 + [UNPARSEABLE] + [good.SerializeToString()]
        call = raw(iter(sent), timeout=20)
        answers = list(call)
        self.assertEqual(len(answers), 2)
        self.assertEqual(call.code(), Code.OK)


class IdempotencyTest(_TrainedCamera):
    """An upload with an idempotency_key already used for a run of the camera answers
    that run (replayed) and stores nothing; keys are per camera."""

    def test_a_repeated_key_returns_the_first_run(self):
        key = "run-2026-12-16-a"
        first = self.upload(upload_messages(CAMERA, acteck_samples(), idempotency_key=key))
        self.assertFalse(first.replayed)
        # The retry: the same run again, or a different one, with the same key.
        for name, samples in (("same run", acteck_samples()),
                              ("other samples", acteck_samples()[:20])):
            with self.subTest(retry=name), self.assertNothingStored(settle_s=0.3):
                again = self.upload(upload_messages(CAMERA, samples, idempotency_key=key))
                self.assertTrue(again.replayed)
                self.assertEqual(again.run_id, first.run_id)
                self.assertEqual(again.accepted, first.accepted)
        runs = self.cal.ListRuns(pb.ListRunsRequest(camera_id=CAMERA), timeout=20).runs
        self.assertEqual([r.idempotency_key for r in runs if r.id == first.run_id], [key])

    def test_concurrent_uploads_with_one_key_store_one_run(self):
        key = "concurrent-key"
        before = len(self.cal.ListRuns(pb.ListRunsRequest(camera_id=CAMERA),
                                       timeout=20).runs)
        answers, errors = [], []

        def send():
            try:
                answers.append(self.upload(upload_messages(CAMERA, acteck_samples(),
                                                           batch_size=4,
                                                           idempotency_key=key)))
            except grpc.RpcError as err:
                errors.append(err)

        threads = [threading.Thread(target=send) for _ in range(4)]
        for t in threads:
            t.start()
        for t in threads:
            t.join(60)
        self.assertEqual(errors, [])
        self.assertEqual(len({a.run_id for a in answers}), 1, answers)
        self.assertEqual(sum(not a.replayed for a in answers), 1)
        after = self.cal.ListRuns(pb.ListRunsRequest(camera_id=CAMERA), timeout=20).runs
        self.assertEqual(len(after), before + 1)

    def test_bad_keys_are_invalid_argument(self):
        for key in ("has space", "k" * 65):
            with self.subTest(key=key[:20]), self.assertNothingStored():
                self.assertUploadRefused(
                    Code.INVALID_ARGUMENT,
                    upload_messages(CAMERA, acteck_samples(), idempotency_key=key),
                    fragments=("idempotency_key",))


class UnparseableUnaryTest(ClientTestCase):
    """A unary request gRPC cannot parse is refused before luxpose sees it, with the
    codes docs/api.md lists, and changes nothing."""

    @classmethod
    def setUpClass(cls):
        cls.start_server()
        cls.register(CAMERA)

    def test_codes(self):
        for method, code in (("CalibrationService/GetCamera", Code.INTERNAL),
                             ("CalibrationService/RegisterCamera", Code.INTERNAL),
                             ("PredictionService/PredictBatch", Code.INTERNAL),
                             ("PredictionService/Predict", Code.UNIMPLEMENTED)):
            raw = self.channel.unary_unary(f"/luxpose.v1.{method}",
                                           request_serializer=lambda b: b,
                                           response_deserializer=lambda b: b)
            with self.subTest(method=method), self.assertNothingStored():
                with self.assertRaises(grpc.RpcError) as ctx:
                    raw(UNPARSEABLE, timeout=20)
                self.assertEqual(ctx.exception.code(), code)


class LargeAnswersTest(ClientTestCase):
    """Answers that grow with what is stored or asked for always fit a default client
    (4 MB): ListRuns and ListModels in pages, PredictBatch bounded."""

    @classmethod
    def setUpClass(cls):
        cls.start_server()
        cls.register(CAMERA, boundaries_lux=[165.0, 200.0])
        for i in range(3):
            cls.upload(upload_messages(CAMERA, acteck_samples(), note=f"run {i}"))
        for _ in range(2):
            cls.models.Train(pb.TrainRequest(camera_id=CAMERA), timeout=60)

    def walk(self, call, request_type, entries, page_size):
        ids, token, pages = [], "", 0
        while True:
            resp = call(request_type(camera_id=CAMERA, page_size=page_size,
                                     page_token=token), timeout=20)
            pages += 1
            self.assertLessEqual(len(entries(resp)), page_size)
            ids += [e for e in entries(resp)]
            token = resp.next_page_token
            if not token:
                return ids, pages
            self.assertLess(pages, 10)

    def test_pages_walk_every_entry_once_in_order(self):
        runs, pages = self.walk(self.cal.ListRuns, pb.ListRunsRequest,
                                lambda r: [x.id for x in r.runs], 1)
        self.assertEqual(pages, 3)
        everything = self.cal.ListRuns(pb.ListRunsRequest(camera_id=CAMERA), timeout=20)
        self.assertEqual(runs, [r.id for r in everything.runs])
        self.assertEqual(everything.next_page_token, "")
        versions, pages = self.walk(self.models.ListModels, pb.ListModelsRequest,
                                    lambda r: [v.version for v in r.versions], 1)
        self.assertEqual(versions, [1, 2])

    def test_predict_batch_is_bounded_and_its_answer_fits_a_default_client(self):
        full = pb.PredictBatchRequest(camera_id=CAMERA, measurements=[measurement()] * 10000,
                                      confidence=0.9)
        answer = self.predict.PredictBatch(full, timeout=60)
        self.assertEqual(len(answer.predictions), 10000)
        print(f"\n  PredictBatch of 10000: request {full.ByteSize()} B, "
              f"answer {answer.ByteSize()} B", file=sys.stderr)
        self.assertLess(answer.ByteSize(), 4 * 1024 * 1024)
        over = pb.PredictBatchRequest(camera_id=CAMERA, measurements=[measurement()] * 10001)
        self.assertRpcError(Code.INVALID_ARGUMENT, self.predict.PredictBatch, over,
                            fragments=("10001", "at most 10000"))

    def test_bad_page_requests_are_invalid_argument(self):
        for req in (pb.ListRunsRequest(camera_id=CAMERA, page_token="x" * 500),
                    pb.ListRunsRequest(camera_id=CAMERA, page_size=-1)):
            with self.subTest(req=str(req)[:60]):
                self.assertRpcError(Code.INVALID_ARGUMENT, self.cal.ListRuns, req,
                                    forbidden=("x" * 100,))


class SampleRangeTest(_TrainedCamera):
    """Samples hold positions within +-100 m (+-100000 mm) and lux within 0..200000;
    anything else is INVALID_ARGUMENT and the run is not stored."""

    def test_out_of_range_samples_are_refused(self):
        spoilers = [
            ("true_z_mm", 1e200),
            ("lux", 300000.0),
            ("measured_z_mm", 1e200),
            ("measured_x_mm", -150000.0),
            ("true_y_mm", 100001.0),
        ]
        for field, value in spoilers:
            samples = acteck_samples()
            setattr(samples[5], field, value)
            with self.subTest(field=field, value=value), \
                    self.assertNothingStored(settle_s=0.3):
                self.assertUploadRefused(Code.INVALID_ARGUMENT, upload_messages(CAMERA, samples),
                                         fragments=("sample 6", field))

    def test_a_sample_is_named_by_its_source_bounded(self):
        # Sample.source is the client's name for where a sample came from: quoted after
        # its number, printable and cut at 100 characters, never stored.
        samples = acteck_samples()
        samples[5].true_z_mm = -1.0
        samples[5].source = "rail-2026-12-01.csv line 7"
        samples[8].lux = -2.0
        samples[8].source = "y" * 10000 + "\n"
        with self.assertNothingStored(settle_s=0.3):
            self.assertUploadRefused(
                Code.INVALID_ARGUMENT, upload_messages(CAMERA, samples),
                fragments=("sample 6 (rail-2026-12-01.csv line 7) true_z_mm",
                           "sample 9 (" + "y" * 97 + "...) lux"))
        header = pb.RunHeader(camera_id=CAMERA, skip_invalid=True)
        msgs = upload_messages(CAMERA, samples)
        msgs[0] = pb.UploadRunRequest(header=header)
        resp = self.upload(msgs)
        self.assertEqual([(e.row, e.source) for e in resp.errors],
                         [(6, "rail-2026-12-01.csv line 7"), (9, "y" * 97 + "...")])



class UploadStreamTest(_TrainedCamera):
    """An upload that breaks off stores nothing: the run is committed only when the
    stream's final message (UploadRunRequest.end, carrying the number of samples sent)
    arrives and its count matches."""

    def test_upload_with_oversized_later_batch_stores_nothing(self):
        # A later batch above --max-message-bytes: gRPC refuses it, and the batches that
        # came before it must not be stored either.
        samples = acteck_samples()
        big = pb.UploadRunRequest(samples=pb.SampleBatch(samples=samples * 60))
        self.assertGreater(big.ByteSize(), MAX_MESSAGE_BYTES)
        head = upload_messages(CAMERA, samples, batch_size=41, end=False)

        def stream(then_more):
            yield from head
            time.sleep(0.3)  # the first batch reaches the server's writer first
            yield big
            sent = len(samples) * 61
            if then_more:
                yield from head[1:]
                sent += len(samples)
            if HAS_RUN_END:
                yield end_message(sent)

        for then_more in (False, True):
            with self.subTest(batches_after_the_big_one=int(then_more)), \
                    self.assertNothingStored(settle_s=0.5):
                self.assertUploadRefused(Code.RESOURCE_EXHAUSTED, stream(then_more))

    @unittest.skipUnless(HAS_RUN_END, "the proto has no UploadRunRequest.end yet")
    def test_upload_ended_without_end_stores_nothing(self):
        samples = acteck_samples()
        for batch_size in (41, 16):
            with self.subTest(batch_size=batch_size), self.assertNothingStored(settle_s=0.3):
                self.assertUploadRefused(
                    Code.ABORTED, upload_messages(CAMERA, samples, batch_size, end=False))

    @unittest.skipUnless(HAS_RUN_END, "the proto has no UploadRunRequest.end yet")
    def test_upload_whose_end_count_differs_stores_nothing(self):
        samples = acteck_samples()
        for sent in (40, 42, 0):
            stream = upload_messages(CAMERA, samples, end=False) + [end_message(sent)]
            with self.subTest(samples_sent=sent), self.assertNothingStored(settle_s=0.3):
                self.assertUploadRefused(Code.INVALID_ARGUMENT, stream,
                                         fragments=("samples_sent",))

    @unittest.skipUnless(HAS_RUN_END, "the proto has no UploadRunRequest.end yet")
    def test_message_after_end_stores_nothing(self):
        samples = acteck_samples()
        full = upload_messages(CAMERA, samples, batch_size=16)
        for name, extra in (("batch", full[1]), ("end", full[-1]), ("header", full[0])):
            with self.subTest(after_end=name), self.assertNothingStored(settle_s=0.3):
                self.assertUploadRefused(Code.INVALID_ARGUMENT, full + [extra])


class HealthTest(_TrainedCamera):
    """grpc.health.v1.Health answers for the services by name, not only for ""."""

    def test_prediction_service_health_is_serving(self):
        try:
            status = health_check(self.channel, "luxpose.v1.PredictionService")
        except grpc.RpcError as err:
            self.fail(f"Health/Check(luxpose.v1.PredictionService): "
                      f"{err.code().name}: {err.details()}")
        self.assertEqual(status, HEALTH_SERVING, HEALTH_NAMES.get(status, status))


class EchoTest(_TrainedCamera):
    """An error message never echoes unbounded input: an over-long value is named by its
    length (or a short prefix), not repeated in full. Found by this suite; today the
    whole value comes back, and past about 8 KB the status no longer reaches the client
    (gRPC's metadata limit turns it into RESOURCE_EXHAUSTED)."""

    def test_long_camera_id_is_not_echoed(self):
        long_id = "a" * 200
        calls = [
            ("RegisterCamera", self.cal.RegisterCamera,
             pb.RegisterCameraRequest(camera=pb.Camera(id=long_id))),
            ("GetCamera", self.cal.GetCamera, pb.GetCameraRequest(camera_id=long_id)),
            ("Train", self.models.Train, pb.TrainRequest(camera_id=long_id)),
            ("Predict", self.predict.Predict,
             pb.PredictRequest(camera_id=long_id, measurement=measurement())),
        ]
        for name, call, req in calls:
            with self.subTest(rpc=name):
                self.assertRpcError(Code.INVALID_ARGUMENT, call, req, forbidden=(long_id,))
        with self.subTest(rpc="UploadRun"):
            self.assertRpcError(Code.INVALID_ARGUMENT, self.cal.UploadRun,
                                iter(upload_messages(long_id, acteck_samples())),
                                forbidden=(long_id,))

    def test_very_long_values_get_a_short_invalid_argument(self):
        cases = [
            ("camera id of 10000", self.cal.GetCamera,
             pb.GetCameraRequest(camera_id="a" * 10000), "a" * 200),
            ("alias of 5000", self.models.ActivateModel,
             pb.ActivateModelRequest(camera_id=CAMERA, version=1, alias="b" * 5000), "b" * 200),
            ("feature of 5000", self.models.Train,
             pb.TrainRequest(camera_id=CAMERA, features=["q" * 5000]), "q" * 200),
        ]
        for name, call, req, fragment in cases:
            with self.subTest(case=name):
                self.assertRpcError(Code.INVALID_ARGUMENT, call, req, forbidden=(fragment,))


class AuthTest(TokenServerTestCase):
    """The authorization scheme is case-insensitive (RFC 7235), and a call with more than
    one authorization header is UNAUTHENTICATED whatever they hold."""

    def test_lower_case_bearer_is_accepted(self):
        try:
            self.cal.ListCameras(pb.ListCamerasRequest(), timeout=20,
                                 metadata=[("authorization", f"bearer {self.ADMIN}")])
        except grpc.RpcError as err:
            self.fail(f"'bearer <token>' refused: {err.code().name}: {err.details()}")

    def test_two_authorization_headers_are_unauthenticated(self):
        orders = {
            "admin, unknown": [self.ADMIN, "unknown-token"],
            "unknown, admin": ["unknown-token", self.ADMIN],
            "admin, viewer": [self.ADMIN, self.VIEWER],
            "viewer, admin": [self.VIEWER, self.ADMIN],
            "admin twice": [self.ADMIN, self.ADMIN],
        }
        for name, tokens in orders.items():
            metadata = [("authorization", f"Bearer {t}") for t in tokens]
            request = pb.RegisterCameraRequest(camera=pb.Camera(id="two-headers"))
            try:
                with self.subTest(headers=name), self.assertNothingStored(api=False):
                    try:
                        cam = self.cal.RegisterCamera(request, timeout=20, metadata=metadata)
                    except grpc.RpcError as err:
                        self.check_error(err, Code.UNAUTHENTICATED, forbidden=tuple(tokens))
                    else:
                        self.fail(f"expected UNAUTHENTICATED, got OK: registered {cam.id!r}")
            finally:
                # Remove the camera if it was registered after all, for the next order.
                try:
                    self.cal.DeleteCamera(pb.DeleteCameraRequest(camera_id="two-headers"),
                                          timeout=20, metadata=self.bearer(self.ADMIN))
                except grpc.RpcError:
                    pass


if __name__ == "__main__":
    unittest.main()
