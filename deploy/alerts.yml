# Alert rules for luxpose-server (loaded by prometheus.yml; tested by alerts_test.yml).
groups:
  - name: luxpose
    rules:
      # A known method answers UNIMPLEMENTED only when gRPC refuses a call before it
      # reaches luxpose: a request it could not parse, or a stream the client reset
      # before sending its message. Many per second is the HTTP/2 rapid-reset attack
      # (CVE-2023-44487), which gRPC 1.51 cannot stop (docs/security.md).
      - alert: LuxposeRapidReset
        expr: >
          sum by (instance) (rate(luxpose_rpc_requests_total{code="UNIMPLEMENTED",
          method!="unknown"}[1m])) > 20
        for: 1m
        labels:
          severity: critical
        annotations:
          summary: >-
            {{ $labels.instance }}: {{ $value | humanize }} calls/s refused before
            luxpose saw them
          description: >
            Streams opened and reset at once (HTTP/2 rapid reset) or unparseable
            requests. Find the client by its connection and block it in front of the
            server; see docs/security.md.
