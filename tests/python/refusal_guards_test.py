"""Refusals with no measurement at fault, as a client author reads them: a stored version
quarantined when the server starts (VERSION_QUARANTINED), and failures of the token
check, whose reason is their code's name."""

import os
import sqlite3
import unittest
from unittest import mock

import grpc

from support import TokenServerTestCase, pb
import server as server_module
from refusal_support import CAMERA, Code, _ErrorInfoCase, measurement


class QuarantinedVersionTest(_ErrorInfoCase):
    """A stored version gone bad (hand-edited) is quarantined when the server next
    starts: Predict on it is FAILED_PRECONDITION VERSION_QUARANTINED."""

    @classmethod
    def setUpClass(cls):
        cls.start_server()
        cls.add_trained_camera(CAMERA)
        cls.channel.close()
        first = cls.server
        first._terminate(5)  # stopped, its directory (and database) kept
        con = sqlite3.connect(first.db_path)
        try:
            con.executescript(
                "DROP TRIGGER IF EXISTS range_models_immutable;"
                "UPDATE range_models SET lux_min = 9e999 WHERE camera_id = 'acteck-cw760';")
        finally:
            con.close()
        os.remove(first.port_file)
        # The same directory, hence the same database, for the second server.
        with mock.patch.object(server_module.tempfile, "mkdtemp", return_value=first.dir):
            cls.start_server()

    def test_predict_on_a_quarantined_version(self):
        self.assertEveryPathFails(Code.FAILED_PRECONDITION, "VERSION_QUARANTINED", CAMERA,
                                  measurement(), version="1")
        answers = list(self.predict.PredictStream(iter([pb.PredictRequest(
            camera_id=CAMERA, measurement=measurement(), continue_on_refusal=True)]),
            timeout=20))
        self.assertEqual([(a.error_code, a.error_reason) for a in answers],
                         [(Code.FAILED_PRECONDITION.value[0], "VERSION_QUARANTINED")])


class AuthFailuresTest(TokenServerTestCase, _ErrorInfoCase):
    """Failures with no reason of their own carry their code's name as reason."""

    def test_unauthenticated_and_permission_denied(self):
        req = pb.RegisterCameraRequest(camera=pb.Camera(id="denied-cam"))
        self.assertFails(Code.UNAUTHENTICATED, "UNAUTHENTICATED", self.cal.RegisterCamera, req)
        with self.assertRaises(grpc.RpcError) as ctx:
            self.cal.RegisterCamera(req, timeout=20, metadata=self.bearer(self.VIEWER))
        self.assertReason(ctx.exception, Code.PERMISSION_DENIED, "PERMISSION_DENIED")
        taken = pb.RegisterCameraRequest(camera=pb.Camera(id=CAMERA))
        self.cal.RegisterCamera(taken, timeout=20, metadata=self.bearer(self.ADMIN))
        with self.assertRaises(grpc.RpcError) as ctx:
            self.cal.RegisterCamera(taken, timeout=20, metadata=self.bearer(self.ADMIN))
        self.assertReason(ctx.exception, Code.ALREADY_EXISTS, "ALREADY_EXISTS")


if __name__ == "__main__":
    unittest.main()
