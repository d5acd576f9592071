# CPU is the service's bottleneck (conflict detection and the DGN forward pass per request).
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: uavcr-server
  labels:
    app.kubernetes.io/name: uavcr-server
spec:
  scaleTargetRef:
    apiVersion: apps/v1
    kind: Deployment
    name: uavcr-server
  minReplicas: 2
  maxReplicas: 10
  metrics:
    - type: Resource
      resource:
        name: cpu
        target:
          type: Utilization
          averageUtilization: 70
  behavior:
    scaleUp:
      stabilizationWindowSeconds: 30
      policies:
        - type: Pods
          value: 2
          periodSeconds: 30
    scaleDown:
      # Slowly: a removed pod drains its clients' connections, which then reconnect.
      stabilizationWindowSeconds: 300
      policies:
        - type: Pods
          value: 1
          periodSeconds: 60
