# Unit tests of alerts.yml: promtool test rules deploy/prometheus/rule_tests.yml
# Each case gives input series at a 1-minute interval and the alerts expected at a time.
rule_files:
  - alerts.yml

evaluation_interval: 1m

tests:
  # A scrape target that stops answering: pending for its first minute, then firing.
  - interval: 1m
    input_series:
      - series: 'up{job="uavcr", instance="a:9464"}'
        values: '1 1 0 0 0 0'
      - series: 'up{job="uavcr", instance="b:9464"}'
        values: '1 1 1 1 1 1'
    alert_rule_test:
      - eval_time: 2m
        alertname: UavcrTargetDown
        exp_alerts: []
      - eval_time: 4m
        alertname: UavcrTargetDown
        exp_alerts:
          - exp_labels: {severity: critical, job: uavcr, instance: "a:9464"}
            exp_annotations:
              summary: "uavcr-server a:9464 is down"
              description: "Prometheus has failed to scrape a:9464 for 1 minute: the process is gone or its metrics port is unreachable."
              runbook: "README.md#metrics-and-alerts"
      - eval_time: 4m
        alertname: UavcrNoTargets
        exp_alerts: []

  # No target at all.
  - interval: 1m
    input_series:
      - series: 'up{job="other", instance="x:1"}'
        values: '1x10'
    alert_rule_test:
      - eval_time: 3m
        alertname: UavcrNoTargets
        exp_alerts: []
      - eval_time: 6m
        alertname: UavcrNoTargets
        exp_alerts:
          - exp_labels: {severity: critical, job: uavcr}
            exp_annotations:
              summary: "No uavcr-server target is being scraped"
              description: "Service discovery finds no uavcr-server instance: every replica is gone or the scrape configuration lost them."
              runbook: "README.md#metrics-and-alerts"

  # Health NOT_SERVING while the process is scraped.
  - interval: 1m
    input_series:
      - series: 'uavcr_serving{job="uavcr", instance="a:9464"}'
        values: '1 1 0 0 0 0 1'
    alert_rule_test:
      - eval_time: 3m
        alertname: UavcrNotServing
        exp_alerts: []
      - eval_time: 5m
        alertname: UavcrNotServing
        exp_alerts:
          - exp_labels: {severity: critical, job: uavcr, instance: "a:9464"}
            exp_annotations:
              summary: "uavcr-server a:9464 reports NOT_SERVING"
              description: "The process runs but its health service has said NOT_SERVING for 2 minutes: no loadable model and fallback policy 'unavailable', or a drain that does not end."
              runbook: "README.md#metrics-and-alerts"
      - eval_time: 6m
        alertname: UavcrNotServing
        exp_alerts: []

  # 10 INTERNAL for 100 OK a minute: 1/11 = 9.1% of requests fail -> both error alerts fire.
  - interval: 1m
    input_series:
      - series: 'uavcr_requests_total{job="uavcr", instance="a:9464", method="GetAdvisories", code="OK"}'
        values: '0+100x30'
      - series: 'uavcr_requests_total{job="uavcr", instance="a:9464", method="GetAdvisories", code="INTERNAL"}'
        values: '0+10x30'
    promql_expr_test:
      - expr: uavcr:request_errors:ratio_rate5m
        eval_time: 10m
        exp_samples:
          - labels: 'uavcr:request_errors:ratio_rate5m{job="uavcr", instance="a:9464"}'
            value: 0.09090909090909091
    alert_rule_test:
      - eval_time: 4m
        alertname: UavcrHighErrorRatio
        exp_alerts: []
      - eval_time: 12m
        alertname: UavcrHighErrorRatio
        exp_alerts:
          - exp_labels: {severity: critical, job: uavcr, instance: "a:9464"}
            exp_annotations:
              summary: "uavcr-server a:9464: 9.091% of requests fail"
              description: "More than 5% of requests over 5 minutes ended with a server-side error code (INTERNAL, UNAVAILABLE, DEADLINE_EXCEEDED, ...)."
              runbook: "README.md#metrics-and-alerts"
      - eval_time: 16m
        alertname: UavcrElevatedErrorRatio
        exp_alerts:
          - exp_labels: {severity: warning, job: uavcr, instance: "a:9464"}
            exp_annotations:
              summary: "uavcr-server a:9464: 9.091% of requests fail"
              description: "More than 1% of requests over 5 minutes, for 10 minutes, ended with a server-side error code."
              runbook: "README.md#metrics-and-alerts"

  # Bad requests are the caller's: many INVALID_ARGUMENT and CANCELLED, no error alert.
  - interval: 1m
    input_series:
      - series: 'uavcr_requests_total{job="uavcr", instance="a:9464", method="GetAdvisories", code="OK"}'
        values: '0+100x30'
      - series: 'uavcr_requests_total{job="uavcr", instance="a:9464", method="GetAdvisories", code="INVALID_ARGUMENT"}'
        values: '0+50x30'
      - series: 'uavcr_requests_total{job="uavcr", instance="a:9464", method="StreamAdvisories", code="CANCELLED"}'
        values: '0+20x30'
    alert_rule_test:
      - eval_time: 20m
        alertname: UavcrHighErrorRatio
        exp_alerts: []
      - eval_time: 20m
        alertname: UavcrElevatedErrorRatio
        exp_alerts: []

  # Slow: every request lands in (0.1, 0.5] s, p99 = 0.1 + 0.99 * 0.4 = 0.496 s. Fast: in (0, 0.1].
  - interval: 1m
    input_series:
      - series: 'uavcr_request_duration_seconds_bucket{job="uavcr", instance="a:9464", method="GetAdvisories", le="0.1"}'
        values: '0x30'
      - series: 'uavcr_request_duration_seconds_bucket{job="uavcr", instance="a:9464", method="GetAdvisories", le="0.5"}'
        values: '0+60x30'
      - series: 'uavcr_request_duration_seconds_bucket{job="uavcr", instance="a:9464", method="GetAdvisories", le="+Inf"}'
        values: '0+60x30'
      - series: 'uavcr_request_duration_seconds_bucket{job="uavcr", instance="a:9464", method="DetectConflicts", le="0.1"}'
        values: '0+60x30'
      - series: 'uavcr_request_duration_seconds_bucket{job="uavcr", instance="a:9464", method="DetectConflicts", le="0.5"}'
        values: '0+60x30'
      - series: 'uavcr_request_duration_seconds_bucket{job="uavcr", instance="a:9464", method="DetectConflicts", le="+Inf"}'
        values: '0+60x30'
    promql_expr_test:
      - expr: uavcr:request_duration_seconds:p99_5m{method="GetAdvisories"}
        eval_time: 10m
        exp_samples:
          - labels: 'uavcr:request_duration_seconds:p99_5m{job="uavcr", instance="a:9464", method="GetAdvisories"}'
            value: 0.496
    alert_rule_test:
      - eval_time: 8m
        alertname: UavcrHighLatencyP99
        exp_alerts: []
      - eval_time: 16m
        alertname: UavcrHighLatencyP99
        exp_alerts:
          - exp_labels: {severity: warning, job: uavcr, instance: "a:9464", method: GetAdvisories}
            exp_annotations:
              summary: "uavcr-server a:9464 GetAdvisories p99 latency is 496ms"
              description: "The 99th percentile of GetAdvisories has been above 250 ms for 10 minutes; advisories are due every 2 s. Look at uavcr:stage_duration_seconds:p99_5m for the stage (validate, detect, policy) and at UAVs per snapshot."
              runbook: "README.md#metrics-and-alerts"

  # One refused load at 3m: fires at once, clears once it leaves the 10-minute window.
  - interval: 1m
    input_series:
      - series: 'uavcr_model_refused_loads_total{job="uavcr", instance="a:9464"}'
        values: '0 0 0 1 1 1 1 1 1 1 1 1 1 1 1 1 1 1 1 1 1 1 1 1 1'
    alert_rule_test:
      - eval_time: 2m
        alertname: UavcrModelLoadRefused
        exp_alerts: []
      - eval_time: 5m
        alertname: UavcrModelLoadRefused
        exp_alerts:
          - exp_labels: {severity: warning, job: uavcr, instance: "a:9464"}
            exp_annotations:
              summary: "uavcr-server a:9464 refused a model version"
              description: "A model version failed loading, validation or its golden cases in the last 10 minutes; the previous version keeps serving. The server log and ModelAdmin ListModels give the reason."
              runbook: "README.md#metrics-and-alerts"
      - eval_time: 20m
        alertname: UavcrModelLoadRefused
        exp_alerts: []

  # Fallback decisions on one instance, none on the other.
  - interval: 1m
    input_series:
      - series: 'uavcr_fallback_decisions_total{job="uavcr", instance="a:9464"}'
        values: '0+30x20'
      - series: 'uavcr_fallback_decisions_total{job="uavcr", instance="b:9464"}'
        values: '0x20'
    alert_rule_test:
      - eval_time: 3m
        alertname: UavcrFallbackInUse
        exp_alerts: []
      - eval_time: 10m
        alertname: UavcrFallbackInUse
        exp_alerts:
          - exp_labels: {severity: warning, job: uavcr, instance: "a:9464"}
            exp_annotations:
              summary: "uavcr-server a:9464 answers with its fallback policy"
              description: "For 5 minutes requests have been decided by the fallback policy (mvp or none) instead of a DGN model: no model is active on this instance."
              runbook: "README.md#metrics-and-alerts"

  # Two replicas on versions 1 and 2 for 30 minutes; a third replica's earlier version (gauge 0)
  # does not count.
  - interval: 1m
    input_series:
      - series: 'uavcr_model_info{job="uavcr", instance="a:9464", name="dgn", version="1"}'
        values: '1x30'
      - series: 'uavcr_model_info{job="uavcr", instance="b:9464", name="dgn", version="2"}'
        values: '1x30'
      - series: 'uavcr_model_info{job="uavcr", instance="c:9464", name="dgn", version="3"}'
        values: '0x30'
    alert_rule_test:
      - eval_time: 10m
        alertname: UavcrModelVersionSkew
        exp_alerts: []
      - eval_time: 20m
        alertname: UavcrModelVersionSkew
        exp_alerts:
          - exp_labels: {severity: warning, job: uavcr, name: dgn}
            exp_annotations:
              summary: "Replicas serve 2 different versions of model dgn"
              description: "For 15 minutes not every replica has served the same version: a rollout is stuck or a replica refused the new version (see UavcrModelLoadRefused)."
              runbook: "README.md#metrics-and-alerts"

  # All replicas on one version: no skew.
  - interval: 1m
    input_series:
      - series: 'uavcr_model_info{job="uavcr", instance="a:9464", name="dgn", version="2"}'
        values: '1x30'
      - series: 'uavcr_model_info{job="uavcr", instance="b:9464", name="dgn", version="2"}'
        values: '1x30'
    alert_rule_test:
      - eval_time: 25m
        alertname: UavcrModelVersionSkew
        exp_alerts: []

  # The model root found empty from 2m on: fires after 5 minutes of it, clears once usable.
  - interval: 1m
    input_series:
      - series: 'uavcr_model_root_usable{job="uavcr", instance="a:9464"}'
        values: '1 1 0 0 0 0 0 0 0 0 1 1 1'
    alert_rule_test:
      - eval_time: 5m
        alertname: UavcrModelRootUnusable
        exp_alerts: []
      - eval_time: 8m
        alertname: UavcrModelRootUnusable
        exp_alerts:
          - exp_labels: {severity: warning, job: uavcr, instance: "a:9464"}
            exp_annotations:
              summary: "uavcr-server a:9464 finds no model version in its model root"
              description: "For 5 minutes every poll of the model root found it missing, unreadable or without a complete version: the instance serves its active version (or the fallback policy) and cannot load a new one. The server log (event=model_root_unusable) and `uavcr-sim admin status` give the reason."
              runbook: "README.md#metrics-and-alerts"
      - eval_time: 11m
        alertname: UavcrModelRootUnusable
        exp_alerts: []

  # Three unresolvable components at 3m on one instance: fires at once, clears after 5 minutes.
  - interval: 1m
    input_series:
      - series: 'uavcr_unresolvable_components_total{job="uavcr", instance="a:9464"}'
        values: '0 0 0 3 3 3 3 3 3 3 3 3 3 3 3'
      - series: 'uavcr_unresolvable_components_total{job="uavcr", instance="b:9464"}'
        values: '0x14'
    alert_rule_test:
      - eval_time: 2m
        alertname: UavcrUnresolvableConflicts
        exp_alerts: []
      - eval_time: 4m
        alertname: UavcrUnresolvableConflicts
        exp_alerts:
          - exp_labels: {severity: warning, job: uavcr, instance: "a:9464"}
            exp_annotations:
              summary: "uavcr-server a:9464: about 3 conflict components unresolvable in 5 minutes"
              description: "The verifying shield predicted a loss of separation for every plan it examined in these conflict components: the traffic was closer or denser than the advisories could resolve at decision time. Each is a safety event for the traffic operator to review."
              runbook: "README.md#metrics-and-alerts"
      - eval_time: 14m
        alertname: UavcrUnresolvableConflicts
        exp_alerts: []
