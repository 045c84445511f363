# One address for every ready replica. The service is stateless: any replica answers any
# request, so no session affinity.
apiVersion: v1
kind: Service
metadata:
  name: nearimpact
  labels:
    app.kubernetes.io/name: nearimpact
spec:
  type: ClusterIP
  selector:
    app.kubernetes.io/name: nearimpact
  ports:
    - name: http
      port: 80
      targetPort: http
      protocol: TCP
