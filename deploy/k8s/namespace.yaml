apiVersion: v1
kind: Namespace
metadata:
  name: uavcr
  labels:
    app.kubernetes.io/part-of: uavcr
    # The pods run as non-root with a read-only root file system and no capabilities.
    pod-security.kubernetes.io/enforce: restricted
