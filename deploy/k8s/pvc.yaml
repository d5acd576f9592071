# The model root shared by every replica. Every pod mounts it read-only and polls it: a
# version renamed into place is loaded, checked and hot-swapped by each replica on its own.
# Needs a storage class with ReadWriteMany (NFS, CephFS, a cloud file store) so a publishing
# job can write while the replicas read; see the README (Operations) for a single-writer setup.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: uavcr-models
  labels:
    app.kubernetes.io/name: uavcr-server
    app.kubernetes.io/component: models
spec:
  accessModes:
    - ReadWriteMany
  resources:
    requests:
      storage: 1Gi
