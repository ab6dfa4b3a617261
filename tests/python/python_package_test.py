"""The luxpose Python package as a user uses it: imported from build/python
(LUXPOSE_PY_PACKAGE), against a real server holding the bundled run.

Refusals raise luxpose.Refused (a grpc.RpcError) with the reason, axis, value and
accepted domain of the server's ErrorInfo; other failures luxpose.Error. predict_stream
yields answers and Refused values in order. An operator's flow (register, upload_csv,
train, activate) and a frame run (upload_frames) on fresh cameras. The package installs
offline with pip and imports from where it was installed, reading its error details
without registering google.rpc in the default descriptor pool. The example controller
(examples/robot_controller.py) runs against the server and exits 0.
"""

import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import grpc

from support import (ACTECK_CSV, CTL_BIN, EXAMPLES_DIR, MAX_MESSAGE_CHARS, PACKAGE_DIR,
                     ClientTestCase, TokenServerTestCase, read_run_csv)
from front_proxy import HAPROXY, FrontProxy, make_cert

import luxpose

CAMERA = "acteck-cw760"
PYTHON = "/usr/bin/python3" if os.access("/usr/bin/python3", os.X_OK) else sys.executable
MARKER_ID = 3
VISION = {"marker": {"dictionary": "DICT_4X4_50", "side_mm": 40, "marker_ids": [MARKER_ID]},
          "intrinsics": {"fx": 2000, "fy": 2000, "cx": 104, "cy": 104, "width": 208,
                         "height": 208}}


def rows():
    return read_run_csv()


def child_env(**extra):
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env.update(GRPC_ENABLE_FORK_SUPPORT="0", **extra)
    return env


