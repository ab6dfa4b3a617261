"""Refusals as values, as a client author reads them: every failed call carries a
google.rpc.Status in the trailing metadata grpc-status-details-bin, whose one detail is
a google.rpc.ErrorInfo of domain "luxpose.v1" with the reason and its facts
(docs/api.md).

Read here with the suite's own google.rpc stubs (LUXPOSE_PY_STUBS: protoc's output for
proto/google/rpc), independent of the luxpose package's reading. Each reason is made by
a real request to a real server holding the bundled run, on every RPC that can give it:
Predict, PredictBatch, PredictStream, PredictFrame, PredictFrameStream (answered in
place: error_reason), and Verify (a failed call, and VerifyAnswer.refusal_reason).
Also: the streams and batches that go on past a refusal, x and y passed through along
the measured ray, and the metrics that count refusals.

Not made here: NON_FINITE (no measurement within the accepted limits drives a stored
version past a finite answer).
"""


import math
import os
import shutil
import subprocess
import tempfile
import unittest
import urllib.request

import grpc

from support import CTL_BIN, MAX_MESSAGE_CHARS, acteck_samples, pb, upload_messages
from refusal_support import (CAMERA, FRESH, LEGACY, MARKER_ID, MAX_FRAME_BYTES, SKIPPING,
                             VISION, Code, _ErrorInfoCase, measurement, metric, png,
                             run_measurements, shortest)


