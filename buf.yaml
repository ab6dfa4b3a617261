version: v2
modules:
  - path: proto
lint:
  use:
    - STANDARD
  ignore:
    - proto/google
    - proto/grpc
breaking:
  use:
    - PACKAGE
  ignore:
    - proto/google
    - proto/grpc
