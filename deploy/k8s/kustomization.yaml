apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
namespace: mspddp
labels:
  - pairs:
      app.kubernetes.io/name: mspddp-planner
      app.kubernetes.io/part-of: mspddp-planner
    includeSelectors: true
resources:
  - namespace.yaml
  - deployment.yaml
  - service.yaml
  - hpa.yaml
  - pdb.yaml
images:
  - name: mspddp-planner
    newTag: "0.1.0"
