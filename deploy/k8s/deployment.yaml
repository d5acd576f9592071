# uavcr-server replicas. Stateless: scaling out is more replicas (hpa.yaml).
#
# Settings come from the ConfigMap made of server.env. Shutdown: on SIGTERM the server turns
# its health to NOT_SERVING, finishes in-flight requests within UAVCR_DRAIN_DEADLINE (20 s)
# and exits 0. The preStop sleep first gives the endpoints
# controller and the clients' DNS re-resolution time to stop sending new calls here;
# 5 s + 20 s stays well inside terminationGracePeriodSeconds (45 s).
apiVersion: apps/v1
kind: Deployment
metadata:
  name: uavcr-server
  labels:
    app.kubernetes.io/name: uavcr-server
    app.kubernetes.io/component: server
spec:
  replicas: 2
  revisionHistoryLimit: 5
  selector:
    matchLabels:
      app.kubernetes.io/name: uavcr-server
  strategy:
    type: RollingUpdate
    rollingUpdate:
      # Never below the desired count: a new pod must be Ready (model loaded and warmed)
      # before an old one is stopped.
      maxUnavailable: 0
      maxSurge: 1
  template:
    metadata:
      labels:
        app.kubernetes.io/name: uavcr-server
        app.kubernetes.io/component: server
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "9464"
        prometheus.io/path: /metrics
    spec:
      terminationGracePeriodSeconds: 45
      automountServiceAccountToken: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      topologySpreadConstraints:
        - maxSkew: 1
          topologyKey: kubernetes.io/hostname
          whenUnsatisfiable: ScheduleAnyway
          labelSelector:
            matchLabels:
              app.kubernetes.io/name: uavcr-server
      initContainers:
        # First start on an empty model root: copy the models bundled in the image into it.
        # Each version is built in a sibling directory whose name is not an integer and
        # renamed into place (the server counts a version only then). A model once seeded is
        # marked and never seeded again, so versions an operator retired stay retired.
        - name: seed-models
          image: uavcr-server:latest
          imagePullPolicy: IfNotPresent
          command:
            - /bin/sh
            - -ec
            - |
              for model in /models/*/; do
                [ -d "$model" ] || continue
                name=$(basename "$model")
                [ -e "/shared/$name/.seeded" ] && continue
                mkdir -p "/shared/$name"
                for version in "$model"*/; do
                  [ -d "$version" ] || continue
                  v=$(basename "$version")
                  [ -e "/shared/$name/$v" ] && continue
                  tmp="/shared/$name/.seed-$v-${HOSTNAME:-seed}"
                  cp -R "$version" "$tmp"
                  mv -T "$tmp" "/shared/$name/$v" || rm -rf "$tmp"
                  echo "seeded $name/$v from the image"
                done
                touch "/shared/$name/.seeded"
              done
          resources:
            requests:
              cpu: 50m
              memory: 32Mi
            limits:
              cpu: 500m
              memory: 64Mi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: models
              mountPath: /shared
      containers:
        - name: uavcr-server
          image: uavcr-server:latest
          imagePullPolicy: IfNotPresent
          envFrom:
            - configMapRef:
                name: uavcr-server-config
          ports:
            - name: grpc
              containerPort: 50051
              protocol: TCP
            - name: metrics
              containerPort: 9464
              protocol: TCP
          # Native gRPC probes (grpc.health.v1.Health, overall service ""). SERVING only once a
          # model or the fallback is ready, NOT_SERVING while draining.
          startupProbe:
            grpc:
              port: 50051
            periodSeconds: 2
            failureThreshold: 60
          readinessProbe:
            grpc:
              port: 50051
            periodSeconds: 5
            timeoutSeconds: 2
            failureThreshold: 2
          livenessProbe:
            grpc:
              port: 50051
            periodSeconds: 10
            timeoutSeconds: 3
            # A minute of NOT_SERVING (or no answer) restarts the container.
            failureThreshold: 6
          lifecycle:
            preStop:
              exec:
                command: ["/bin/sleep", "5"]
          resources:
            requests:
              cpu: 500m
              memory: 256Mi
            limits:
              cpu: "2"
              memory: 1Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: models
              mountPath: /models
              readOnly: true
      volumes:
        - name: models
          persistentVolumeClaim:
            claimName: uavcr-models
