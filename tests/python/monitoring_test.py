"""Live verification as a client author sees it: MonitoringService.Verify answers with
every aliased version and stores the verification; Drift reports each version's live
error against the nested MAE its training promised. Bad input is refused with the right
code, a short message, and nothing stored."""

import math

import grpc

from support import (ClientTestCase, acteck_samples, ctl_json, pb, upload_messages)

CAMERA = "acteck-cw760"
Code = grpc.StatusCode


class MonitoringContractTest(ClientTestCase):

    @classmethod
    def setUpClass(cls):
        cls.start_server()
        cls.register(CAMERA, boundaries_lux=[165.0, 200.0])
        cls.upload(upload_messages(CAMERA, acteck_samples()))
        cls.first = cls.models.Train(pb.TrainRequest(camera_id=CAMERA), timeout=60)
        cls.second = cls.models.Train(
            pb.TrainRequest(camera_id=CAMERA, method="simple"), timeout=60)
        cls.models.ActivateModel(pb.ActivateModelRequest(
            camera_id=CAMERA, version=cls.second.version, alias="shadow"), timeout=20)

    def verify_req(self, sample, offset=0.0, **kwargs):
        return pb.VerifyRequest(camera_id=CAMERA, measurement=pb.Measurement(
            x_mm=sample.measured_x_mm, y_mm=sample.measured_y_mm,
            z_mm=sample.measured_z_mm, lux=sample.lux),
            true_z_mm=sample.true_z_mm + offset, **kwargs)

    def test_every_alias_answers_and_drift_counts_it(self):
        samples = acteck_samples()
        before = self.monitoring.Drift(pb.DriftRequest(camera_id=CAMERA), timeout=20)
        errors = []
        for s in samples[::5]:
            r = self.monitoring.Verify(self.verify_req(s, offset=20.0), timeout=20)
            self.assertGreater(r.verification_id, 0)
            by_alias = {a.alias: a for a in r.answers}
            self.assertEqual(set(by_alias), {"production", "shadow"})
            self.assertEqual(by_alias["shadow"].version, self.second.version)
            p = by_alias["production"]
            self.assertTrue(p.answered, p.refusal)
            self.assertAlmostEqual(p.z_error_mm, p.prediction.z_mm - (s.true_z_mm + 20))
            self.assertFalse(p.HasField("x_error_mm"))
            errors.append(abs(p.z_error_mm))
        after = self.monitoring.Drift(pb.DriftRequest(camera_id=CAMERA), timeout=20)
        self.assertEqual(after.verifications - before.verifications, len(errors))
        production = next(v for v in after.versions if v.version == self.first.version)
        self.assertEqual(production.alias, "production")
        self.assertGreater(production.live_to_nested, 1.5)
        self.assertTrue(math.isfinite(production.live_coverage))
        # luxposectl reads the same drift.
        doc = ctl_json(self.server.address, "drift", CAMERA)
        self.assertEqual(doc["verifications"], after.verifications)
        self.assertAlmostEqual(doc["versions"][0]["live_mae_mm"],
                               after.versions[0].live_mae_mm)

    def test_bad_verifications_store_nothing(self):
        s = acteck_samples()[0]
        long_id = "c" * 300
        cases = [
            (Code.INVALID_ARGUMENT, pb.VerifyRequest(camera_id=CAMERA, measurement=pb.Measurement(
                x_mm=1, y_mm=1, z_mm=500, lux=200), true_z_mm=math.nan), ["finite"]),
            (Code.INVALID_ARGUMENT, self.verify_req(s, confidence=1.5), ["(0, 1)"]),
            (Code.INVALID_ARGUMENT, pb.VerifyRequest(camera_id=CAMERA, measurement=pb.Measurement(
                x_mm=1, y_mm=1, z_mm=-500, lux=200), true_z_mm=480), ["z"]),
            (Code.INVALID_ARGUMENT, pb.VerifyRequest(camera_id=long_id, true_z_mm=480,
                                                     measurement=pb.Measurement(
                                                         x_mm=1, y_mm=1, z_mm=500,
                                                         lux=200)), []),
            (Code.NOT_FOUND, pb.VerifyRequest(camera_id="nope", true_z_mm=480,
                                              measurement=pb.Measurement(
                                                  x_mm=1, y_mm=1, z_mm=500, lux=200)),
             ["nope"]),
        ]
        for code, req, fragments in cases:
            with self.subTest(code=code.name, fragments=fragments):
                with self.assertNothingStored():
                    self.assertRpcError(code, self.monitoring.Verify, req,
                                        forbidden=(long_id,), fragments=fragments)
        self.assertRpcError(Code.NOT_FOUND, self.monitoring.Drift,
                            pb.DriftRequest(camera_id="nope"), fragments=["nope"])
        self.assertRpcError(Code.INVALID_ARGUMENT, self.monitoring.Drift,
                            pb.DriftRequest(camera_id=CAMERA, since_unix=-1),
                            fragments=["since"])
        self.assertRpcError(Code.INVALID_ARGUMENT, self.monitoring.Drift,
                            pb.DriftRequest(camera_id=CAMERA, since_unix=2**62),
                            fragments=["since_unix", "year 10000"])

    def test_compare_pairs_shadow_with_production(self):
        for s in acteck_samples()[::4]:
            self.monitoring.Verify(self.verify_req(s), timeout=20)
        c = self.monitoring.Compare(pb.CompareRequest(camera_id=CAMERA), timeout=20)
        self.assertEqual(c.baseline.alias, "production")
        self.assertEqual(c.candidate.version, self.second.version)
        self.assertGreaterEqual(c.pairs, 3)
        self.assertAlmostEqual(c.mean_difference_mm,
                               c.candidate.mae_mm - c.baseline.mae_mm, places=9)
        self.assertLessEqual(c.difference_lo_mm, c.difference_hi_mm)
        self.assertNotEqual(c.verdict, pb.COMPARE_VERDICT_UNSPECIFIED)
        self.assertRpcError(Code.FAILED_PRECONDITION, self.monitoring.Compare,
                            pb.CompareRequest(camera_id=CAMERA, alias="canary"),
                            fragments=["canary", "points at no version"])
        self.assertRpcError(Code.INVALID_ARGUMENT, self.monitoring.Compare,
                            pb.CompareRequest(camera_id=CAMERA, alias="bad alias!"),
                            fragments=["alias"])
