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
    spec:
      # > preStop (5) + drain grace (30) + longest solve (30): the kubelet never SIGKILLs a running solve.
      terminationGracePeriodSeconds: 75
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: planner
          image: mspddp-planner
          imagePullPolicy: IfNotPresent
          ports:
            - name: grpc
              containerPort: 50051
              protocol: TCP
          env:
            # The probes dial the pod IP, so bind every interface.
            - name: MSPDDP_LISTEN
              value: "0.0.0.0:50051"
            # Match the CPU limit: one solver worker per core.
            - name: MSPDDP_WORKERS
              value: "2"
            - name: MSPDDP_MAX_QUEUE
              value: "64"
            - name: MSPDDP_GRACE_S
              value: "30"
            # Connections are closed after this age so clients re-resolve the headless Service and new
            # pods (scale-up, rollout) get traffic; long-lived HTTP/2 connections would pin to old pods.
            - name: MSPDDP_MAX_CONNECTION_AGE_S
              value: "300"
          resources:
            requests:
              cpu: "1"
              memory: 256Mi
            limits:
              cpu: "2"
              memory: 512Mi
          # Native gRPC probes (Kubernetes >= 1.27) against grpc.health.v1 on the server port.
          startupProbe:
            grpc:
              port: 50051
            periodSeconds: 2
            failureThreshold: 30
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
