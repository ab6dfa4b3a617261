"""The luxpose contract as an independent client sees it.

Written against proto/luxpose/v1/ and docs/api.md only: Python's grpc with
stubs generated from the proto, a real luxpose-server on a free loopback port, and
luxposectl as a second, independent client to compare answers with. Every error case
checks the exact status code, that the message is short and names what was wrong, and,
where nothing should be stored, that the SQLite file and the API's listings are what
they were before (and that the file passes PRAGMA integrity_check).

Run by ctest as python_client (tests/CMakeLists.txt); by hand, with the python3 that has
Debian's python3-grpcio and python3-protobuf (/usr/bin/python3):
  LUXPOSE_PY_STUBS=DIR LUXPOSE_SERVER_BIN=... LUXPOSECTL_BIN=... \
    /usr/bin/python3 -m unittest discover -s tests/python -p '*_test.py' -v
"""

import math
import unittest

import grpc

from support import (HAS_RUN_END, HEALTH_NAMES, HEALTH_SERVING, ClientTestCase,
                     TokenServerTestCase, acteck_samples, ctl_json, db_dump, end_message,
                     health_check, non_finite_fields, pb, read_run_csv,
                     upload_messages)

CAMERA = "acteck-cw760"
LONG_ID = "a" * 200
# The README's example stop, and stops of the bundled run (all inside the trained span).
POINTS = [(-10.7, 33.3, 547.0, 185.0)] + [
    (r["measured_x_mm"], r["measured_y_mm"], r["measured_z_mm"], r["lux"])
    for r in read_run_csv()[::8]]
Code = grpc.StatusCode


def measurement(x=-10.7, y=33.3, z=547.0, lux=185.0):
    return pb.Measurement(x_mm=x, y_mm=y, z_mm=z, lux=lux)


