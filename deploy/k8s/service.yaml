# Headless: DNS returns every ready pod IP, so a client channel dns:///mspddp-planner.mspddp.svc:50051
# with round_robin balances per call. A ClusterIP would balance per TCP connection, and HTTP/2 keeps one.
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
