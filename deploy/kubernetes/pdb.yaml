# Voluntary disruptions (node drains, upgrades) take replicas one at a time; each drains as on
# any SIGTERM.
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: nearimpact
  labels:
    app.kubernetes.io/name: nearimpact
spec:
  maxUnavailable: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: nearimpact
