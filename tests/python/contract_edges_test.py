"""The contract at its edges: physical limits, never NaN, uploads all or nothing, health
per service, no unbounded echo, and the authorization header as RFC 7235 reads it.

A class still marked @defect states a part of the contract that is not met yet; it is
skipped unless LUXPOSE_DEFECT_TESTS=1 and joins the suite once its fix lands. To run them:

  LUXPOSE_DEFECT_TESTS=1 LUXPOSE_PY_STUBS=DIR python3 -m unittest contract_edges_test -v

(from tests/python, or with discover as in luxpose_client_test.py).
"""

import os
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
        cls.register(CAMERA, boundaries_lux=[165.0, 200.0])
        cls.upload(upload_messages(CAMERA, acteck_samples()))
        cls.model = cls.models.Train(pb.TrainRequest(camera_id=CAMERA), timeout=60)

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


@defect
class TrainedSpanDefectsTest(_TrainedCamera):
    """Every measured coordinate outside the version's trained span is OUT_OF_RANGE."""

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


class SampleRangeDefectsTest(_TrainedCamera):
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



class UploadStreamDefectsTest(_TrainedCamera):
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


class HealthDefectsTest(_TrainedCamera):
    """grpc.health.v1.Health answers for the services by name, not only for ""."""

    def test_prediction_service_health_is_serving(self):
        try:
            status = health_check(self.channel, "luxpose.v1.PredictionService")
        except grpc.RpcError as err:
            self.fail(f"Health/Check(luxpose.v1.PredictionService): "
                      f"{err.code().name}: {err.details()}")
        self.assertEqual(status, HEALTH_SERVING, HEALTH_NAMES.get(status, status))


class EchoDefectsTest(_TrainedCamera):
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


class AuthDefectsTest(TokenServerTestCase):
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
