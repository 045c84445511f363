# The replicas. The service is stateless, so it scales by their number (see hpa.yaml).
#
# Resources, per replica, reasoned from the service's own limits:
#
# * CPU: NEARIMPACT_HEAVY_RUNNING=2 heavy computations (batches, sweeps, simulations, fits) run
#   at once, each on as many threads as the process may use (the fit's grid runs on rayon,
#   which, like the default of --heavy-running, counts the cores of the container's CPU
#   quota). Two cores requested and at most two used: the gate's two places are two cores,
#   and the quota keeps rayon from starting a thread per core of the node.
# * Memory: what the admission gate lets in. The largest request the default limits allow,
#   a fit of 4,000,000 cells with its error surface, peaks at about 240 MB while it computes
#   and its 81 MB answer is written (BENCHMARKS.md: 230 MB peak RSS for one, 470 MB with the
#   gate full of them); the gate holds a place until the answer is written, so 2 of them,
#   480 MB, is the most heavy work can take. Each of the 2 + 4 heavy requests it admits
#   (running and waiting) also holds its parsed body, at most 8 MiB: 48 MiB. With the
#   process itself (about 10 MB) that is 540 MB; the 1 GiB limit leaves the rest for request
#   bodies being read, each at most 8 MiB (usual ones are far smaller: a 10,000-swing batch
#   is 1.3 MB of JSON, a fit under 1 kB). Requests equal limits (Guaranteed QoS), so a node
#   under memory pressure evicts these pods last.
#
# Shutdown: on SIGTERM the binary itself drains (NEARIMPACT_DRAIN_DELAY_S): /readyz turns 503
# and it goes on accepting and serving for 10 s, long enough for the endpoint controller,
# kube-proxy on every node and ingress controllers to stop sending it traffic (they do so
# asynchronously, typically within a few seconds), then closes its listener and gives the
# requests in flight NEARIMPACT_SHUTDOWN_GRACE_S = 30 s, the request timeout, so that none
# admitted before the close is cut off. terminationGracePeriodSeconds (45) covers the
# 10 + 30 s with a margin; only after it would the kubelet send SIGKILL. No preStop hook
# (the usual `sleep` that keeps a pod serving while endpoints are removed) is needed: the
# drain delay is that sleep, in the binary, with the listener open and /readyz at 503.
# Behind a balancer that takes longer to notice (a cloud load balancer checking /readyz every
# N s, unhealthy after K failures), raise NEARIMPACT_DRAIN_DELAY_S to at least N × K plus a
# margin, and terminationGracePeriodSeconds with it.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: nearimpact
  labels:
    app.kubernetes.io/name: nearimpact
spec:
  replicas: 2
  revisionHistoryLimit: 5
  selector:
    matchLabels:
      app.kubernetes.io/name: nearimpact
  strategy:
    type: RollingUpdate
    rollingUpdate:
      # A new replica is ready before an old one is stopped: capacity never drops.
      maxSurge: 1
      maxUnavailable: 0
  template:
    metadata:
      labels:
        app.kubernetes.io/name: nearimpact
      annotations:
        # For a Prometheus that discovers pods by annotation (the usual kubernetes-pods job).
        prometheus.io/scrape: "true"
        prometheus.io/port: "8080"
        prometheus.io/path: /metrics
    spec:
      terminationGracePeriodSeconds: 45
      # The service talks to no Kubernetes API.
      automountServiceAccountToken: false
      securityContext:
        runAsNonRoot: true
        # The image's own unprivileged user (Dockerfile).
        runAsUser: 10001
        runAsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      # Replicas on different nodes where the cluster allows, so that one node's loss leaves
      # others serving.
      topologySpreadConstraints:
        - maxSkew: 1
          topologyKey: kubernetes.io/hostname
          whenUnsatisfiable: ScheduleAnyway
          labelSelector:
            matchLabels:
              app.kubernetes.io/name: nearimpact
      containers:
        - name: nearimpact
          image: nearimpact
          imagePullPolicy: IfNotPresent
          env:
            - name: NEARIMPACT_BIND
              value: "0.0.0.0:8080"
            - name: NEARIMPACT_LOG_FORMAT
              value: json
            - name: NEARIMPACT_HEAVY_RUNNING
              value: "2"
            - name: NEARIMPACT_HEAVY_QUEUE
              value: "4"
            - name: NEARIMPACT_REQUEST_TIMEOUT_S
              value: "30"
            - name: NEARIMPACT_DRAIN_DELAY_S
              value: "10"
            - name: NEARIMPACT_SHUTDOWN_GRACE_S
              value: "30"
          ports:
            - name: http
              containerPort: 8080
              protocol: TCP
          resources:
            requests:
              cpu: "2"
              memory: 1Gi
            limits:
              cpu: "2"
              memory: 1Gi
          # The binary is listening within milliseconds of its start; 30 s covers a slow node.
          startupProbe:
            httpGet:
              path: /healthz
              port: http
            periodSeconds: 1
            failureThreshold: 30
          # 503 from the first SIGTERM on. A full admission gate does not make a replica
          # unready: its light requests are still answered, heavy ones get 503 Retry-After.
          readinessProbe:
            httpGet:
              path: /readyz
              port: http
            periodSeconds: 2
            timeoutSeconds: 2
            failureThreshold: 2
          # /healthz never waits at the admission gate, so a replica busy with heavy work
          # still answers it at once.
          livenessProbe:
            httpGet:
              path: /healthz
              port: http
            periodSeconds: 10
            timeoutSeconds: 2
            failureThreshold: 3
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            privileged: false
            capabilities:
              drop:
                - ALL
