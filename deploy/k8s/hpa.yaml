apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: mspddp-planner
spec:
  scaleTargetRef:
    apiVersion: apps/v1
    kind: Deployment
    name: mspddp-planner
  minReplicas: 2
  maxReplicas: 8
  metrics:
    - type: Resource
      resource:
        name: cpu
        target:
          type: Utilization
          averageUtilization: 70
  behavior:
    scaleDown:
      # Solves are short but bursty; avoid flapping and draining pods mid-burst.
      stabilizationWindowSeconds: 300
