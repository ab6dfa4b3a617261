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
  # A drifted camera: one verification a minute, each 6 mm off where its version
  # promised 3 mm; a healthy one 3 mm off. Only the drifted one fires, once 10 are in and
  # the 10 minutes have passed.
  - interval: 1m
    input_series:
      - series: >-
          luxpose_verification_abs_error_meters_sum{instance="a:9464", camera="cam-1",
          alias="production"}
        values: "0+0.006x60"
      - series: >-
          luxpose_verification_abs_error_meters_count{instance="a:9464", camera="cam-1",
          alias="production"}
        values: "0+1x60"
      - series: >-
          luxpose_verification_promised_mae_meters{instance="a:9464", camera="cam-1",
          alias="production"}
        values: "0.003x60"
      - series: >-
          luxpose_verification_abs_error_meters_sum{instance="a:9464", camera="cam-2",
          alias="production"}
        values: "0+0.003x60"
      - series: >-
          luxpose_verification_abs_error_meters_count{instance="a:9464", camera="cam-2",
          alias="production"}
        values: "0+1x60"
      - series: >-
          luxpose_verification_promised_mae_meters{instance="a:9464", camera="cam-2",
          alias="production"}
        values: "0.003x60"
      # cam-1's intervals hold 1 in 2, cam-2's every time.
      - series: >-
          luxpose_verification_intervals_total{instance="a:9464", camera="cam-1",
          alias="production", held="true"}
        values: "0+1x60"
      - series: >-
          luxpose_verification_intervals_total{instance="a:9464", camera="cam-1",
          alias="production", held="false"}
        values: "0+1x60"
      - series: >-
          luxpose_verification_intervals_total{instance="a:9464", camera="cam-2",
          alias="production", held="true"}
        values: "0+2x60"
      # 10% of the predictions asked for lie outside the trained lux.
      - series: luxpose_predictions_total{instance="a:9464", camera="cam-1", range="0"}
        values: "0+900x60"
      - series: >-
          luxpose_prediction_rejections_total{instance="a:9464",
          reason="outside_lux_span"}
        values: "0+100x60"
    alert_rule_test:
      - eval_time: 5m
        alertname: LuxposeLiveErrorOverPromise
        exp_alerts: []
      - eval_time: 40m
        alertname: LuxposeLiveErrorOverPromise
        exp_alerts:
          - exp_labels:
              severity: warning
              instance: a:9464
              camera: cam-1
              alias: production
            exp_annotations:
              summary: "cam-1 (production): live error over 1.5x what its training promised"
              description: >
                The camera may have been bumped, refocused or relit since calibration. See
                luxposectl drift CAMERA; recalibrate, or promote a better version.
      - eval_time: 40m
        alertname: LuxposeLiveCoverageLow
        exp_alerts:
          - exp_labels:
              severity: warning
              instance: a:9464
              camera: cam-1
              alias: production
            exp_annotations:
              summary: "cam-1 (production): live intervals hold the truth less than 80% of the time"
              description: >
                The intervals robots get are too narrow for the camera as it is now. See
                luxposectl drift CAMERA.
      - eval_time: 40m
        alertname: LuxposeOutsideTrainedLight
        exp_alerts:
          - exp_labels:
              severity: warning
              instance: a:9464
            exp_annotations:
              summary: "a:9464: over 5% of predictions outside the trained light"
              description: >
                The light at the cells has moved outside what the cameras were calibrated
                on. Calibrate under the light the cells have now.
  # Replica b loses its feed for 3 minutes and a for 1: only b fires, after its 2m.
  - interval: 30s
    input_series:
      - series: 'luxpose_replica_feed_connected{instance="a:9464"}'
        values: "1 1 0 0 1 1 1 1 1 1"
      - series: 'luxpose_replica_feed_connected{instance="b:9464"}'
        values: "1 1 0 0 0 0 0 0 0 1"
    alert_rule_test:
      - eval_time: 90s
        alertname: LuxposeReplicaFeedDisconnected
        exp_alerts: []
      - eval_time: 4m
        alertname: LuxposeReplicaFeedDisconnected
        exp_alerts:
          - exp_labels:
              severity: critical
              instance: b:9464
            exp_annotations:
              summary: "b:9464: not following the other servers' model changes"
              description: >
                Its connection to PostgreSQL for notifications is lost and it keeps
                reconnecting; until then it may serve versions other servers have moved
                away from. Check the database and the server's log.
