# A helper pod that mounts the shared model root read-write, for publishing (or retiring)
# model versions by hand. Not part of kustomization.yaml: start it when needed, delete it
# after. See the README (Operations) ("Rolling out a new model version").
#   kubectl -n uavcr apply -f deploy/k8s/model-publisher.yaml
#   kubectl -n uavcr cp ./dgn/9 uavcr-model-publisher:/models/dgn/.incoming-9
#   kubectl -n uavcr exec uavcr-model-publisher -- mv -T /models/dgn/.incoming-9 /models/dgn/9
#   kubectl -n uavcr delete pod uavcr-model-publisher
apiVersion: v1
kind: Pod
metadata:
  name: uavcr-model-publisher
  labels:
    app.kubernetes.io/name: uavcr-model-publisher
    app.kubernetes.io/part-of: uavcr
spec:
  restartPolicy: Never
  automountServiceAccountToken: false
  securityContext:
    runAsNonRoot: true
    runAsUser: 10001
    runAsGroup: 10001
    fsGroup: 10001
    seccompProfile:
      type: RuntimeDefault
  containers:
    - name: publisher
      image: uavcr-server:latest
      imagePullPolicy: IfNotPresent
      command: ["/bin/sleep", "3600"]
      resources:
        requests:
          cpu: 10m
          memory: 16Mi
        limits:
          cpu: 200m
          memory: 64Mi
      securityContext:
        allowPrivilegeEscalation: false
        readOnlyRootFilesystem: true
        capabilities:
          drop: ["ALL"]
      volumeMounts:
        - name: models
          mountPath: /models
  volumes:
    - name: models
      persistentVolumeClaim:
        claimName: uavcr-models
