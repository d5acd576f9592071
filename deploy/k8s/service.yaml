# gRPC keeps one HTTP/2 connection per client and multiplexes every call on it, so a
# ClusterIP Service (connection-level, L4 balancing) would pin each client to one pod.
# This Service is headless: DNS returns one A record per Ready pod and the client balances
# calls itself, e.g. target "dns:///uavcr-server.uavcr.svc.cluster.local:50051" with the
# round_robin policy (gRPC service config {"loadBalancingConfig": [{"round_robin": {}}]})
# and a max connection age on the client side or re-resolution on disconnect so new pods are
# found. Alternatively put the pods behind an L7 proxy or a service mesh (Envoy, Linkerd,
# Istio) that balances per request; then a ClusterIP Service is right.
apiVersion: v1
kind: Service
metadata:
  name: uavcr-server
  labels:
    app.kubernetes.io/name: uavcr-server
spec:
  clusterIP: None
  selector:
    app.kubernetes.io/name: uavcr-server
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      protocol: TCP
      appProtocol: grpc
---
# Metrics for a Prometheus that scrapes Services (or a ServiceMonitor) instead of pods.
apiVersion: v1
kind: Service
metadata:
  name: uavcr-server-metrics
  labels:
    app.kubernetes.io/name: uavcr-server
    app.kubernetes.io/component: metrics
spec:
  clusterIP: None
  selector:
    app.kubernetes.io/name: uavcr-server
  ports:
    - name: metrics
      port: 9464
      targetPort: metrics
      protocol: TCP
