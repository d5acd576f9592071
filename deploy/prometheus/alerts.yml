# Recording and alerting rules for uavcr-server (metric names: server/metrics.h and
# README.md, Operations). Checked with `promtool check rules` and unit-tested with
# `promtool test rules rule_tests.yml` (deploy/hardening.sh runs both).
#
# Errors are the codes that mean the service failed the caller; codes that answer a bad
# request (INVALID_ARGUMENT, RESOURCE_EXHAUSTED for an oversize snapshot, CANCELLED by the
# client, ...) are the caller's and do not count.
groups:
  - name: uavcr.recording
    rules:
      - record: uavcr:requests:rate5m
        expr: sum by (job, instance, method, code) (rate(uavcr_requests_total[5m]))
      - record: uavcr:request_errors:ratio_rate5m
        expr: |
          sum by (job, instance) (rate(uavcr_requests_total{code=~"UNKNOWN|INTERNAL|UNAVAILABLE|DATA_LOSS|DEADLINE_EXCEEDED|UNIMPLEMENTED"}[5m]))
            /
          sum by (job, instance) (rate(uavcr_requests_total[5m]))
      - record: uavcr:request_duration_seconds:p99_5m
        expr: histogram_quantile(0.99, sum by (job, instance, method, le) (rate(uavcr_request_duration_seconds_bucket[5m])))
      - record: uavcr:stage_duration_seconds:p99_5m
        expr: histogram_quantile(0.99, sum by (job, instance, stage, le) (rate(uavcr_stage_duration_seconds_bucket[5m])))

  - name: uavcr.alerts
    rules:
      - alert: UavcrTargetDown
        expr: up{job="uavcr"} == 0
        for: 1m
        labels:
          severity: critical
        annotations:
          summary: "uavcr-server {{ $labels.instance }} is down"
          description: "Prometheus has failed to scrape {{ $labels.instance }} for 1 minute: the process is gone or its metrics port is unreachable."
          runbook: "README.md#metrics-and-alerts"

      - alert: UavcrNoTargets
        expr: absent(up{job="uavcr"})
        for: 5m
        labels:
          severity: critical
        annotations:
          summary: "No uavcr-server target is being scraped"
          description: "Service discovery finds no uavcr-server instance: every replica is gone or the scrape configuration lost them."
          runbook: "README.md#metrics-and-alerts"

      - alert: UavcrNotServing
        expr: uavcr_serving == 0
        for: 2m
        labels:
          severity: critical
        annotations:
          summary: "uavcr-server {{ $labels.instance }} reports NOT_SERVING"
          description: "The process runs but its health service has said NOT_SERVING for 2 minutes: no loadable model and fallback policy 'unavailable', or a drain that does not end."
          runbook: "README.md#metrics-and-alerts"

      - alert: UavcrHighErrorRatio
        expr: uavcr:request_errors:ratio_rate5m > 0.05
        for: 5m
        labels:
          severity: critical
        annotations:
          summary: "uavcr-server {{ $labels.instance }}: {{ $value | humanizePercentage }} of requests fail"
          description: "More than 5% of requests over 5 minutes ended with a server-side error code (INTERNAL, UNAVAILABLE, DEADLINE_EXCEEDED, ...)."
          runbook: "README.md#metrics-and-alerts"

      - alert: UavcrElevatedErrorRatio
        expr: uavcr:request_errors:ratio_rate5m > 0.01
        for: 10m
        labels:
          severity: warning
        annotations:
          summary: "uavcr-server {{ $labels.instance }}: {{ $value | humanizePercentage }} of requests fail"
          description: "More than 1% of requests over 5 minutes, for 10 minutes, ended with a server-side error code."
          runbook: "README.md#metrics-and-alerts"

      - alert: UavcrHighLatencyP99
        expr: uavcr:request_duration_seconds:p99_5m > 0.25
        for: 10m
        labels:
          severity: warning
        annotations:
          summary: "uavcr-server {{ $labels.instance }} {{ $labels.method }} p99 latency is {{ $value | humanizeDuration }}"
          description: "The 99th percentile of {{ $labels.method }} has been above 250 ms for 10 minutes; advisories are due every 2 s. Look at uavcr:stage_duration_seconds:p99_5m for the stage (validate, detect, policy) and at UAVs per snapshot."
          runbook: "README.md#metrics-and-alerts"

      - alert: UavcrModelLoadRefused
        expr: increase(uavcr_model_refused_loads_total[10m]) > 0
        labels:
          severity: warning
        annotations:
          summary: "uavcr-server {{ $labels.instance }} refused a model version"
          description: "A model version failed loading, validation or its golden cases in the last 10 minutes; the previous version keeps serving. The server log and ModelAdmin ListModels give the reason."
          runbook: "README.md#metrics-and-alerts"

      - alert: UavcrFallbackInUse
        expr: sum by (job, instance) (rate(uavcr_fallback_decisions_total[5m])) > 0
        for: 5m
        labels:
          severity: warning
        annotations:
          summary: "uavcr-server {{ $labels.instance }} answers with its fallback policy"
          description: "For 5 minutes requests have been decided by the fallback policy (mvp or none) instead of a DGN model: no model is active on this instance."
          runbook: "README.md#metrics-and-alerts"

      - alert: UavcrModelVersionSkew
        expr: count by (job, name) (count by (job, name, version) (uavcr_model_info == 1)) > 1
        for: 15m
        labels:
          severity: warning
        annotations:
          summary: "Replicas serve {{ $value }} different versions of model {{ $labels.name }}"
          description: "For 15 minutes not every replica has served the same version: a rollout is stuck or a replica refused the new version (see UavcrModelLoadRefused)."
          runbook: "README.md#metrics-and-alerts"

      - alert: UavcrModelRootUnusable
        expr: uavcr_model_root_usable == 0
        for: 5m
        labels:
          severity: warning
        annotations:
          summary: "uavcr-server {{ $labels.instance }} finds no model version in its model root"
          description: "For 5 minutes every poll of the model root found it missing, unreadable or without a complete version: the instance serves its active version (or the fallback policy) and cannot load a new one. The server log (event=model_root_unusable) and `uavcr-sim admin status` give the reason."
          runbook: "README.md#metrics-and-alerts"

      - alert: UavcrUnresolvableConflicts
        expr: sum by (job, instance) (increase(uavcr_unresolvable_components_total[5m])) > 0
        labels:
          severity: warning
        annotations:
          summary: "uavcr-server {{ $labels.instance }}: about {{ $value | printf \"%.0f\" }} conflict components unresolvable in 5 minutes"
          description: "The verifying shield predicted a loss of separation for every plan it examined in these conflict components: the traffic was closer or denser than the advisories could resolve at decision time. Each is a safety event for the traffic operator to review."
          runbook: "README.md#metrics-and-alerts"
