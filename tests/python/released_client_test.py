"""The wire is v1 whatever the files: a client built from the released single-file
contract (tests/released_proto) registers, uploads, trains, predicts, is refused with
its reason, and reads the same figures as a client built from today's proto/."""

import json
import os
import subprocess
import sys
import unittest

from support import ACTECK_CSV, STUBS_DIR, ClientTestCase, pb

PYTHON = "/usr/bin/python3" if os.access("/usr/bin/python3", os.X_OK) else sys.executable

RELEASED_STUBS = os.environ.get("LUXPOSE_PY_RELEASED_STUBS", "")
SCRIPT = os.path.join(os.path.dirname(__file__), "released", "v1_client.py")


class ReleasedClientTest(ClientTestCase):

    @classmethod
    def setUpClass(cls):
        cls.start_server()

    def test_a_client_of_the_released_file_is_served_as_today(self):
        self.assertTrue(os.path.isfile(os.path.join(
            RELEASED_STUBS, "luxpose", "v1", "luxpose_pb2.py")), RELEASED_STUBS)
        env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
        env["PYTHONPATH"] = os.pathsep.join([RELEASED_STUBS, STUBS_DIR])
        proc = subprocess.run([PYTHON, SCRIPT, self.server.address, ACTECK_CSV],
                              capture_output=True, text=True, timeout=120, env=env)
        self.assertEqual(proc.returncode, 0, proc.stderr[-3000:])
        seen = json.loads(proc.stdout)
        self.assertTrue(seen["module"].startswith(RELEASED_STUBS), seen["module"])
        self.assertEqual(seen["stored_samples"], 41)
        self.assertEqual(seen["version"], 1)
        self.assertEqual(seen["listed"], [1])
        self.assertEqual(seen["refusal_code"], "OUT_OF_RANGE")
        self.assertEqual(seen["refusal_reason"], "OUTSIDE_DEPTH_SPAN")
        self.assertEqual(seen["echo_z_mm"], 547.0)
        # Today's stubs read the same version and answer.
        version = self.models.GetModel(pb.GetModelRequest(camera_id="released", version=1),
                                       timeout=20)
        self.assertEqual(version.holdout.nested.mae_mm, seen["nested_mae_mm"])
        self.assertEqual(len(version.ranges), seen["ranges"])
        m = pb.Measurement(x_mm=-10.7, y_mm=33.3, z_mm=547.0, lux=185.0)
        answer = self.predict.Predict(pb.PredictRequest(camera_id="released", measurement=m),
                                      timeout=20)
        self.assertEqual(answer.z_mm, seen["z_mm"])
        self.assertEqual(answer.version, seen["answer_version"])


if __name__ == "__main__":
    unittest.main()
