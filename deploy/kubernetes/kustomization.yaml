# The nearimpact service on Kubernetes: `kubectl kustomize deploy/kubernetes` renders it,
# `kubectl apply -k deploy/kubernetes` applies it. An overlay sets the image and the
# namespace:
#
#   images:
#     - name: nearimpact
#       newName: registry.example/nearimpact
#       newTag: "0.1.0"
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
labels:
  - pairs:
      app.kubernetes.io/part-of: nearimpact
resources:
  - deployment.yaml
  - service.yaml
  - hpa.yaml
  - pdb.yaml
