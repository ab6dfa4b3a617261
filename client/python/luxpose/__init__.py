"""luxpose: the Python client of the luxpose service (light-aware corrected
fiducial-marker positions).

    import luxpose
    with luxpose.Client("127.0.0.1:50051") as c:
        try:
            p = c.predict("acteck-cw760", x_mm=-10.7, y_mm=33.3, z_mm=547.0, lux=185.0)
            print(p.z_mm, p.z_lo_mm, p.z_hi_mm, p.version)
        except luxpose.Refused as r:        # outside what the version was trained on
            print(r.reason, r.axis, r.value, r.domain)

- Client (client.py): predict, predict_stream, predict_batch, predict_frame,
  register_camera, upload_csv, upload_frames, train, activate, health.
- Error and Refused (errors.py): every failure raises Error, a grpc.RpcError; a
  refusal of a measurement raises Refused, its subclass, with the server's reason,
  axis, value and accepted domain. LuxposeError is another name for Error.
- Prediction, FrameAnswer (answers.py): answers as frozen dataclasses, with the raw
  proto as .proto.
- read_run_csv, read_frame_manifest (files.py): the files an operator uploads.
- luxpose.v1: the generated protobuf and gRPC stubs, one module per file of
  proto/luxpose/v1 (camera_pb2, prediction_service_pb2_grpc, ...); luxpose.wire gathers
  them as `pb` (every message and enum) and `pb_grpc` (every service's stub).

Everything here may be used from several threads; see each module.
"""

from .answers import FrameAnswer, Marker, Prediction, RobotPosition
from .client import Client
from .errors import DOMAIN, REFUSAL_REASONS, Error, Refused
from .files import FrameStop, read_frame_manifest, read_run_csv

__version__ = "0.1.0"
LuxposeError = Error
Answer = Prediction

__all__ = ["Client", "Error", "LuxposeError", "Refused", "REFUSAL_REASONS", "DOMAIN",
           "Prediction", "Answer", "RobotPosition", "FrameAnswer", "Marker",
           "FrameStop", "read_run_csv", "read_frame_manifest", "__version__"]