class ClientContractTest(ClientTestCase):
    """One server; the ACTECK CW-760 registered, its bundled run uploaded and trained."""

    @classmethod
    def setUpClass(cls):
        cls.start_server()
        cls.camera = cls.register(CAMERA, boundaries_lux=[165.0, 200.0])
        cls.uploaded = cls.upload(upload_messages(CAMERA, acteck_samples(), batch_size=16,
                                             source_file="acteck_cw760.csv"))
        cls.model = cls.models.Train(pb.TrainRequest(camera_id=CAMERA), timeout=60)

    # -- helpers -------------------------------------------------------------------

    def predict_req(self, m, **kwargs):
        return pb.PredictRequest(camera_id=CAMERA, measurement=m, **kwargs)

    def all_predict_paths(self, m, **kwargs):
        """(name, call) for Predict, PredictBatch and PredictStream with one measurement;
        each call returns the one Prediction."""
        def unary(timeout=20):
            return self.predict.Predict(self.predict_req(m, **kwargs), timeout=timeout)

        def batch(timeout=20):
            resp = self.predict.PredictBatch(pb.PredictBatchRequest(
                camera_id=CAMERA, measurements=[m], **kwargs), timeout=timeout)
            self.assertEqual(len(resp.predictions), 1)
            return resp.predictions[0]

        def stream(timeout=20):
            answers = list(self.predict.PredictStream(
                iter([self.predict_req(m, **kwargs)]), timeout=timeout))
            self.assertEqual(len(answers), 1)
            return answers[0]

        return [("Predict", unary), ("PredictBatch", batch), ("PredictStream", stream)]

    def assertPathsFail(self, code, m, fragments=(), forbidden=(), **kwargs):
        with self.assertNothingStored():
            for name, call in self.all_predict_paths(m, **kwargs):
                with self.subTest(rpc=name):
                    self.assertRpcError(code, call, fragments=fragments, forbidden=forbidden)

    # -- the happy path ----------------------------------------------------------------

    def test_register_upload_train(self):
        self.assertEqual(self.camera.id, CAMERA)
        self.assertEqual(list(self.camera.boundaries_lux), [165.0, 200.0])
        self.assertEqual(self.uploaded.accepted, 41)
        self.assertEqual(self.uploaded.rejected, 0)
        self.assertGreater(self.uploaded.run_id, 0)

        runs = self.cal.ListRuns(pb.ListRunsRequest(camera_id=CAMERA), timeout=20).runs
        self.assertEqual([(r.id, r.samples) for r in runs], [(self.uploaded.run_id, 41)])
        self.assertEqual((runs[0].lux_min, runs[0].lux_max), (26.0, 250.0))

        self.assertEqual(self.model.camera_id, CAMERA)
        self.assertEqual(self.model.version, 1)
        self.assertEqual(self.model.sample_count, 41)
        self.assertEqual(list(self.model.run_ids), [self.uploaded.run_id])
        self.assertIn(self.model.method, ("simple", "fixed", "fixed-fallback", "fixed-shrunk", "auto"))
        # Every method says the stops it was judged on; the interval, every scale tried.
        for m in self.model.methods:
            self.assertEqual(m.stops, 41, m.method)
            self.assertEqual(m.not_compared, "", m.method)
        self.assertTrue(all(c.stops == 41 for c in self.model.candidates))
        kinds = [c.kind for c in self.model.interval.scale_candidates]
        self.assertEqual(kinds, ["constant", "z", "z2", "lux"])
        self.assertEqual(sum(c.chosen for c in self.model.interval.scale_candidates), 1)
        self.assertGreater(self.model.interval.score_rms_mm, 0)
        # The first version of a camera serves at once.
        cam = self.cal.GetCamera(pb.GetCameraRequest(camera_id=CAMERA), timeout=20)
        self.assertEqual(cam.serving_version, 1)
        self.assertEqual(dict(cam.aliases), {"production": 1})
        self.assertEqual(db_dump(self.server.db_path)["integrity"], ["ok"])

    def test_predict_batch_stream_and_luxposectl_agree(self):
        ms = [measurement(*p) for p in POINTS]
        unary = [self.predict.Predict(self.predict_req(m), timeout=20) for m in ms]
        batch = self.predict.PredictBatch(
            pb.PredictBatchRequest(camera_id=CAMERA, measurements=ms), timeout=20).predictions
        stream = list(self.predict.PredictStream(
            iter([self.predict_req(m) for m in ms]), timeout=20))
        self.assertEqual(len(batch), len(ms))
        self.assertEqual(len(stream), len(ms))

        for i, (x, y, z, lux) in enumerate(POINTS):
            with self.subTest(point=POINTS[i]):
                ctl = ctl_json(self.server.address, "predict", CAMERA, "--x", repr(x),
                               "--y", repr(y), "--z", repr(z), "--lux", repr(lux))
                self.assertEqual(ctl["version"], self.model.version)
                for name, p in (("Predict", unary[i]), ("PredictBatch", batch[i]),
                                ("PredictStream", stream[i])):
                    # Every answer names the version that gave it.
                    self.assertEqual(p.version, self.model.version, name)
                    self.assertFalse(p.extrapolated, name)
                    self.assertEqual(non_finite_fields(p), [], name)
                    self.assertTrue(math.isclose(p.z_mm, ctl["z_mm"], rel_tol=1e-12,
                                                 abs_tol=1e-9),
                                    f"{name} z {p.z_mm!r} != luxposectl z {ctl['z_mm']!r}")
                    self.assertEqual(p.measured.z_mm, z, name)
                    self.assertEqual(p.measured.lux, lux, name)
                    # The default interval (0.95) holds the corrected z.
                    self.assertAlmostEqual(p.confidence, 0.95, places=12, msg=name)
                    self.assertLessEqual(p.z_lo_mm, p.z_mm, name)
                    self.assertGreaterEqual(p.z_hi_mm, p.z_mm, name)
                    # A standard deviation for a pose covariance, inside the interval.
                    self.assertGreater(p.z_sd_mm, 0, name)
                    self.assertLess(p.z_sd_mm, p.z_hi_mm - p.z_mm, name)
                    self.assertEqual(ctl["z_sd_mm"], p.z_sd_mm, name)

        # An interval whose scale follows the measurement is not one width for all.
        widths = {round(p.z_hi_mm - p.z_lo_mm, 9) for p in unary}
        scale = self.model.interval.scale.kind
        self.assertIn(scale, ("constant", "z", "z2", "lux"))
        if scale != "constant":
            self.assertGreater(len(widths), 1, scale)

        # The README's example: 547 mm measured at 185 lux is about 420.87 mm.
        self.assertAlmostEqual(unary[0].z_mm, 420.869, delta=0.01)

    def test_pinned_version_and_alias_answer_the_same(self):
        m = measurement()
        default = self.predict.Predict(self.predict_req(m), timeout=20)
        pinned = self.predict.Predict(self.predict_req(m, version=1), timeout=20)
        aliased = self.predict.Predict(self.predict_req(m, alias="production"), timeout=20)
        self.assertEqual(default.version, 1)
        self.assertEqual(pinned.version, 1)
        self.assertEqual(aliased.version, 1)
        self.assertEqual(default.z_mm, pinned.z_mm)
        self.assertEqual(default.z_mm, aliased.z_mm)

    def test_health_serving(self):
        status = health_check(self.channel, "")
        self.assertEqual(status, HEALTH_SERVING, HEALTH_NAMES.get(status, status))

    # -- bad inputs ------------------------------------------------------------------

    def test_unknown_camera_is_not_found(self):
        with self.assertNothingStored():
            calls = [
                ("GetCamera", self.cal.GetCamera, pb.GetCameraRequest(camera_id="cam-9")),
                ("ListRuns", self.cal.ListRuns, pb.ListRunsRequest(camera_id="cam-9")),
                ("Train", self.models.Train, pb.TrainRequest(camera_id="cam-9")),
                ("ListModels", self.models.ListModels,
                 pb.ListModelsRequest(camera_id="cam-9")),
                ("Predict", self.predict.Predict,
                 pb.PredictRequest(camera_id="cam-9", measurement=measurement())),
                ("PredictBatch", self.predict.PredictBatch,
                 pb.PredictBatchRequest(camera_id="cam-9", measurements=[measurement()])),
            ]
            for name, call, req in calls:
                with self.subTest(rpc=name):
                    self.assertRpcError(Code.NOT_FOUND, call, req, fragments=("cam-9",))
            with self.subTest(rpc="PredictStream"):
                self.assertRpcError(
                    Code.NOT_FOUND, self.predict.PredictStream,
                    iter([pb.PredictRequest(camera_id="cam-9", measurement=measurement())]),
                    fragments=("cam-9",))
            with self.subTest(rpc="UploadRun"):
                self.assertRpcError(Code.NOT_FOUND, self.cal.UploadRun,
                                    iter(upload_messages("cam-9", acteck_samples())),
                                    fragments=("cam-9",))

    def test_bad_camera_id_is_invalid_argument(self):
        # Only the length of the message is bounded here: whether a 200-character id is
        # echoed back is in contract_edges_test.py.
        for bad in ("bad id!", LONG_ID, ""):
            calls = [
                ("RegisterCamera", self.cal.RegisterCamera,
                 pb.RegisterCameraRequest(camera=pb.Camera(id=bad))),
                ("GetCamera", self.cal.GetCamera, pb.GetCameraRequest(camera_id=bad)),
                ("Train", self.models.Train, pb.TrainRequest(camera_id=bad)),
                ("Predict", self.predict.Predict,
                 pb.PredictRequest(camera_id=bad, measurement=measurement())),
            ]
            with self.assertNothingStored():
                for name, call, req in calls:
                    with self.subTest(rpc=name, id=bad[:20]):
                        self.assertRpcError(Code.INVALID_ARGUMENT, call, req,
                                            fragments=("camera id",))
                with self.subTest(rpc="UploadRun", id=bad[:20]):
                    self.assertRpcError(Code.INVALID_ARGUMENT, self.cal.UploadRun,
                                        iter(upload_messages(bad, acteck_samples())),
                                        fragments=("camera id",))

    def test_registering_a_taken_id_is_already_exists(self):
        with self.assertNothingStored():
            self.assertRpcError(Code.ALREADY_EXISTS, self.cal.RegisterCamera,
                                pb.RegisterCameraRequest(camera=pb.Camera(id=CAMERA)),
                                fragments=(CAMERA,))

    def test_non_finite_measurement_is_invalid_argument(self):
        for field in ("x", "y", "z", "lux"):
            for value in (math.nan, math.inf, -math.inf):
                kwargs = {field: value}
                with self.subTest(field=field, value=value):
                    self.assertPathsFail(Code.INVALID_ARGUMENT, measurement(**kwargs),
                                         fragments=("lux" if field == "lux" else f"{field}_mm",))

    def test_lux_outside_trained_span_is_out_of_range(self):
        # Trained on 26..250 lux: 1000 lux is outside, 0.5 lux too.
        for lux in (1000.0, 0.5):
            with self.subTest(lux=lux):
                self.assertPathsFail(Code.OUT_OF_RANGE, measurement(z=500.0, lux=lux),
                                     fragments=("allow_extrapolation",))

    def test_measured_z_outside_trained_span_is_out_of_range(self):
        self.assertPathsFail(Code.OUT_OF_RANGE, measurement(z=1200.0),
                             fragments=("allow_extrapolation",))

    def test_allow_extrapolation_answers_flagged(self):
        for m in (measurement(z=500.0, lux=1000.0), measurement(z=1200.0)):
            for name, call in self.all_predict_paths(m, allow_extrapolation=True):
                with self.subTest(rpc=name, z=m.z_mm, lux=m.lux):
                    p = call()
                    self.assertTrue(p.extrapolated)
                    self.assertEqual(p.version, self.model.version)
                    self.assertEqual(non_finite_fields(p), [])
        # Inside the span, the flag changes nothing.
        inside = self.predict.Predict(self.predict_req(measurement(), allow_extrapolation=True),
                                      timeout=20)
        self.assertFalse(inside.extrapolated)

    def test_confidence_outside_0_1_is_invalid_argument(self):
        for confidence in (1.5, 1.0, -0.2):
            with self.subTest(confidence=confidence):
                self.assertPathsFail(Code.INVALID_ARGUMENT, measurement(),
                                     confidence=confidence, fragments=("confidence",))

    def test_unknown_interval_scale_is_invalid_argument(self):
        with self.assertRaises(grpc.RpcError) as e:
            self.models.Train(pb.TrainRequest(camera_id=CAMERA, interval_scale="cubic"),
                              timeout=20)
        self.assertEqual(e.exception.code(), Code.INVALID_ARGUMENT)
        self.assertIn("constant, z, z2, lux", e.exception.details())
        self.assertNotIn("cubic", e.exception.details())  # input is never echoed

    def test_closed_sets_are_also_enums_and_either_form_trains(self):
        # Answers carry each closed set as its string and, beside it, as an enum.
        m = self.model
        self.assertEqual(pb.TrainingMethod.Name(m.method_kind),
                         "TRAINING_METHOD_" + m.method.upper().replace("-", "_"))
        for c in m.candidates:
            self.assertEqual(pb.TrainingMethod.Name(c.method_kind),
                             "TRAINING_METHOD_" + c.method.upper().replace("-", "_"))
        self.assertEqual(pb.IntervalScaleKind.Name(m.interval.scale.scale_kind),
                         "INTERVAL_SCALE_KIND_" + m.interval.scale.kind.upper())
        self.assertEqual(m.holdout.scheme_kind,
                         pb.HOLDOUT_SCHEME_LEAVE_ONE_STOP_OUT
                         if m.holdout.scheme == "leave-one-stop-out"
                         else pb.HOLDOUT_SCHEME_K_FOLD_BY_STOP)
        # A training may force the method by enum: the same version as by name (on a
        # camera of its own, so that the class's versions stay as they are).
        cam = "enum-cam"
        self.register(cam, boundaries_lux=[165.0, 200.0])
        self.upload(upload_messages(cam, acteck_samples(), batch_size=16))
        by_enum = self.models.Train(pb.TrainRequest(
            camera_id=cam, method_kind=pb.TRAINING_METHOD_SIMPLE,
            interval_scale_kind=pb.INTERVAL_SCALE_KIND_CONSTANT), timeout=60)
        self.assertEqual((by_enum.method, by_enum.interval.scale.kind), ("simple", "constant"))
        by_name = self.models.Train(pb.TrainRequest(
            camera_id=cam, method="simple", interval_scale="constant"), timeout=60)
        self.assertEqual(by_name.ranged.mae_mm, by_enum.ranged.mae_mm)
        # Both forms given must agree; an unknown enum value is refused.
        for req, field in ((pb.TrainRequest(camera_id=cam, method="auto",
                                            method_kind=pb.TRAINING_METHOD_SIMPLE),
                            "method and method_kind disagree"),
                           (pb.TrainRequest(camera_id=cam, method_kind=99),
                            "method_kind 99 is unknown"),
                           (pb.TrainRequest(camera_id=cam, interval_scale="z",
                                            interval_scale_kind=pb.INTERVAL_SCALE_KIND_LUX),
                            "interval_scale and interval_scale_kind disagree")):
            with self.subTest(field=field), self.assertNothingStored():
                self.assertRpcError(Code.INVALID_ARGUMENT, self.models.Train, req,
                                    fragments=(field,))
        self.cal.DeleteCamera(pb.DeleteCameraRequest(camera_id=cam), timeout=20)

    def test_version_and_alias_together_is_invalid_argument(self):
        self.assertPathsFail(Code.INVALID_ARGUMENT, measurement(), version=1,
                             alias="production")

    def test_unknown_version_is_not_found(self):
        self.assertPathsFail(Code.NOT_FOUND, measurement(), version=99, fragments=("99",))

    def test_activating_a_missing_version_is_not_found_and_aliases_stay(self):
        with self.assertNothingStored():
            for alias in ("", "production", "staging"):
                with self.subTest(alias=alias):
                    self.assertRpcError(
                        Code.NOT_FOUND, self.models.ActivateModel,
                        pb.ActivateModelRequest(camera_id=CAMERA, version=99, alias=alias),
                        fragments=("99",))
        cam = self.cal.GetCamera(pb.GetCameraRequest(camera_id=CAMERA), timeout=20)
        self.assertEqual(dict(cam.aliases), {"production": 1})

    def test_deleting_an_aliased_version_is_failed_precondition(self):
        with self.assertNothingStored():
            self.assertRpcError(Code.FAILED_PRECONDITION, self.models.DeleteModel,
                                pb.DeleteModelRequest(camera_id=CAMERA, version=1),
                                fragments=("production",))
        got = self.models.GetModel(pb.GetModelRequest(camera_id=CAMERA, version=1), timeout=20)
        self.assertEqual(list(got.aliases), ["production"])

    def test_upload_without_header_stores_nothing(self):
        samples = acteck_samples()
        header, *batches = upload_messages(CAMERA, samples, end=False)
        end = [end_message(len(samples))] if HAS_RUN_END else []
        cases = {
            "batches only": batches + end,
            "header after a batch": batches[:1] + [header] + batches[1:] + end,
            "empty stream": [],
            "second header": [header] + batches + [header] + end,
        }
        for name, stream in cases.items():
            with self.subTest(case=name), self.assertNothingStored(settle_s=0.2):
                self.assertRpcError(Code.INVALID_ARGUMENT, self.cal.UploadRun, iter(stream),
                                    fragments=("header",))

    def test_upload_with_one_invalid_sample_stores_nothing(self):
        spoilers = [
            (5, "lux", -3.0),
            (5, "measured_z_mm", math.nan),
            (40, "true_z_mm", math.inf),   # in the last batch
            (20, "measured_x_mm", -math.inf),
        ]
        for index, field, value in spoilers:
            samples = acteck_samples()
            setattr(samples[index], field, value)
            with self.subTest(sample=index + 1, field=field, value=value), \
                    self.assertNothingStored(settle_s=0.2):
                self.assertRpcError(
                    Code.INVALID_ARGUMENT, self.cal.UploadRun,
                    iter(upload_messages(CAMERA, samples, batch_size=16)),
                    fragments=(f"sample {index + 1}", field))

    def test_upload_of_no_samples_stores_nothing(self):
        with self.assertNothingStored(settle_s=0.2):
            self.assertRpcError(Code.INVALID_ARGUMENT, self.cal.UploadRun,
                                iter(upload_messages(CAMERA, [])))