class PackageTest(ClientTestCase):
    """One server with the bundled run's camera trained (v1, production)."""

    @classmethod
    def setUpClass(cls):
        cls.start_server()
        cls.add_trained_camera(CAMERA)
        cls.client = luxpose.Client(cls.server.address)
        cls.addClassCleanup(cls.client.close)
        cls.tmp = tempfile.mkdtemp(prefix="luxpose-package-")
        cls.addClassCleanup(shutil.rmtree, cls.tmp, True)

    def test_imported_from_the_built_package(self):
        self.assertEqual(os.path.dirname(os.path.dirname(os.path.abspath(luxpose.__file__))),
                         os.path.abspath(PACKAGE_DIR))
        self.assertRegex(luxpose.__version__, r"^\d+\.\d+\.\d+$")
        self.assertIs(luxpose.LuxposeError, luxpose.Error)
        self.assertTrue(issubclass(luxpose.Refused, luxpose.Error))
        self.assertTrue(issubclass(luxpose.Error, grpc.RpcError))
        self.assertEqual(self.client.health(), "SERVING")
        self.assertEqual(self.client.health("luxpose.v1.PredictionService"), "SERVING")

    def test_an_answer(self):
        r = rows()[20]
        p = self.client.predict(CAMERA, x_mm=r["measured_x_mm"], y_mm=r["measured_y_mm"],
                                z_mm=r["measured_z_mm"], lux=r["lux"])
        self.assertIsInstance(p, luxpose.Prediction)
        self.assertEqual((p.version, p.extrapolated, p.robot), (1, False, None))
        self.assertAlmostEqual(p.confidence, 0.95)
        self.assertTrue(p.has_interval)
        self.assertLessEqual(p.z_lo_mm, p.z_mm)
        self.assertLessEqual(p.z_mm, p.z_hi_mm)
        self.assertLess(abs(p.z_mm - r["true_z_mm"]), 20.0)
        self.assertFalse(p.x_corrected)
        self.assertAlmostEqual(p.x_mm / p.z_mm, r["measured_x_mm"] / r["measured_z_mm"],
                               delta=1e-9)
        self.assertEqual(p.proto.z_mm, p.z_mm)
        self.assertEqual(p.measured_z_mm, r["measured_z_mm"])

    def test_a_refusal_is_a_refused_rpc_error(self):
        with self.assertRaises(luxpose.Refused) as ctx:
            self.client.predict(CAMERA, x_mm=-10.7, y_mm=33.3, z_mm=500.0, lux=1000.0)
        r = ctx.exception
        self.assertIsInstance(r, grpc.RpcError)
        self.assertEqual((r.code(), r.status_code), (grpc.StatusCode.OUT_OF_RANGE,) * 2)
        self.assertEqual(r.details(), r.message)
        self.assertLess(len(r.message), MAX_MESSAGE_CHARS)
        self.assertEqual((r.reason, r.axis, r.value), ("OUTSIDE_LUX_SPAN", "lux", 1000.0))
        self.assertEqual(r.error_domain, luxpose.DOMAIN)
        self.assertEqual(set(r.domain), {"lo", "hi", "version", "range"})
        self.assertIsInstance(r.domain["lo"], float)
        self.assertIsInstance(r.domain["hi"], float)
        self.assertGreater(r.value, r.domain["hi"])
        self.assertEqual(r.domain["version"], 1)
        self.assertIsInstance(r.domain["range"], int)
        self.assertEqual(r.metadata["axis"], "lux")
        self.assertTrue(r.is_refusal)
        self.assertIn("OUTSIDE_LUX_SPAN", str(r))

    def test_the_interval_refusal(self):
        with self.assertRaises(luxpose.Refused) as ctx:
            self.client.predict(CAMERA, -10.7, 33.3, 547.0, 185.0, confidence=0.9999)
        r = ctx.exception
        self.assertEqual((r.status_code, r.reason, r.axis, r.value),
                         (grpc.StatusCode.FAILED_PRECONDITION, "NO_INTERVAL", "confidence",
                          0.9999))
        self.assertGreater(int(r.metadata["residuals_needed"]), 41)

    def test_a_failure_that_is_no_refusal_is_an_error(self):
        with self.assertRaises(luxpose.Error) as ctx:
            self.client.predict("cam-9", -10.7, 33.3, 547.0, 185.0)
        e = ctx.exception
        self.assertNotIsInstance(e, luxpose.Refused)
        self.assertIsInstance(e, grpc.RpcError)
        self.assertEqual((e.code(), e.reason), (grpc.StatusCode.NOT_FOUND, "CAMERA_NOT_FOUND"))
        self.assertFalse(e.is_refusal)
        # No server at all: gRPC's own failure, named by its code.
        with luxpose.Client("127.0.0.1:1", timeout=2) as nowhere:
            with self.assertRaises(luxpose.Error) as ctx:
                nowhere.predict(CAMERA, -10.7, 33.3, 547.0, 185.0)
        self.assertEqual(ctx.exception.reason, ctx.exception.code().name)

    def test_predict_stream_yields_answers_and_refusals_in_order(self):
        class Pose:  # an object with attributes, as a tracker's might be
            def __init__(self, r):
                self.x_mm, self.y_mm = r["measured_x_mm"], r["measured_y_mm"]
                self.z_mm, self.lux = r["measured_z_mm"], r["lux"]

        run = rows()[10:17]
        ms = [run[0], Pose(run[1]),
              (run[2]["measured_x_mm"], run[2]["measured_y_mm"], run[2]["measured_z_mm"],
               run[2]["lux"]),
              dict(run[3], lux=1000.0),
              {"x_mm": run[4]["measured_x_mm"], "y_mm": run[4]["measured_y_mm"],
               "z_mm": run[4]["measured_z_mm"], "lux": run[4]["lux"], "timestamp_us": 5},
              run[5], run[6]]
        got = list(self.client.predict_stream(CAMERA, iter(ms)))
        self.assertEqual(len(got), 7)
        for i, a in enumerate(got):
            with self.subTest(i=i):
                self.assertEqual(a.sequence, i)
                if i == 3:
                    self.assertIsInstance(a, luxpose.Refused)
                    self.assertEqual((a.status_code, a.reason),
                                     (grpc.StatusCode.OUT_OF_RANGE, "OUTSIDE_LUX_SPAN"))
                    self.assertTrue(a.message)
                else:
                    self.assertIsInstance(a, luxpose.Prediction)
                    self.assertEqual(a.measured_z_mm, run[i]["measured_z_mm"])

    def test_predict_stream_may_be_left_early_and_fails_on_a_bad_measurement(self):
        endless = ({"x_mm": -10.7, "y_mm": 33.3, "z_mm": 547.0, "lux": 185.0}
                   for _ in iter(int, 1))
        stream = self.client.predict_stream(CAMERA, endless)
        self.assertEqual([next(stream).sequence for _ in range(3)], [0, 1, 2])
        stream.close()
        # A measurement the client cannot read: the ones before it are answered, then it
        # is raised.
        got = []
        with self.assertRaises(ValueError):
            for a in self.client.predict_stream(CAMERA, [rows()[0], rows()[1], {"x_mm": 1}]):
                got.append(a)
        self.assertEqual([a.sequence for a in got], [0, 1])
        # A request that fails is answered in place too, as an Error of its reason.
        got = list(self.client.predict_stream(CAMERA, rows()[:2], version=1, alias="x"))
        self.assertEqual([(type(a), a.reason) for a in got],
                         [(luxpose.Error, "VERSION_AND_ALIAS")] * 2)
        # A failure of the stream itself raises.
        with luxpose.Client("127.0.0.1:1") as nowhere:
            with self.assertRaises(luxpose.Error) as ctx:
                list(nowhere.predict_stream(CAMERA, rows()[:2], timeout=5))
        self.assertEqual(ctx.exception.code(), grpc.StatusCode.UNAVAILABLE)

    def test_predict_batch(self):
        ms = rows()[:5]
        ms[2] = dict(ms[2], lux=1000.0)
        with self.assertRaises(luxpose.Refused) as ctx:
            self.client.predict_batch(CAMERA, ms)
        self.assertEqual((ctx.exception.reason, ctx.exception.index), ("OUTSIDE_LUX_SPAN", 2))
        got = self.client.predict_batch(CAMERA, ms, continue_on_refusal=True)
        self.assertEqual([type(a) for a in got], [luxpose.Prediction] * 2 + [luxpose.Refused]
                         + [luxpose.Prediction] * 2)
        self.assertEqual(got[2].sequence, 2)
        self.assertEqual({a.version for a in got if isinstance(a, luxpose.Prediction)}, {1})

    def test_operator_flow_on_a_fresh_camera(self):
        cam = "operator-cam"
        camera = self.client.register_camera(cam, boundaries_lux=[165.0, 200.0],
                                             description="python package test")
        self.assertEqual(list(camera.boundaries_lux), [165.0, 200.0])
        with self.assertRaises(luxpose.Refused) as ctx:
            self.client.predict(cam, -10.7, 33.3, 547.0, 185.0)
        self.assertEqual(ctx.exception.reason, "NO_MODEL")
        uploaded = self.client.upload_csv(cam, ACTECK_CSV, note="from the package test")
        self.assertEqual((uploaded.accepted, uploaded.rejected), (41, 0))
        first = self.client.train(cam)
        self.assertEqual((first.version, first.sample_count), (1, 41))
        second = self.client.train(cam, method="simple")
        self.assertEqual(second.version, 2)
        self.assertEqual(self.client.predict(cam, -10.7, 33.3, 547.0, 185.0).version, 1)
        moved = self.client.activate(cam, 2)
        self.assertEqual((moved.alias, moved.version, moved.previous_version),
                         ("production", 2, 1))
        self.assertEqual(self.client.predict(cam, -10.7, 33.3, 547.0, 185.0).version, 2)
        self.assertEqual(dict(self.client.get_camera(cam).aliases), {"production": 2})
        # The same forced training again is no worse and answers all v2 answers.
        third = self.client.train(cam, method="simple", activate_if_better=True)
        self.assertTrue(third.HasField("activation"))
        self.assertTrue(third.activation.activated, third.activation.reason)
        self.assertIn("answers all that production (version 2) answers",
                      third.activation.reason)
        self.assertEqual(dict(self.client.get_camera(cam).aliases), {"production": 3})
        self.assertEqual(list(third.warnings), [])  # poses from another tracker
        with self.assertRaises(grpc.RpcError) as ctx:
            self.client.train(cam, activate=True, activate_if_better=True)
        self.assertEqual(ctx.exception.code(), grpc.StatusCode.INVALID_ARGUMENT)

    def test_a_bad_run_csv_is_named_and_sends_nothing(self):
        path = os.path.join(self.tmp, "typo.csv")
        with open(path, "w") as f:
            f.write("true_x_mm,true_y_mm,true_z_mm,measured_x_mm,measured_y_mm,"
                    "measured_z_mm,luks\n0,0,250,-13,23,322,250\n")
        with self.assertNothingStored():
            with self.assertRaisesRegex(ValueError, "unknown column 'luks'"):
                self.client.upload_csv(CAMERA, path)
        with open(path, "w") as f:
            f.write("lux,true_z_mm,true_y_mm,true_x_mm,measured_z_mm,measured_y_mm,"
                    "measured_x_mm,stop\n\n250,250,0,0,322,23,-13,\n200,260,0,0,x,23,-13,2\n")
        with self.assertRaisesRegex(ValueError, "line 4, column 'measured_z_mm'"):
            luxpose.read_run_csv(path)

    def test_upload_frames(self):
        cam = "frames-cam"
        self.client.register_camera(cam, boundaries_lux=[165.0, 200.0], **VISION)
        folder = os.path.join(self.tmp, "frames")
        os.makedirs(folder)
        subprocess.run([CTL_BIN, "make-marker", "--dictionary", "DICT_4X4_50", "--id",
                        str(MARKER_ID), "--mm", "40", "--dpi", "100", "--out",
                        os.path.join(folder, "marker.png")],
                       check=True, capture_output=True, timeout=30)
        lines = ["file,true_x_mm,true_y_mm,true_z_mm,lux,stop"]
        for stop in range(3):
            for frame in range(2):
                name = f"stop{stop}_f{frame}.png"
                shutil.copy(os.path.join(folder, "marker.png"), os.path.join(folder, name))
                lines.append(f"{name},0,0,{500 + 10 * stop},185,{stop}")
        with open(os.path.join(folder, "manifest.csv"), "w") as f:
            f.write("\n".join(lines) + "\n")
        stops = luxpose.read_frame_manifest(folder)
        self.assertEqual([(s.stop, len(s.files), s.true_z_mm) for s in stops],
                         [(0, 2, 500.0), (1, 2, 510.0), (2, 2, 520.0)])
        resp = self.client.upload_frames(cam, folder, drop_first_frames=0)
        self.assertEqual((resp.accepted, resp.rejected), (3, 0))
        self.assertEqual([(d.frames, d.frames_found, d.source) for d in resp.detections],
                         [(2, 2, f"stop{s}_f0.png and 1 more") for s in range(3)])
        self.assertAlmostEqual(resp.detections[0].measured_z_mm, 512.82, delta=0.5)
        self.assertEqual(list(resp.warnings), [])  # measured within 3% of the truth
        # The same frames said to be 100 mm nearer: measured depth 1.25x the truth, on
        # the axis, so both likely causes are named.
        with open(os.path.join(folder, "manifest.csv"), "w") as f:
            f.write("\n".join(line.replace(",0,0,5", ",0,0,4") for line in lines) + "\n")
        off = self.client.upload_frames(cam, folder, drop_first_frames=0)
        self.assertEqual(len(off.warnings), 1, off)
        self.assertIn("measured depth is 1.25x the true depth", off.warnings[0])
        self.assertIn("is the marker 32 mm, not 40?", off.warnings[0])
        self.assertIn("is the focal length", off.warnings[0])
        with open(os.path.join(folder, "manifest.csv"), "w") as f:
            f.write("\n".join(lines) + "\n")
        # A frame the manifest names but the folder lacks: named, nothing sent.
        os.remove(os.path.join(folder, "stop2_f1.png"))
        with self.assertNothingStored():
            with self.assertRaisesRegex(FileNotFoundError, "stop2_f1.png"):
                self.client.upload_frames(cam, folder)
        # Frames of one stop that disagree on the truth.
        with open(os.path.join(folder, "manifest.csv"), "w") as f:
            f.write("file,true_x_mm,true_y_mm,true_z_mm,lux,stop\n"
                    "stop0_f0.png,0,0,500,185,7\nstop0_f1.png,0,0,501,185,7\n")
        with self.assertRaisesRegex(ValueError, "line 3: stop 7 has other ground truth"):
            self.client.upload_frames(cam, folder)

    def test_predict_frame(self):
        cam = "frame-predict-cam"
        self.client.register_camera(cam, boundaries_lux=[165.0, 200.0], **VISION)
        self.client.upload_csv(cam, ACTECK_CSV)
        self.client.train(cam)
        marker = os.path.join(self.tmp, "predict-marker.png")
        subprocess.run([CTL_BIN, "make-marker", "--dictionary", "DICT_4X4_50", "--id",
                        str(MARKER_ID), "--mm", "40", "--dpi", "100", "--out", marker],
                       check=True, capture_output=True, timeout=30)
        answer = self.client.predict_frame(cam, marker, lux=185.0, allow_extrapolation=True)
        self.assertTrue(answer.found)
        self.assertEqual([m.id for m in answer.markers], [MARKER_ID])
        self.assertTrue(answer.markers[0].prediction.extrapolated)
        with self.assertRaises(luxpose.Refused) as ctx:
            self.client.predict_frame(cam, marker, lux=1000.0)
        self.assertEqual((ctx.exception.reason, ctx.exception.metadata.get("marker")),
                         ("OUTSIDE_LUX_SPAN", str(MARKER_ID)))
        with self.assertRaises(luxpose.Error) as ctx:
            self.client.predict_frame(cam, b"not an image", lux=185.0)
        self.assertEqual(ctx.exception.reason, "INVALID_FRAME")
        self.assertNotIsInstance(ctx.exception, luxpose.Refused)

    def test_pip_installs_it_offline(self):
        pip = subprocess.run([PYTHON, "-m", "pip", "--version"], capture_output=True)
        if pip.returncode != 0:
            self.skipTest(f"pip is missing for {PYTHON} (scripts/setup installs python3-pip)")
        source = os.path.join(self.tmp, "source")  # pip builds in the tree: a copy
        shutil.copytree(PACKAGE_DIR, source)
        target = os.path.join(self.tmp, "installed")
        proc = subprocess.run(
            [PYTHON, "-m", "pip", "install", "--no-build-isolation", "--no-deps",
             "--no-index", "--disable-pip-version-check", "--target", target, source],
            capture_output=True, text=True, timeout=300, env=child_env())
        self.assertEqual(proc.returncode, 0, proc.stdout[-2000:] + proc.stderr[-2000:])
        check = (
            "import sys, luxpose\n"
            "from luxpose import errors\n"
            "from luxpose.v1 import camera_pb2, prediction_service_pb2_grpc\n"
            "from google.protobuf import descriptor_pool\n"
            "print(luxpose.__file__)\n"
            "c = luxpose.Client(sys.argv[1])\n"
            "print(c.health())\n"
            "try:\n"
            "    c.predict('acteck-cw760', -10.7, 33.3, 500.0, 1000.0)\n"
            "except luxpose.Refused as r:\n"
            "    print(r.reason, r.axis, r.value)\n"
            "try:\n"
            "    descriptor_pool.Default().FindMessageTypeByName('google.rpc.Status')\n"
            "    print('google.rpc.Status is in the default pool')\n"
            "except KeyError:\n"
            "    print('default pool clean')\n")
        proc = subprocess.run([PYTHON, "-c", check, self.server.address], cwd=self.tmp,
                              capture_output=True, text=True, timeout=60,
                              env=child_env(PYTHONPATH=target))
        self.assertEqual(proc.returncode, 0, proc.stderr[-2000:])
        lines = proc.stdout.splitlines()
        self.assertTrue(lines[0].startswith(os.path.join(target, "luxpose")), lines)
        self.assertEqual(lines[1:], ["SERVING", "OUTSIDE_LUX_SPAN lux 1000.0",
                                     "default pool clean"])

    def test_example_controller(self):
        script = os.path.join(EXAMPLES_DIR, "robot_controller.py")
        proc = subprocess.run(
            [PYTHON, script, "--server", self.server.address, "--camera", CAMERA],
            capture_output=True, text=True, timeout=120,
            env=child_env(PYTHONPATH=PACKAGE_DIR))
        self.assertEqual(proc.returncode, 0, proc.stdout[-2000:] + proc.stderr[-2000:])
        out = proc.stdout
        self.assertIn("refused OUTSIDE_LUX_SPAN", out)
        self.assertRegex(out, r"answered 37, refused 4; round trip p50 [\d.]+ ms, "
                              r"p99 [\d.]+ ms")
        self.assertEqual(len([l for l in out.splitlines() if " move to " in l]), 37)
        # A failure that is no refusal stops the controller.
        proc = subprocess.run(
            [PYTHON, script, "--server", self.server.address, "--camera", "cam-9"],
            capture_output=True, text=True, timeout=60, env=child_env(PYTHONPATH=PACKAGE_DIR))
        self.assertEqual(proc.returncode, 1, proc.stdout[-2000:] + proc.stderr[-2000:])
        self.assertIn("CAMERA_NOT_FOUND", proc.stderr)


