apiVersion: apps/v1
kind: Deployment
metadata:
  name: mspddp-planner
  annotations:
    # Longest solve the service is sized for (clients' deadline cap); scripts/check_deploy.py requires
    # terminationGracePeriodSeconds > preStop sleep + MSPDDP_GRACE_S (drain) + this.
    planner.mspddp.io/max-solve-seconds: "30"
spec:
  replicas: 2
  revisionHistoryLimit: 3
  strategy:
    type: RollingUpdate
    rollingUpdate:
      maxUnavailable: 0
      maxSurge: 1
  selector:
    matchLabels:
      app.kubernetes.io/component: server
  template:
    metadata:
      labels:
        app.kubernetes.io/component: server
      annotations:
        # Prometheus' kubernetes_sd "pod" role convention; servicemonitor.yaml is the
        # prometheus-operator alternative.
        prometheus.io/scrape: "true"
        prometheus.io/port: "9090"
        prometheus.io/path: /metrics
    spec:
      # > preStop (5) + drain grace (30) + longest solve (30): the kubelet never SIGKILLs a running solve.
      terminationGracePeriodSeconds: 75
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        # The TLS Secret's files are group 10001 (defaultMode 0440): readable by the server only.
        fsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      # Replicas on different nodes (a node's loss takes one replica), spread over zones where
      # there are any. pod-template-hash: during a rollout, new pods spread among themselves.
      topologySpreadConstraints:
        - maxSkew: 1
          topologyKey: kubernetes.io/hostname
          whenUnsatisfiable: DoNotSchedule
          labelSelector:
            matchLabels:
              app.kubernetes.io/component: server
          matchLabelKeys: ["pod-template-hash"]
        - maxSkew: 1
          topologyKey: topology.kubernetes.io/zone
          whenUnsatisfiable: ScheduleAnyway
          labelSelector:
            matchLabels:
              app.kubernetes.io/component: server
          matchLabelKeys: ["pod-template-hash"]
      containers:
        - name: planner
          image: mspddp-planner
          imagePullPolicy: IfNotPresent
          ports:
            - name: grpc
              containerPort: 50051
              protocol: TCP
            - name: health
              containerPort: 8081
              protocol: TCP
            - name: metrics
              containerPort: 9090
              protocol: TCP
          env:
            # The probes and Prometheus dial the pod IP, so bind every interface.
            - name: MSPDDP_LISTEN
              value: "0.0.0.0:50051"
            # Mutual TLS on the service port, from the Secret mounted below (deploy/README.md):
            # only clients with a certificate signed by ca.crt get a connection.
            - name: MSPDDP_TLS_CERT
              value: /etc/mspddp/tls/tls.crt
            - name: MSPDDP_TLS_KEY
              value: /etc/mspddp/tls/tls.key
            - name: MSPDDP_TLS_CLIENT_CA
              value: /etc/mspddp/tls/ca.crt
            # Plaintext grpc.health.v1 only, for the kubelet's gRPC probes (they cannot do TLS).
            # Not in the Service: reachable on the pod IP only.
            - name: MSPDDP_HEALTH_LISTEN
              value: "0.0.0.0:8081"
            # Prometheus pull endpoint (GET /metrics), scraped per pod (annotations above).
            - name: MSPDDP_METRICS_LISTEN
              value: "0.0.0.0:9090"
            # One JSON object a line, for the cluster's log pipeline.
            - name: MSPDDP_LOG_FORMAT
              value: json
            # GetServerInfo and the logs name the pod.
            - name: MSPDDP_INSTANCE_ID
              valueFrom:
                fieldRef:
                  fieldPath: metadata.name
            # Match the CPU limit: one solver worker per core (0 would count the node's cores).
            - name: MSPDDP_WORKERS
              value: "2"
            - name: MSPDDP_MAX_QUEUE
              value: "64"
            # Memory budget from the container's limit (512Mi): a solve takes about 0.32 KiB per step
            # (docs/security.md), so 2 workers x 600 000 steps is about 370 MiB at worst. The
            # server's default (2 000 000 steps, ~650 MB a worker) would be OOM-killed here.
            # scripts/check_deploy.py checks workers x max_total_steps against limits.memory.
            - name: MSPDDP_MAX_TOTAL_STEPS
              value: "600000"
            # The server-wide memory budget (--memory_budget_mb): the entrypoint takes half of the
            # container's limit, so that calls beyond it are refused RESOURCE_EXHAUSTED instead of
            # the pod being OOM-killed.
            - name: MSPDDP_MEMORY_LIMIT_MB
              valueFrom:
                resourceFieldRef:
                  containerName: planner
                  resource: limits.memory
                  divisor: 1Mi
            - name: MSPDDP_GRACE_S
              value: "30"
            # Connections are closed after this age so clients re-resolve the headless Service and new
            # pods (scale-up, rollout) get traffic; long-lived HTTP/2 connections would pin to old pods.
            - name: MSPDDP_MAX_CONNECTION_AGE_S
              value: "300"
            # One connection holds at most this many calls at once (docs/security.md row 6): with
            # 2 workers and a queue of 64, more would only wait in the queue or be refused.
            - name: MSPDDP_MAX_CONCURRENT_STREAMS
              value: "32"
            # When gRPC stops accepting connections (it never retries after running out of file
            # descriptors), the server drains and exits 3 within about this long, and the kubelet
            # restarts the container (docs/security.md row 5).
            - name: MSPDDP_ACCEPT_CHECK_S
              value: "10"
          volumeMounts:
            - name: tls
              mountPath: /etc/mspddp/tls
              readOnly: true
          resources:
            requests:
              cpu: "1"
              memory: 256Mi
            limits:
              cpu: "2"
              memory: 512Mi
          # Native gRPC probes (Kubernetes >= 1.27) against grpc.health.v1 on the plaintext health
          # port: NOT_SERVING while starting and draining, like the service port's health service.
          startupProbe:
            grpc:
              port: 8081
            periodSeconds: 2
            failureThreshold: 30
          readinessProbe:
            grpc:
              port: 8081
            periodSeconds: 5
            timeoutSeconds: 2
            failureThreshold: 2
          livenessProbe:
            grpc:
              port: 8081
            periodSeconds: 10
            timeoutSeconds: 3
            failureThreshold: 3
          lifecycle:
            preStop:
              # Give endpoint/DNS removal time to propagate before the server starts draining.
              exec:
                command: ["sleep", "5"]
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
      volumes:
        # Created by the operator before the first apply (deploy/README.md): kubectl create secret
        # generic mspddp-planner-tls --from-file=tls.crt=... --from-file=tls.key=... --from-file=ca.crt=...
        # The pods wait in ContainerCreating until it exists.
        - name: tls
          secret:
            secretName: mspddp-planner-tls
            defaultMode: 0440
            items:
              - key: tls.crt
                path: tls.crt
              - key: tls.key
                path: tls.key
              - key: ca.crt
                path: ca.crt