class RefusalsTest(_ErrorInfoCase):
    """One server with metrics, frames up to 4 KiB: the bundled run's camera trained
    (v1, production), an untrained camera, a camera that sends frames (trained on the
    bundled run's poses), one whose top light range was skipped, and one serving a
    version from before image spans."""

    @classmethod
    def setUpClass(cls):
        cls.start_server("--max-frame-bytes", str(MAX_FRAME_BYTES), metrics=True)

        cls.model = cls.add_trained_camera(CAMERA)
        cls.register(FRESH, boundaries_lux=[165.0, 200.0])
        # Trained as fixed ranges split at 240 lux: one sample above, so range 1 skipped.
        cls.register(SKIPPING, boundaries_lux=[240.0])
        cls.upload(upload_messages(SKIPPING, acteck_samples()))
        cls.skipping = cls.models.Train(pb.TrainRequest(camera_id=SKIPPING, method="fixed"),
                                        timeout=60)
        # The trained version without its image spans: as versions from before them.
        legacy = pb.ModelVersion()
        legacy.CopyFrom(cls.model)
        for r in legacy.ranges:
            for fit in (r.fit, r.x_fit, r.y_fit):
                for name in ("image_x_min", "image_x_max", "image_y_min", "image_y_max"):
                    fit.ClearField(name)
        cls.register(LEGACY, boundaries_lux=[165.0, 200.0])
        cls.legacy = cls.models.ImportModel(
            pb.ImportModelRequest(camera_id=LEGACY, model=legacy, activate=True), timeout=20)

        # A camera that sends frames: a 208 px square view of a DICT_4X4_50 marker, made
        # by luxposectl make-marker (156 px border at 100 dpi: 40 mm at about 513 mm).
        cls.tmp = tempfile.mkdtemp(prefix="luxpose-refusals-")
        cls.addClassCleanup(shutil.rmtree, cls.tmp, True)
        marker_path = os.path.join(cls.tmp, "marker.png")
        subprocess.run([CTL_BIN, "make-marker", "--dictionary", "DICT_4X4_50", "--id",
                        str(MARKER_ID), "--mm", "40", "--dpi", "100", "--out", marker_path],
                       check=True, capture_output=True, timeout=30)
        with open(marker_path, "rb") as f:
            cls.marker_png = f.read()
        cls.register(VISION, boundaries_lux=[165.0, 200.0],
                     marker=pb.MarkerSpec(dictionary="DICT_4X4_50", side_mm=40,
                                          marker_ids=[MARKER_ID]),
                     intrinsics=pb.Intrinsics(fx=2000, fy=2000, cx=104, cy=104,
                                              width=208, height=208))
        cls.upload(upload_messages(VISION, acteck_samples()))
        cls.models.Train(pb.TrainRequest(camera_id=VISION), timeout=60)

    def scrape(self):
        url = f"http://127.0.0.1:{self.server.metrics_port}/metrics"
        with urllib.request.urlopen(url, timeout=10) as r:
            return r.read().decode()

    def frame_req(self, data, lux=185.0, camera=VISION, **kwargs):
        return pb.FramePredictRequest(camera_id=camera, frame=pb.Frame(encoded=data),
                                      lux=lux, **kwargs)

    # -- outside the trained span ------------------------------------------------------

    def test_outside_lux_span_on_every_prediction_rpc(self):
        meta = self.assertEveryPathFails(Code.OUT_OF_RANGE, "OUTSIDE_LUX_SPAN", CAMERA,
                                         measurement(z=500.0, lux=1000.0), axis="lux",
                                         value="1000", version="1")
        self.assertOutside(meta, 1000.0)
        # The range is the one 1000 lux falls into: the last, open-ended.
        self.assertEqual(int(meta["range"]), len(self.model.ranges) - 1, meta)

    def test_each_axis_outside_names_itself(self):
        m0 = measurement()
        cases = [
            ("lux below", measurement(lux=0.5), "OUTSIDE_LUX_SPAN", "lux", 0.5),
            ("z", measurement(z=1200.0), "OUTSIDE_DEPTH_SPAN", "z", 1200.0),
            ("x/z", measurement(x=5000.0), "OUTSIDE_IMAGE_SPAN", "x/z", 5000.0 / m0.z_mm),
            ("y/z", measurement(y=-5000.0), "OUTSIDE_IMAGE_SPAN", "y/z", -5000.0 / m0.z_mm),
        ]
        for name, m, reason, axis, value in cases:
            with self.subTest(case=name):
                meta = self.assertEveryPathFails(Code.OUT_OF_RANGE, reason, CAMERA, m,
                                                 axis=axis)
                self.assertOutside(meta, value)

    def test_outside_lateral_span_on_a_version_without_image_spans(self):
        for axis, m, value in (("x", measurement(x=5000.0), 5000.0),
                               ("y", measurement(y=-5000.0), -5000.0)):
            with self.subTest(axis=axis):
                meta = self.assertEveryPathFails(
                    Code.OUT_OF_RANGE, "OUTSIDE_LATERAL_SPAN", LEGACY, m, axis=axis,
                    version=str(self.legacy.version))
                self.assertOutside(meta, value)

    def test_allow_extrapolation_answers_instead(self):
        for name, call in self.paths(CAMERA, measurement(lux=1000.0),
                                     allow_extrapolation=True):
            with self.subTest(rpc=name):
                p = call(20)
                self.assertTrue(p.extrapolated)
                self.assertEqual((p.error_code, p.error_reason), (0, ""))

    # -- other refusals ----------------------------------------------------------------

    def test_invalid_measurement_names_the_field(self):
        for axis, m in (("lux", measurement(lux=math.nan)), ("z_mm", measurement(z=-5.0)),
                        ("x_mm", measurement(x=math.inf)), ("lux", measurement(lux=-1.0))):
            with self.subTest(axis=axis, m=str(m).replace("\n", " ")):
                self.assertEveryPathFails(Code.INVALID_ARGUMENT, "INVALID_MEASUREMENT",
                                          CAMERA, m, axis=axis)

    def test_skipped_range(self):
        skipped = [r for r in self.skipping.ranges if r.skipped_reason]
        self.assertEqual([r.index for r in skipped], [1], "range 1 should have been skipped")
        self.assertEveryPathFails(Code.FAILED_PRECONDITION, "SKIPPED_RANGE", SKIPPING,
                                  measurement(z=330.0, lux=245.0), axis="lux",
                                  value="245", range="1", version="1")

    def test_no_interval_counts_one_rejection_and_no_prediction(self):
        self.assertEqual(self.model.interval.count, 41)
        req = pb.PredictRequest(camera_id=CAMERA, measurement=measurement(),
                                confidence=0.9999)
        before = self.scrape()
        meta = self.assertFails(Code.FAILED_PRECONDITION, "NO_INTERVAL",
                                self.predict.Predict, req, axis="confidence",
                                value="0.9999", version="1")
        after = self.scrape()
        self.assertGreater(int(meta["residuals_needed"]), 41, meta)
        rejections = "luxpose_prediction_rejections_total"
        self.assertEqual(metric(after, rejections, reason="no_interval")
                         - metric(before, rejections, reason="no_interval"), 1)
        self.assertEqual(metric(after, "luxpose_predictions_total")
                         - metric(before, "luxpose_predictions_total"), 0)
        # And on the other paths, the same reason.
        self.assertEveryPathFails(Code.FAILED_PRECONDITION, "NO_INTERVAL", CAMERA,
                                  measurement(), request={"confidence": 0.9999},
                                  axis="confidence")

    def test_each_refusal_is_counted_once(self):
        rejections = "luxpose_prediction_rejections_total"
        before = self.scrape()
        with self.assertRaises(grpc.RpcError):
            self.predict.Predict(pb.PredictRequest(camera_id=CAMERA,
                                                   measurement=measurement(lux=1000.0)),
                                 timeout=20)
        ms = run_measurements()[:7]
        ms[3] = measurement(lux=1000.0)
        answers = list(self.predict.PredictStream(iter(
            [pb.PredictRequest(camera_id=CAMERA, measurement=m, continue_on_refusal=True)
             for m in ms]), timeout=20))
        self.assertEqual(len(answers), 7)
        after = self.scrape()
        self.assertEqual(metric(after, rejections, reason="outside_lux_span")
                         - metric(before, rejections, reason="outside_lux_span"), 2)
        self.assertEqual(metric(after, "luxpose_predictions_total", camera=CAMERA)
                         - metric(before, "luxpose_predictions_total", camera=CAMERA), 6)

    def test_a_batch_that_fails_whole_counts_no_predictions(self):
        # Nothing was answered: the corrected measurements before the refused one are
        # not answers the client received.
        ms = run_measurements()[:3] + [measurement(lux=1000.0)]
        before = self.scrape()
        self.assertFails(Code.OUT_OF_RANGE, "OUTSIDE_LUX_SPAN", self.predict.PredictBatch,
                         pb.PredictBatchRequest(camera_id=CAMERA, measurements=ms),
                         index="3")
        after = self.scrape()
        self.assertEqual(metric(after, "luxpose_prediction_rejections_total",
                                reason="outside_lux_span")
                         - metric(before, "luxpose_prediction_rejections_total",
                                  reason="outside_lux_span"), 1)
        self.assertEqual(metric(after, "luxpose_predictions_total", camera=CAMERA)
                         - metric(before, "luxpose_predictions_total", camera=CAMERA), 0,
                         "luxpose_predictions_total moved for a batch that answered nothing")

    def test_no_model_for_an_untrained_camera(self):
        self.assertEveryPathFails(Code.FAILED_PRECONDITION, "NO_MODEL", FRESH,
                                  measurement(), per_item=False, camera_id=FRESH)
        self.assertFails(Code.FAILED_PRECONDITION, "NO_MODEL", self.predict.PredictFrame,
                         self.frame_req(self.marker_png, camera=FRESH))
        self.assertFails(Code.FAILED_PRECONDITION, "NO_MODEL", self.monitoring.Verify,
                         pb.VerifyRequest(camera_id=FRESH, measurement=measurement(),
                                          true_z_mm=420.0))

    def test_camera_not_found(self):
        self.assertEveryPathFails(Code.NOT_FOUND, "CAMERA_NOT_FOUND", "cam-9", measurement(),
                                  per_item=False)
        self.assertFails(Code.NOT_FOUND, "CAMERA_NOT_FOUND", self.predict.PredictFrame,
                         self.frame_req(self.marker_png, camera="cam-9"))
        self.assertFails(Code.NOT_FOUND, "CAMERA_NOT_FOUND", self.monitoring.Verify,
                         pb.VerifyRequest(camera_id="cam-9", measurement=measurement(),
                                          true_z_mm=420.0))

    def test_version_alias_and_confidence_failures(self):
        m = measurement()
        self.assertEveryPathFails(Code.NOT_FOUND, "VERSION_NOT_FOUND", CAMERA, m,
                                  request={"version": 99}, per_item=False,
                                  version="99")
        self.assertEveryPathFails(Code.NOT_FOUND, "ALIAS_NOT_FOUND", CAMERA, m,
                                  request={"alias": "canary"}, per_item=False,
                                  alias="canary")
        self.assertEveryPathFails(Code.INVALID_ARGUMENT, "VERSION_AND_ALIAS", CAMERA, m,
                                  request={"version": 1, "alias": "production"},
                                  per_item=False)
        self.assertEveryPathFails(Code.INVALID_ARGUMENT, "INVALID_CONFIDENCE", CAMERA, m,
                                  request={"confidence": 1.5}, per_item=False,
                                  value="1.5")

    def test_stream_only_fields(self):
        m = measurement()
        for field, value in (("filter", pb.OneEuroFilter(min_cutoff_hz=1)),
                             ("reset_filter", True), ("continue_on_refusal", True)):
            with self.subTest(field=field):
                self.assertFails(Code.INVALID_ARGUMENT, "STREAM_ONLY_FIELD",
                                 self.predict.Predict,
                                 pb.PredictRequest(camera_id=CAMERA, measurement=m,
                                                   **{field: value}))
        self.assertFails(Code.INVALID_ARGUMENT, "STREAM_ONLY_FIELD", self.predict.PredictFrame,
                         self.frame_req(self.marker_png,
                                        filter=pb.OneEuroFilter(min_cutoff_hz=1)))

    def test_batch_too_large(self):
        self.assertFails(Code.INVALID_ARGUMENT, "BATCH_TOO_LARGE", self.predict.PredictBatch,
                         pb.PredictBatchRequest(camera_id=CAMERA,
                                                measurements=[measurement()] * 10001),
                         value="10001", hi="10000")

    def test_metadata_numbers_are_shortest_round_trip_text(self):
        cases = [
            (pb.PredictRequest(camera_id=CAMERA, measurement=measurement(lux=1000.1)),
             Code.OUT_OF_RANGE, "OUTSIDE_LUX_SPAN", "1000.1"),
            (pb.PredictRequest(camera_id=CAMERA, measurement=measurement(z=1200.3)),
             Code.OUT_OF_RANGE, "OUTSIDE_DEPTH_SPAN", "1200.3"),
            (pb.PredictRequest(camera_id=CAMERA, measurement=measurement(), confidence=0.99999),
             Code.FAILED_PRECONDITION, "NO_INTERVAL", "0.99999"),
            (pb.PredictRequest(camera_id=CAMERA, measurement=measurement(), confidence=1.1),
             Code.INVALID_ARGUMENT, "INVALID_CONFIDENCE", "1.1"),
            (pb.PredictRequest(camera_id=CAMERA, measurement=measurement(), confidence=-0.1),
             Code.INVALID_ARGUMENT, "INVALID_CONFIDENCE", "-0.1"),
        ]
        for req, code, reason, value in cases:
            with self.subTest(reason=reason, value=value):
                meta = self.assertFails(code, reason, self.predict.Predict, req)
                self.assertEqual(meta.get("value"), value, meta)
                for key in ("lo", "hi"):
                    if key in meta:
                        self.assertEqual(meta[key], shortest(float(meta[key])), meta)

    def test_failures_of_every_service_carry_error_info(self):
        """Failures with no reason of their own are named by their code."""
        cal, models, mon = self.cal, self.models, self.monitoring
        samples = upload_messages(CAMERA, [pb.Sample(measured_z_mm=-1, true_z_mm=1, lux=1)])
        cases = [
            ("GetCamera", Code.NOT_FOUND, "CAMERA_NOT_FOUND",
             lambda: cal.GetCamera(pb.GetCameraRequest(camera_id="cam-9"), timeout=20)),
            ("RegisterCamera id", Code.INVALID_ARGUMENT, "INVALID_ARGUMENT",
             lambda: cal.RegisterCamera(pb.RegisterCameraRequest(
                 camera=pb.Camera(id="bad id!")), timeout=20)),
            ("RegisterCamera taken", Code.ALREADY_EXISTS, "ALREADY_EXISTS",
             lambda: cal.RegisterCamera(pb.RegisterCameraRequest(
                 camera=pb.Camera(id=CAMERA)), timeout=20)),
            ("ListRuns", Code.INVALID_ARGUMENT, "INVALID_ARGUMENT",
             lambda: cal.ListRuns(pb.ListRunsRequest(camera_id=CAMERA, page_token="zzz"),
                                  timeout=20)),
            ("UploadRun invalid", Code.INVALID_ARGUMENT, "INVALID_SAMPLES",
             lambda: cal.UploadRun(iter(samples), timeout=20)),
            ("UploadRun without end", Code.ABORTED, "ABORTED",
             lambda: cal.UploadRun(iter(upload_messages(CAMERA, acteck_samples()[:8],
                                                        end=False)), timeout=20)),
            ("Detect", Code.FAILED_PRECONDITION, "FAILED_PRECONDITION",
             lambda: cal.Detect(pb.DetectRequest(camera_id=FRESH, frame=pb.Frame(
                 encoded=self.marker_png)), timeout=20)),
            ("RollbackExtrinsics", Code.FAILED_PRECONDITION, "FAILED_PRECONDITION",
             lambda: cal.RollbackExtrinsics(pb.ExtrinsicsRequest(camera_id=CAMERA),
                                            timeout=20)),
            ("Train", Code.FAILED_PRECONDITION, "FAILED_PRECONDITION",
             lambda: models.Train(pb.TrainRequest(camera_id=FRESH), timeout=60)),
            ("ActivateModel", Code.NOT_FOUND, "VERSION_NOT_FOUND",
             lambda: models.ActivateModel(pb.ActivateModelRequest(camera_id=CAMERA,
                                                                  version=99), timeout=20)),
            ("DeleteModel", Code.FAILED_PRECONDITION, "FAILED_PRECONDITION",
             lambda: models.DeleteModel(pb.DeleteModelRequest(camera_id=CAMERA, version=1),
                                        timeout=20)),
            ("RollbackModel", Code.FAILED_PRECONDITION, "FAILED_PRECONDITION",
             lambda: models.RollbackModel(pb.RollbackModelRequest(camera_id=CAMERA),
                                          timeout=20)),
            ("GetReport", Code.NOT_FOUND, "VERSION_NOT_FOUND",
             lambda: models.GetReport(pb.ReportRequest(camera_id=CAMERA, version=99),
                                      timeout=20)),
            ("Drift", Code.INVALID_ARGUMENT, "INVALID_ARGUMENT",
             lambda: mon.Drift(pb.DriftRequest(camera_id=CAMERA, since_unix=-1), timeout=20)),
            ("Compare", Code.FAILED_PRECONDITION, "FAILED_PRECONDITION",
             lambda: mon.Compare(pb.CompareRequest(camera_id=CAMERA, alias="canary"),
                                 timeout=20)),
            ("RunFromVerifications", Code.FAILED_PRECONDITION, "FAILED_PRECONDITION",
             lambda: mon.RunFromVerifications(pb.RunFromVerificationsRequest(
                 camera_id=FRESH), timeout=20)),
        ]
        with self.assertNothingStored(settle_s=0.2):
            for name, code, reason, call in cases:
                with self.subTest(rpc=name):
                    with self.assertRaises(grpc.RpcError) as ctx:
                        call()
                    self.assertReason(ctx.exception, code, reason)

    # -- batches and streams that go on -----------------------------------------------

    def test_batch_fails_whole_with_the_index_of_the_refused_item(self):
        ms = run_measurements()[:5]
        ms[2] = measurement(lux=1000.0)
        meta = self.assertFails(Code.OUT_OF_RANGE, "OUTSIDE_LUX_SPAN",
                                self.predict.PredictBatch,
                                pb.PredictBatchRequest(camera_id=CAMERA, measurements=ms),
                                index="2", axis="lux")
        self.assertOutside(meta, 1000.0)

    def test_batch_with_continue_on_refusal_answers_in_place(self):
        ms = run_measurements()[:5]
        ms[2] = measurement(lux=1000.0)
        resp = self.predict.PredictBatch(pb.PredictBatchRequest(
            camera_id=CAMERA, measurements=ms, continue_on_refusal=True), timeout=20)
        self.assertEqual([p.sequence for p in resp.predictions], list(range(5)))
        for i, p in enumerate(resp.predictions):
            with self.subTest(item=i):
                if i == 2:
                    self.assertRefusedInPlace(p, Code.OUT_OF_RANGE, "OUTSIDE_LUX_SPAN")
                else:
                    self.assertAnswered(p)

    def assertRefusedInPlace(self, p, code, reason):
        self.assertEqual((p.error_code, p.error_reason), (code.value[0], reason))
        self.assertTrue(p.error_message)
        self.assertLess(len(p.error_message), MAX_MESSAGE_CHARS)
        # No position: nothing a controller could move to.
        self.assertEqual((p.x_mm, p.y_mm, p.z_mm, p.version), (0, 0, 0, 0))
        self.assertFalse(p.HasField("robot_x_mm"))

    def assertAnswered(self, p):
        self.assertEqual((p.error_code, p.error_reason, p.error_message), (0, "", ""))
        self.assertEqual(p.version, 1)
        self.assertGreater(p.z_mm, 0)

    def stream(self, ms, continue_at=0, **kwargs):
        """PredictStream of ms, continue_on_refusal on request continue_at (None: on
        none); (answers, the error that ended it or None)."""
        reqs = [pb.PredictRequest(camera_id=CAMERA, measurement=m, **kwargs) for m in ms]
        if continue_at is not None:
            reqs[continue_at].continue_on_refusal = True
        answers = []
        try:
            for p in self.predict.PredictStream(iter(reqs), timeout=20):
                answers.append(p)
        except grpc.RpcError as err:
            return answers, err
        return answers, None

    def seven_with_the_fourth_refused(self):
        ms = run_measurements()[10:17]
        ms[3] = measurement(ms[3].x_mm, ms[3].y_mm, ms[3].z_mm, 1000.0)
        return ms

    def test_stream_with_continue_on_refusal_answers_every_request_in_order(self):
        ms = self.seven_with_the_fourth_refused()
        answers, err = self.stream(ms)
        self.assertIsNone(err, err and err.details())
        self.assertEqual([p.sequence for p in answers], list(range(7)))
        for i, p in enumerate(answers):
            with self.subTest(request=i):
                if i == 3:
                    self.assertRefusedInPlace(p, Code.OUT_OF_RANGE, "OUTSIDE_LUX_SPAN")
                else:
                    self.assertAnswered(p)
                    self.assertEqual(p.measured.z_mm, ms[i].z_mm)

    def test_stream_without_continue_on_refusal_ends_at_the_refusal(self):
        answers, err = self.stream(self.seven_with_the_fourth_refused(), continue_at=None)
        self.assertEqual([p.sequence for p in answers], [0, 1, 2])
        self.assertIsNotNone(err, "the stream went on past the refusal")
        meta = self.assertReason(err, Code.OUT_OF_RANGE, "OUTSIDE_LUX_SPAN", axis="lux")
        self.assertOutside(meta, 1000.0)

    def test_continue_on_refusal_is_read_from_the_first_request_only(self):
        answers, err = self.stream(self.seven_with_the_fourth_refused(), continue_at=1)
        self.assertEqual(len(answers), 3)
        self.assertIsNotNone(err)
        self.assertReason(err, Code.OUT_OF_RANGE, "OUTSIDE_LUX_SPAN")

    def test_a_stream_answers_each_reason_in_place(self):
        cases = [(measurement(lux=math.nan), Code.INVALID_ARGUMENT, "INVALID_MEASUREMENT"),
                 (measurement(z=1200.0), Code.OUT_OF_RANGE, "OUTSIDE_DEPTH_SPAN"),
                 (measurement(x=5000.0), Code.OUT_OF_RANGE, "OUTSIDE_IMAGE_SPAN"),
                 (measurement(), None, "")]
        answers, err = self.stream([m for m, _, _ in cases])
        self.assertIsNone(err)
        for p, (m, code, reason) in zip(answers, cases):
            with self.subTest(reason=reason):
                if code is None:
                    self.assertAnswered(p)
                else:
                    self.assertRefusedInPlace(p, code, reason)
        # A request for an unknown version fails in place too, with its own reason.
        answers, err = self.stream([measurement(), measurement()], version=99)
        self.assertIsNone(err)
        self.assertEqual([(p.error_code, p.error_reason) for p in answers],
                         [(Code.NOT_FOUND.value[0], "VERSION_NOT_FOUND")] * 2)

    # -- x and y passed through ------------------------------------------------------

    def test_passed_through_x_and_y_stay_on_the_measured_ray(self):
        ms = run_measurements()[::4] + [measurement()]
        unary = [self.predict.Predict(pb.PredictRequest(camera_id=CAMERA, measurement=m),
                                      timeout=20) for m in ms]
        batch = self.predict.PredictBatch(pb.PredictBatchRequest(
            camera_id=CAMERA, measurements=ms), timeout=20).predictions
        stream, err = self.stream(ms, continue_at=None)
        self.assertIsNone(err)
        # Every batch and stream answer carries its index.
        self.assertEqual([p.sequence for p in batch], list(range(len(ms))))
        self.assertEqual([p.sequence for p in stream], list(range(len(ms))))
        passed = 0
        for name, answers in (("Predict", unary), ("PredictBatch", batch),
                              ("PredictStream", stream)):
            for m, p in zip(ms, answers):
                with self.subTest(rpc=name, z=m.z_mm):
                    self.assertNotAlmostEqual(p.z_mm, m.z_mm, delta=1.0)  # z corrected
                    for axis, corrected in (("x", p.x_corrected), ("y", p.y_corrected)):
                        if corrected:
                            continue
                        passed += 1
                        got = getattr(p, f"{axis}_mm") / p.z_mm
                        want = getattr(m, f"{axis}_mm") / m.z_mm
                        self.assertAlmostEqual(got, want, delta=1e-9,
                                               msg=f"{axis}/z {got!r} != measured {want!r}")
        # The bundled run moves the marker along z only: x is never corrected.
        self.assertGreaterEqual(passed, 3 * len(ms))

    # -- frames ------------------------------------------------------------------------

    def test_predict_frame_failures(self):
        call = self.predict.PredictFrame
        self.assertFails(Code.INVALID_ARGUMENT, "FRAME_TOO_SMALL", call,
                         self.frame_req(png(1, 1)), value="1", lo="32")
        self.assertFails(Code.INVALID_ARGUMENT, "INVALID_FRAME", call,
                         self.frame_req(b"not an image"))
        self.assertFails(Code.RESOURCE_EXHAUSTED, "FRAME_TOO_LARGE", call,
                         self.frame_req(b"\0" * (MAX_FRAME_BYTES + 1)))
        self.assertFails(Code.INVALID_ARGUMENT, "FRAME_SIZE_MISMATCH", call,
                         self.frame_req(png(64, 32)))
        self.assertFails(Code.INVALID_ARGUMENT, "INVALID_MEASUREMENT", call,
                         self.frame_req(self.marker_png, lux=math.nan), axis="lux")
        # A frame without the marker is an answer, not an error.
        blank = call(self.frame_req(png(208, 208)), timeout=20)
        self.assertFalse(blank.found)

    def test_predict_frame_refusal_names_the_marker(self):
        meta = self.assertFails(Code.OUT_OF_RANGE, "OUTSIDE_LUX_SPAN", self.predict.PredictFrame,
                                self.frame_req(self.marker_png, lux=1000.0),
                                marker=str(MARKER_ID), axis="lux")
        self.assertOutside(meta, 1000.0)
        answered = self.predict.PredictFrame(
            self.frame_req(self.marker_png, allow_extrapolation=True), timeout=20)
        self.assertTrue(answered.found)
        self.assertEqual([m.detection.id for m in answered.markers], [MARKER_ID])

    def test_predict_frame_stream_answers_each_failure_in_place(self):
        cases = [(self.frame_req(png(1, 1)), Code.INVALID_ARGUMENT, "FRAME_TOO_SMALL"),
                 (self.frame_req(b"junk"), Code.INVALID_ARGUMENT, "INVALID_FRAME"),
                 (self.frame_req(png(208, 208)), None, ""),
                 (self.frame_req(self.marker_png, lux=1000.0), Code.OUT_OF_RANGE,
                  "OUTSIDE_LUX_SPAN"),
                 (self.frame_req(self.marker_png, lux=-1.0), Code.INVALID_ARGUMENT,
                  "INVALID_MEASUREMENT"),
                 (self.frame_req(b"\0" * (MAX_FRAME_BYTES + 1)), Code.RESOURCE_EXHAUSTED,
                  "FRAME_TOO_LARGE"),
                 (self.frame_req(png(64, 32)), Code.INVALID_ARGUMENT, "FRAME_SIZE_MISMATCH"),
                 (self.frame_req(self.marker_png, confidence=0.9999, allow_extrapolation=True),
                  Code.FAILED_PRECONDITION, "NO_INTERVAL"),
                 (self.frame_req(self.marker_png, camera=FRESH), Code.FAILED_PRECONDITION,
                  "NO_MODEL"),
                 (self.frame_req(self.marker_png, camera="cam-9"), Code.NOT_FOUND,
                  "CAMERA_NOT_FOUND"),
                 (self.frame_req(self.marker_png, allow_extrapolation=True), None, "")]
        answers = list(self.predict.PredictFrameStream(iter([c[0] for c in cases]),
                                                       timeout=30))
        self.assertEqual([a.sequence for a in answers], list(range(len(cases))))
        for a, (_, code, reason) in zip(answers, cases):
            with self.subTest(sequence=a.sequence, reason=reason):
                self.assertEqual(a.error_reason, reason, a.error_message)
                if code is None:
                    self.assertEqual((a.error_code, a.error_message), (0, ""))
                else:
                    self.assertEqual(a.error_code, code.value[0], a.error_message)
                    self.assertTrue(a.error_message)
                    self.assertLess(len(a.error_message), MAX_MESSAGE_CHARS)
                    self.assertEqual(len(a.markers), 0)
        self.assertTrue(answers[-1].found)

    # -- verification ------------------------------------------------------------------

    def test_verify_failures_carry_error_info(self):
        self.assertFails(Code.INVALID_ARGUMENT, "INVALID_MEASUREMENT", self.monitoring.Verify,
                         pb.VerifyRequest(camera_id=CAMERA, measurement=measurement(lux=-1.0),
                                          true_z_mm=420.0), axis="lux")
        self.assertFails(Code.INVALID_ARGUMENT, "INVALID_CONFIDENCE", self.monitoring.Verify,
                         pb.VerifyRequest(camera_id=CAMERA, measurement=measurement(),
                                          true_z_mm=420.0, confidence=1.5))

    def test_verify_answer_names_its_refusal_reason(self):
        cases = [(measurement(lux=1000.0), "OUTSIDE_LUX_SPAN"),
                 (measurement(z=1200.0), "OUTSIDE_DEPTH_SPAN"),
                 (measurement(x=5000.0), "OUTSIDE_IMAGE_SPAN"),
                 (measurement(), "")]
        for m, reason in cases:
            with self.subTest(reason=reason):
                r = self.monitoring.Verify(pb.VerifyRequest(
                    camera_id=CAMERA, measurement=m, true_z_mm=420.0), timeout=20)
                self.assertEqual([a.alias for a in r.answers], ["production"])
                a = r.answers[0]
                self.assertEqual(a.refusal_reason, reason, a.refusal)
                self.assertEqual(a.answered, not reason)
                self.assertEqual(bool(a.refusal), bool(reason), a.refusal)
                self.assertEqual(a.HasField("prediction"), not reason)


if __name__ == "__main__":
    unittest.main()
