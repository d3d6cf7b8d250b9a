apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: mspddp-planner
spec:
  minAvailable: 1
  selector:
    matchLabels:
      app.kubernetes.io/component: server