class TokenTest(TokenServerTestCase):
    """A token goes as `authorization: Bearer <token>` on every call."""

    def test_token(self):
        with luxpose.Client(self.server.address, token=self.ADMIN) as admin:
            self.assertEqual(admin.register_camera("token-cam").id, "token-cam")
        with luxpose.Client(self.server.address) as anonymous:
            with self.assertRaises(luxpose.Error) as ctx:
                anonymous.get_camera("token-cam")
        self.assertEqual(ctx.exception.reason, "UNAUTHENTICATED")
        with luxpose.Client(self.server.address, token=self.VIEWER) as viewer:
            self.assertEqual(viewer.get_camera("token-cam").id, "token-cam")
            with self.assertRaises(luxpose.Error) as ctx:
                viewer.register_camera("viewer-cam")
            self.assertEqual(ctx.exception.reason, "PERMISSION_DENIED")
            self.assertNotIn(self.VIEWER, repr(viewer) + str(ctx.exception))


@unittest.skipUnless(HAPROXY, "haproxy is not installed (scripts/setup installs it)")
class TlsTest(ClientTestCase):
    """tls= trusts a CA: through deploy/haproxy.cfg's TLS front, as a fleet serves."""

    @classmethod
    def setUpClass(cls):
        cls.start_server()
        cls.dir = tempfile.mkdtemp(prefix="luxpose-package-tls-")
        cls.addClassCleanup(shutil.rmtree, cls.dir, True)
        cls.cert, bundle = make_cert(cls.dir)
        cls.proxy = FrontProxy(cls.server.address, bundle, cls.dir)
        cls.addClassCleanup(cls.proxy.stop)

    def test_tls(self):
        with open(self.cert, "rb") as f:
            ca = f.read()
        with luxpose.Client(self.proxy.address, tls=ca, timeout=10) as c:
            self.assertEqual(c.health(), "SERVING")
            self.assertEqual(c.register_camera("tls-cam").id, "tls-cam")
        with luxpose.Client(self.proxy.address, tls=True, timeout=5) as untrusted:
            with self.assertRaises(luxpose.Error) as ctx:
                untrusted.health()
        self.assertEqual(ctx.exception.code(), grpc.StatusCode.UNAVAILABLE)


if __name__ == "__main__":
    unittest.main()
