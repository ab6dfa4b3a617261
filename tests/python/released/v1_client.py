"""A v1 client as one built before the contract was split would be: stubs generated from
the released single file (tests/released_proto/luxpose/v1/luxpose.proto), nothing else of
this repository. Run by released_client_test.py with only those stubs and google.rpc's
on its path; it prints one JSON object of what it saw.

  v1_client.py ADDRESS RUN_CSV
"""

import csv
import json
import sys

import grpc

from google.rpc import error_info_pb2, status_pb2
from luxpose.v1 import luxpose_pb2 as pb
from luxpose.v1 import luxpose_pb2_grpc as pb_grpc

address, run_csv = sys.argv[1], sys.argv[2]
channel = grpc.insecure_channel(address)
cal = pb_grpc.CalibrationServiceStub(channel)
models = pb_grpc.ModelServiceStub(channel)
predict = pb_grpc.PredictionServiceStub(channel)
echo = pb_grpc.DiagnosticsServiceStub(channel)
out = {"module": pb.__file__}

camera = cal.RegisterCamera(pb.RegisterCameraRequest(
    camera=pb.Camera(id="released", boundaries_lux=[165.0, 200.0])), timeout=20)
out["camera"] = camera.id
with open(run_csv, newline="") as f:
    samples = [pb.Sample(**{k: float(v) for k, v in row.items() if k != "stop"})
               for row in csv.DictReader(f)]
stream = [pb.UploadRunRequest(header=pb.RunHeader(camera_id="released"))]
stream += [pb.UploadRunRequest(samples=pb.SampleBatch(samples=samples[i:i + 16]))
           for i in range(0, len(samples), 16)]
stream.append(pb.UploadRunRequest(end=pb.RunEnd(samples_sent=len(samples))))
out["stored_samples"] = cal.UploadRun(iter(stream), timeout=20).accepted
version = models.Train(pb.TrainRequest(camera_id="released"), timeout=60)
out["version"] = version.version
out["nested_mae_mm"] = version.holdout.nested.mae_mm
out["ranges"] = len(version.ranges)
m = pb.Measurement(x_mm=-10.7, y_mm=33.3, z_mm=547.0, lux=185.0)
answer = predict.Predict(pb.PredictRequest(camera_id="released", measurement=m), timeout=20)
out["z_mm"] = answer.z_mm
out["answer_version"] = answer.version
out["echo_z_mm"] = echo.Echo(pb.PredictRequest(camera_id="x", measurement=m), timeout=20).z_mm
out["listed"] = [v.version for v in models.ListModels(
    pb.ListModelsRequest(camera_id="released"), timeout=20).versions]
try:
    far = pb.Measurement(x_mm=-10.7, y_mm=33.3, z_mm=5000.0, lux=185.0)
    predict.Predict(pb.PredictRequest(camera_id="released", measurement=far), timeout=20)
except grpc.RpcError as e:
    out["refusal_code"] = e.code().name
    details = dict(e.trailing_metadata() or ()).get("grpc-status-details-bin")
    status = status_pb2.Status.FromString(details)
    info = error_info_pb2.ErrorInfo()
    status.details[0].Unpack(info)
    out["refusal_reason"] = info.reason
print(json.dumps(out))
