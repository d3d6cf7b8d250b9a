# Headless: DNS returns every ready pod IP, so a client channel dns:///mspddp-planner.mspddp.svc:50051
# with round_robin balances per call. A ClusterIP would balance per TCP connection, and HTTP/2 keeps one.
# The metrics port is here for servicemonitor.yaml (Prometheus scrapes each pod's endpoint); the
# plaintext health port is not: it is for the kubelet's probes on the pod IP only.
apiVersion: v1
kind: Service
metadata:
  name: mspddp-planner
spec:
  clusterIP: None
  selector:
    app.kubernetes.io/component: server
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      protocol: TCP
      appProtocol: grpc
    - name: metrics
      port: 9090
      targetPort: metrics
      protocol: TCP
      appProtocol: http
