"""The v1 contract under two names: `pb`, every message and enum of luxpose.v1, and
`pb_grpc`, the stubs of its services.

proto/luxpose/v1/ holds one file per concept and one per service, so the generated
stubs are one module each (luxpose.v1.camera_pb2, luxpose.v1.prediction_service_pb2_grpc,
...). Code that wants one namespace, as the single file gave, imports these two; every
generated module of luxpose.v1 is gathered, so a new file needs no change here.
"""

import importlib
import pkgutil
import types

from . import v1


def _gather(suffix):
    names = {}
    for info in sorted(pkgutil.iter_modules(v1.__path__), key=lambda i: i.name):
        if not info.name.endswith(suffix):
            continue
        module = importlib.import_module(f"{v1.__name__}.{info.name}")
        names.update({k: v for k, v in vars(module).items()
                      if not k.startswith("_") and k != "DESCRIPTOR"
                      and not isinstance(v, types.ModuleType)})
    return types.SimpleNamespace(**names)


pb = _gather("_pb2")
pb_grpc = _gather("_pb2_grpc")
