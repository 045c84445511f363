# Replicas follow CPU: the work is CPU-bound (closed-form couples, grid searches, integration),
# so CPU use tracks load. At 70 % of the 2 cores requested a replica still has room for a
# burst while a new one starts (it is ready in well under a second once scheduled). Never
# fewer than 2, so that a restart or a node's loss leaves one serving.
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: nearimpact
  labels:
    app.kubernetes.io/name: nearimpact
spec:
  scaleTargetRef:
    apiVersion: apps/v1
    kind: Deployment
    name: nearimpact
  minReplicas: 2
  maxReplicas: 20
  metrics:
    - type: Resource
      resource:
        name: cpu
        target:
          type: Utilization
          averageUtilization: 70
