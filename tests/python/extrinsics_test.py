"""Camera extrinsics as a client author sees them: SetExtrinsics from point pairs or a
transform, answers that carry the robot frame next to the camera frame, history and
rollback, and bad input refused with INVALID_ARGUMENT, a short message, nothing stored."""

import math

import grpc

from support import ClientTestCase, acteck_samples, ctl_json, pb

CAMERA = "acteck-cw760"
Code = grpc.StatusCode

# 90 degrees about z, then 100 mm along x and 20 mm along z.
QUARTER_TURN = [0, -1, 0, 1, 0, 0, 0, 0, 1]


class ExtrinsicsContractTest(ClientTestCase):

    @classmethod
    def setUpClass(cls):
        cls.start_server()
        cls.add_trained_camera(CAMERA)

    def predict_req(self):
        s = acteck_samples()[20]
        return pb.PredictRequest(camera_id=CAMERA, measurement=pb.Measurement(
            x_mm=s.measured_x_mm, y_mm=s.measured_y_mm, z_mm=s.measured_z_mm, lux=s.lux))

    def test_transform_maps_every_answer_and_rolls_back(self):
        before = self.predict.Predict(self.predict_req(), timeout=20)
        self.assertFalse(before.HasField("robot_x_mm"))
        r = self.cal.SetExtrinsics(pb.SetExtrinsicsRequest(
            camera_id=CAMERA, transform=pb.Extrinsics(
                rotation=QUARTER_TURN, translation=pb.Point3(x_mm=100, z_mm=20))),
            timeout=20)
        self.assertAlmostEqual(r.extrinsics.angle_deg, 90, places=9)
        self.assertEqual(r.extrinsics.source, "matrix")
        p = self.predict.Predict(self.predict_req(), timeout=20)
        self.assertEqual(p.extrinsics_id, r.extrinsics.id)
        self.assertAlmostEqual(p.robot_x_mm, 100 - p.y_mm, places=9)
        self.assertAlmostEqual(p.robot_y_mm, p.x_mm, places=9)
        self.assertAlmostEqual(p.robot_z_mm, p.z_mm + 20, places=9)
        # The depth variance stays along the robot's z (R maps z onto z here).
        self.assertAlmostEqual(p.robot_covariance_mm2[8], p.z_sd_mm ** 2, places=9)
        self.assertAlmostEqual(p.robot_z_hi.z_mm, p.z_hi_mm + 20, places=9)
        doc = ctl_json(self.server.address, "predict", CAMERA, "--x", str(p.measured.x_mm),
                       "--y", str(p.measured.y_mm), "--z", str(p.measured.z_mm), "--lux",
                       str(p.measured.lux))
        self.assertAlmostEqual(doc["robot"]["x_mm"], p.robot_x_mm, places=6)
        history = self.cal.ListExtrinsics(pb.ExtrinsicsRequest(camera_id=CAMERA), timeout=20)
        self.assertEqual(history.current_id, r.extrinsics.id)
        self.cal.RollbackExtrinsics(pb.ExtrinsicsRequest(camera_id=CAMERA), timeout=20)
        after = self.predict.Predict(self.predict_req(), timeout=20)
        self.assertFalse(after.HasField("robot_x_mm"))

    def test_bad_extrinsics_store_nothing(self):
        long_id = "c" * 300
        tilted = list(QUARTER_TURN)
        tilted[0] = 0.01
        pairs = pb.PointPairs(pairs=[
            pb.PointPair(camera_x_mm=i, camera_y_mm=2 * i, camera_z_mm=300 + i,
                         robot_x_mm=i, robot_y_mm=2 * i, robot_z_mm=300 + i)
            for i in range(5)])
        cases = [
            (Code.INVALID_ARGUMENT, pb.SetExtrinsicsRequest(
                camera_id=CAMERA, transform=pb.Extrinsics(rotation=tilted)),
             ["not orthonormal", "1e-6"]),
            (Code.INVALID_ARGUMENT, pb.SetExtrinsicsRequest(
                camera_id=CAMERA, transform=pb.Extrinsics(rotation=[1, 0, 0])),
             ["9 numbers"]),
            (Code.INVALID_ARGUMENT, pb.SetExtrinsicsRequest(camera_id=CAMERA, pairs=pairs),
             ["collinear"]),
            (Code.INVALID_ARGUMENT, pb.SetExtrinsicsRequest(
                camera_id=CAMERA, transform=pb.Extrinsics(
                    rotation=QUARTER_TURN, translation=pb.Point3(x_mm=math.inf))),
             ["finite"]),
            (Code.INVALID_ARGUMENT, pb.SetExtrinsicsRequest(camera_id=long_id, clear=True),
             []),
            (Code.NOT_FOUND, pb.SetExtrinsicsRequest(camera_id="nope", clear=True), ["nope"]),
        ]
        for code, req, fragments in cases:
            with self.subTest(code=code.name, fragments=fragments):
                with self.assertNothingStored():
                    self.assertRpcError(code, self.cal.SetExtrinsics, req,
                                        forbidden=(long_id,), fragments=fragments)
