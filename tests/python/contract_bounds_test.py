"""The contract's bounds, as a client author meets them: truths and camera parameters
within physical limits, numbers quoted short, aliases named as the contract says, answers
that fit a default 4 MB client however much is stored, and every answer in the robot
frame when the camera has extrinsics (Verify included)."""

import math
import time
import unittest

import grpc

from support import SANITIZED, ClientTestCase, acteck_samples, pb, upload_messages

Code = grpc.StatusCode
CAMERA = "acteck-cw760"
DEFAULT_CLIENT_BYTES = 4 * 1024 * 1024


def measurement(x=-10.7, y=33.3, z=547.0, lux=185.0):
    return pb.Measurement(x_mm=x, y_mm=y, z_mm=z, lux=lux)


class _Trained(ClientTestCase):
    @classmethod
    def setUpClass(cls):
        cls.start_server()
        cls.model = cls.add_trained_camera(CAMERA)
        cls.measured = measurement()


class VerifyTruthLimitsTest(_Trained):
    """Verify's truth obeys a sample's limits, and its timestamp Drift's: refused with
    INVALID_ARGUMENT, nothing stored, and Drift stays finite."""

    def test_truths_beyond_the_limits_are_refused(self):
        cases = {
            "true_z 1e300": dict(true_z_mm=1e300),
            "true_z inf": dict(true_z_mm=math.inf),
            "true_z 0": dict(true_z_mm=0.0),
            "true_x 2e5": dict(true_z_mm=500.0, true_x_mm=2e5),
            "true_y nan": dict(true_z_mm=500.0, true_y_mm=math.nan),
            "timestamp year 10000": dict(true_z_mm=500.0, timestamp_us=253402300800 * 10**6),
            "timestamp negative": dict(true_z_mm=500.0, timestamp_us=-1),
        }
        for name, fields in cases.items():
            with self.subTest(name), self.assertNothingStored():
                details = self.assertRpcError(
                    Code.INVALID_ARGUMENT, self.monitoring.Verify,
                    pb.VerifyRequest(camera_id=CAMERA, measurement=self.measured, **fields))
                self.assertNotIn("0" * 20, details)
        ok = self.monitoring.Verify(pb.VerifyRequest(
            camera_id=CAMERA, measurement=self.measured, true_z_mm=550.0), timeout=20)
        self.assertTrue(ok.answers[0].answered)
        drift = self.monitoring.Drift(pb.DriftRequest(camera_id=CAMERA), timeout=20)
        for v in drift.versions:
            for field, value in v.ListFields():
                if isinstance(value, float):
                    self.assertTrue(math.isfinite(value), f"{field.name}={value}")


class CameraLimitsTest(_Trained):
    """Camera parameters beyond physical limits are INVALID_ARGUMENT, quoted short."""

    def test_parameters_beyond_physical_limits_are_refused(self):
        good = dict(fx=1000, fy=1000, cx=640, cy=360, width=1280, height=720)
        cases = {
            "side 1e300": (good, 1e300),
            "side 0.01": (good, 0.01),
            "fx = fy = 1e-300": (dict(good, fx=1e-300, fy=1e-300), 40.0),
            "fx 1e9": (dict(good, fx=1e9), 40.0),
            "fx below 0.05 of the image": (dict(good, fx=10), 40.0),
            "cx 1e300, size unknown": (dict(fx=1000, fy=1000, cx=1e300, cy=360), 40.0),
            "cx -1e300": (dict(good, cx=-1e300), 40.0),
            "distortion 1e300": (dict(good, distortion=[1e300, 0, 0, 0, 0]), 40.0),
            "distortion_model 7": (dict(good, distortion_model=7), 40.0),
        }
        for i, (name, (intrinsics, side)) in enumerate(cases.items()):
            with self.subTest(name), self.assertNothingStored():
                camera = pb.Camera(id=f"limits-{i}", intrinsics=pb.Intrinsics(**intrinsics),
                                   marker=pb.MarkerSpec(dictionary="DICT_6X6_250",
                                                        marker_ids=[0], side_mm=side))
                details = self.assertRpcError(
                    Code.INVALID_ARGUMENT, self.cal.RegisterCamera,
                    pb.RegisterCameraRequest(camera=camera))
                self.assertNotIn("0" * 20, details)
                self.assertLess(len(details), 200, details)


class ShortNumbersTest(_Trained):
    """Numbers a client sent are quoted in short form, never 301 digits."""

    def test_huge_numbers_come_back_short(self):
        calls = {
            "confidence": (self.predict.Predict, pb.PredictRequest(
                camera_id=CAMERA, measurement=self.measured, confidence=1e300)),
            "scale": (self.cal.SetExtrinsics, pb.SetExtrinsicsRequest(
                camera_id=CAMERA, transform=pb.Extrinsics(
                    rotation=[1, 0, 0, 0, 1, 0, 0, 0, 1], translation=pb.Point3(),
                    scale=1e300))),
            "train confidence": (self.models.Train, pb.TrainRequest(
                camera_id=CAMERA, confidence=1e300)),
        }
        for name, (method, request) in calls.items():
            with self.subTest(name), self.assertNothingStored():
                details = self.assertRpcError(Code.INVALID_ARGUMENT, method, request)
                self.assertIn("1e+300", details)
                self.assertLess(len(details), 200, details)


