# For clusters running the Prometheus Operator (its ServiceMonitor CRD): scrapes every pod of the
# Service's metrics port. Not in kustomization.yaml (the CRD may not exist); apply it with
#   kubectl apply -n mspddp -f deploy/k8s/servicemonitor.yaml
# Without the operator, Prometheus' pod discovery uses the prometheus.io/* annotations of the pods.
apiVersion: monitoring.coreos.com/v1
kind: ServiceMonitor
metadata:
  name: mspddp-planner
  labels:
    app.kubernetes.io/name: mspddp-planner
spec:
  namespaceSelector:
    matchNames: ["mspddp"]
  selector:
    matchLabels:
      app.kubernetes.io/name: mspddp-planner
  endpoints:
    - port: metrics
      path: /metrics
      interval: 15s
