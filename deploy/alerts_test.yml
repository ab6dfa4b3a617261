# promtool test rules deploy/alerts_test.yml
rule_files:
  - alerts.yml
evaluation_interval: 15s
tests:
  # 3,000 reset streams a minute (50/s) for 3 minutes: the alert fires after its 1m.
  - interval: 15s
    input_series:
      - series: >-
          luxpose_rpc_requests_total{instance="a:9464", code="UNIMPLEMENTED",
          method="luxpose.v1.PredictionService/Predict"}
        values: "0+750x12"
      # A client calling unknown paths is not an attack on luxpose.
      - series: >-
          luxpose_rpc_requests_total{instance="b:9464", code="UNIMPLEMENTED",
          method="unknown"}
        values: "0+750x12"
      # Ordinary traffic: OK answers.
      - series: >-
          luxpose_rpc_requests_total{instance="b:9464", code="OK",
          method="luxpose.v1.PredictionService/Predict"}
        values: "0+7500x12"
    alert_rule_test:
      - eval_time: 30s
        alertname: LuxposeRapidReset
        exp_alerts: []
      - eval_time: 3m
        alertname: LuxposeRapidReset
        exp_alerts:
          - exp_labels:
              severity: critical
              instance: a:9464
            exp_annotations:
              summary: "a:9464: 50 calls/s refused before luxpose saw them"
              description: >
                Streams opened and reset at once (HTTP/2 rapid reset) or unparseable
                requests. Find the client by its connection and block it in front of the
                server; see docs/security.md.
