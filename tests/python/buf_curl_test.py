"""The server as `buf curl` sees it: a generic client that knows nothing but what server
reflection describes. It lists every service and method, checks health and predicts."""

import json
import os
import subprocess
import unittest

from support import ClientTestCase, pb

BUF = os.environ.get("LUXPOSE_BUF_BIN", os.path.join(
    os.path.dirname(__file__), "..", "..", "build-tools", "node_modules", ".bin", "buf"))
CAMERA = "acteck-cw760"


class BufCurlTest(ClientTestCase):

    @classmethod
    def setUpClass(cls):
        cls.start_server()
        cls.add_trained_camera(CAMERA)

    def buf(self, *args):
        proc = subprocess.run(
            [BUF, "curl", "--protocol", "grpc", "--http2-prior-knowledge", *args],
            capture_output=True, text=True, timeout=60)
        self.assertEqual(proc.returncode, 0, proc.stderr)
        return proc.stdout

    def url(self, path=""):
        return f"http://{self.server.address}{path}"

    def test_reflection_lists_every_service_and_method(self):
        services = self.buf("--list-services", self.url()).split()
        for name in ("grpc.health.v1.Health", "luxpose.v1.CalibrationService",
                     "luxpose.v1.ModelService", "luxpose.v1.PredictionService",
                     "luxpose.v1.DiagnosticsService"):
            self.assertIn(name, services)
        methods = self.buf("--list-methods", self.url()).split()
        for name in ("grpc.health.v1.Health/Check", "luxpose.v1.PredictionService/Predict",
                     "luxpose.v1.CalibrationService/UploadRun",
                     "luxpose.v1.ModelService/WatchModels"):
            self.assertIn(name, methods)

    def test_health_check(self):
        for service in ("", "luxpose.v1.PredictionService"):
            with self.subTest(service=service):
                out = self.buf("-d", json.dumps({"service": service}),
                               self.url("/grpc.health.v1.Health/Check"))
                self.assertEqual(json.loads(out)["status"], "SERVING")

    def test_predict_answers_as_the_typed_client(self):
        m = {"x_mm": -10.7, "y_mm": 33.3, "z_mm": 547.0, "lux": 185.0}
        out = json.loads(self.buf(
            "-d", json.dumps({"camera_id": CAMERA, "measurement": m}),
            self.url("/luxpose.v1.PredictionService/Predict")))
        typed = self.predict.Predict(
            pb.PredictRequest(camera_id=CAMERA, measurement=pb.Measurement(**m)), timeout=20)
        self.assertAlmostEqual(out["zMm"], typed.z_mm, places=9)
        self.assertEqual(int(out["version"]), typed.version)


if __name__ == "__main__":
    unittest.main()
