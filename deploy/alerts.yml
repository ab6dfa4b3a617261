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
      # Drift: over the last 30 minutes' verifications (at least 10), an alias answers
      # with a mean |z error| over 1.5 times the nested MAE its version promised.
      - alert: LuxposeLiveErrorOverPromise
        expr: >
          (sum by (instance, camera, alias)
             (increase(luxpose_verification_abs_error_meters_sum[30m]))
           / sum by (instance, camera, alias)
             (increase(luxpose_verification_abs_error_meters_count[30m])))
          > 1.5 * max by (instance, camera, alias) (luxpose_verification_promised_mae_meters)
          and sum by (instance, camera, alias)
            (increase(luxpose_verification_abs_error_meters_count[30m])) >= 10
        for: 10m
        labels:
          severity: warning
        annotations:
          summary: >-
            {{ $labels.camera }} ({{ $labels.alias }}): live error over 1.5x what its
            training promised
          description: >
            The camera may have been bumped, refocused or relit since calibration. See
            luxposectl drift CAMERA; recalibrate, or promote a better version.
      # Over the last 30 minutes' verified intervals (at least 10), under 80% held the
      # true z.
      - alert: LuxposeLiveCoverageLow
        expr: >
          sum by (instance, camera, alias)
            (increase(luxpose_verification_intervals_total{held="true"}[30m]))
          / sum by (instance, camera, alias)
            (increase(luxpose_verification_intervals_total[30m])) < 0.8
          and sum by (instance, camera, alias)
            (increase(luxpose_verification_intervals_total[30m])) >= 10
        for: 10m
        labels:
          severity: warning
        annotations:
          summary: >-
            {{ $labels.camera }} ({{ $labels.alias }}): live intervals hold the truth
            less than 80% of the time
          description: >
            The intervals robots get are too narrow for the camera as it is now. See
            luxposectl drift CAMERA.
      # Over 5% of the predictions asked for lie outside the trained light.
      - alert: LuxposeOutsideTrainedLight
        expr: >
          sum by (instance)
            (rate(luxpose_prediction_rejections_total{reason="outside_lux_span"}[10m]))
          / (sum by (instance) (rate(luxpose_predictions_total[10m]))
             + sum by (instance) (rate(luxpose_prediction_rejections_total[10m])))
          > 0.05
        for: 10m
        labels:
          severity: warning
        annotations:
          summary: >-
            {{ $labels.instance }}: over 5% of predictions outside the trained light
          description: >
            The light at the cells has moved outside what the cameras were calibrated
            on. Calibrate under the light the cells have now.
      # A server on PostgreSQL whose feed of other servers' model changes has been lost
      # for 2 minutes: its versions and aliases stop following the fleet's.
      - alert: LuxposeReplicaFeedDisconnected
        expr: luxpose_replica_feed_connected == 0
        for: 2m
        labels:
          severity: critical
        annotations:
          summary: "{{ $labels.instance }}: not following the other servers' model changes"
          description: >
            Its connection to PostgreSQL for notifications is lost and it keeps
            reconnecting; until then it may serve versions other servers have moved
            away from. Check the database and the server's log.
