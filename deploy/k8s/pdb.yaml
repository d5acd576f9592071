# Voluntary disruptions (node drains, upgrades) leave at least one replica serving.
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: uavcr-server
  labels:
    app.kubernetes.io/name: uavcr-server
spec:
  minAvailable: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: uavcr-server