class AliasNamesTest(_Trained):
    """An alias outside [A-Za-z0-9._-]{1,64} is INVALID_ARGUMENT wherever it is named."""

    def test_bad_alias_names_are_invalid_argument(self):
        for alias in ("bad alias", "a" * 65, "prod/uction", "ü"):
            with self.subTest(alias=alias[:10]):
                self.assertRpcError(Code.INVALID_ARGUMENT, self.predict.Predict,
                                    pb.PredictRequest(camera_id=CAMERA, alias=alias,
                                                      measurement=self.measured),
                                    forbidden=("a" * 65,))
        self.assertRpcError(Code.NOT_FOUND, self.predict.Predict,
                            pb.PredictRequest(camera_id=CAMERA, alias="nowhere",
                                              measurement=self.measured))


class VerifyRobotFrameTest(_Trained):
    """A camera with extrinsics gets every Verify answer in the robot frame too."""

    def test_verify_answers_carry_the_robot_frame(self):
        self.cal.SetExtrinsics(pb.SetExtrinsicsRequest(
            camera_id=CAMERA, transform=pb.Extrinsics(
                rotation=[1, 0, 0, 0, 1, 0, 0, 0, 1],
                translation=pb.Point3(x_mm=100, y_mm=-50, z_mm=10))), timeout=20)
        self.addCleanup(lambda: self.cal.SetExtrinsics(
            pb.SetExtrinsicsRequest(camera_id=CAMERA, clear=True), timeout=20))
        resp = self.monitoring.Verify(pb.VerifyRequest(
            camera_id=CAMERA, measurement=self.measured, true_z_mm=550.0), timeout=20)
        answered = [a for a in resp.answers if a.answered]
        self.assertTrue(answered)
        for a in answered:
            p = a.prediction
            self.assertTrue(p.HasField("robot_x_mm"), a)
            self.assertAlmostEqual(p.robot_x_mm, p.x_mm + 100, places=6)
            self.assertAlmostEqual(p.robot_z_mm, p.z_mm + 10, places=6)
            self.assertGreater(p.extrinsics_id, 0)


class ListCamerasFitsTest(ClientTestCase):
    """4,200 cameras with 1 KB descriptions list through a default 4 MB client in pages
    of at most 3 MiB, each camera once."""

    # Under the sanitizers, fewer (the paging is the same; the byte cut is plain-only).
    CAMERAS = 600 if SANITIZED else 4200

    @classmethod
    def setUpClass(cls):
        cls.start_server()
        description = "d" * 1024
        t0 = time.monotonic()
        futures = [cls.cal.RegisterCamera.future(pb.RegisterCameraRequest(
            camera=pb.Camera(id=f"cam-{i:05d}", description=description)), timeout=120)
            for i in range(cls.CAMERAS)]
        for f in futures:
            f.result()
        cls.register_s = time.monotonic() - t0

    def test_every_camera_listed_in_pages_that_fit(self):
        ids, token, pages = [], "", 0
        while True:
            resp = self.cal.ListCameras(pb.ListCamerasRequest(page_token=token), timeout=30)
            self.assertLess(resp.ByteSize(), DEFAULT_CLIENT_BYTES)
            ids += [c.id for c in resp.cameras]
            pages += 1
            token = resp.next_page_token
            if not token:
                break
        self.assertEqual(len(ids), self.CAMERAS)
        self.assertEqual(len(set(ids)), self.CAMERAS)
        self.assertEqual(ids, sorted(ids))
        self.assertGreater(pages, 0 if SANITIZED else 1)
        small = self.cal.ListCameras(pb.ListCamerasRequest(page_size=7), timeout=30)
        self.assertEqual(len(small.cameras), 7)
        self.assertEqual(small.next_page_token, "cam-00006")
        self.assertRpcError(Code.INVALID_ARGUMENT, self.cal.ListCameras,
                            pb.ListCamerasRequest(page_token="not a token!"))
        print(f"\n  {self.CAMERAS} cameras registered in {self.register_s:.1f} s, "
              f"listed in {pages} pages", flush=True)


class ReportFitsTest(ClientTestCase):
    """The report of a version trained on 50,000 samples fits a default 4 MB client: its
    samples are thinned evenly, and it says how many there were."""

    # Under the sanitizers, just past the cap: the same thinning, a fifth of the work.
    SAMPLES = 13_000 if SANITIZED else 50_000

    @classmethod
    def setUpClass(cls):
        cls.start_server()
        cls.register("big", boundaries_lux=[165.0, 200.0])
        base = acteck_samples()
        samples = []
        for i in range(cls.SAMPLES):
            s = pb.Sample()
            s.CopyFrom(base[i % len(base)])
            s.measured_z_mm += 1e-3 * (i // len(base))
            samples.append(s)
        cls.upload(upload_messages("big", samples, batch_size=2000))
        cls.models.Train(pb.TrainRequest(camera_id="big"), timeout=300)

    def test_report_fits_a_default_client(self):
        report = self.models.GetReport(pb.ReportRequest(camera_id="big"), timeout=300)
        self.assertLess(report.ByteSize(), DEFAULT_CLIENT_BYTES)
        self.assertEqual(report.samples_total, self.SAMPLES)
        self.assertLessEqual(len(report.samples), 12_000)
        self.assertGreaterEqual(len(report.samples), 6_000 if SANITIZED else 10_000)


if __name__ == "__main__":
    unittest.main()