class TokenAuthTest(TokenServerTestCase):
    """With --tokens: `authorization: Bearer <token>` and the roles of docs/security.md."""

    def test_bearer_token_is_accepted(self):
        cam = self.cal.RegisterCamera(
            pb.RegisterCameraRequest(camera=pb.Camera(id="auth-cam")), timeout=20,
            metadata=self.bearer(self.ADMIN))
        self.assertEqual(cam.id, "auth-cam")
        listed = self.cal.ListCameras(pb.ListCamerasRequest(), timeout=20,
                                      metadata=self.bearer(self.VIEWER))
        self.assertIn("auth-cam", [c.id for c in listed.cameras])

    def test_missing_or_unknown_token_is_unauthenticated(self):
        cases = {
            "no header": None,
            "unknown token": self.bearer("not-a-known-token"),
            "no scheme": [("authorization", self.ADMIN)],
            "basic scheme": [("authorization", f"Basic {self.ADMIN}")],
        }
        for name, metadata in cases.items():
            with self.subTest(case=name), self.assertNothingStored(api=False):
                self.assertRpcError(
                    Code.UNAUTHENTICATED, self.cal.RegisterCamera,
                    pb.RegisterCameraRequest(camera=pb.Camera(id="refused-cam")),
                    metadata=metadata, forbidden=(self.ADMIN,))

    def test_viewer_may_not_register_a_camera(self):
        with self.assertNothingStored(api=False):
            self.assertRpcError(
                Code.PERMISSION_DENIED, self.cal.RegisterCamera,
                pb.RegisterCameraRequest(camera=pb.Camera(id="viewer-cam")),
                metadata=self.bearer(self.VIEWER), fragments=("viewer-1",),
                forbidden=(self.VIEWER,))

    def test_health_needs_no_token(self):
        self.assertEqual(health_check(self.channel, ""), HEALTH_SERVING)


if __name__ == "__main__":
    unittest.main()
