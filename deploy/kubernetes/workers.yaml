# Workers: a Deployment, stateless; scale it to the cores you have:
#   kubectl scale deployment/swarmgrid-worker --replicas=20
# When the coordinator Job has completed, scale to 0 (a worker that finds the search finished
# exits 0 and the Deployment would start it again):
#   kubectl scale deployment/swarmgrid-worker --replicas=0
apiVersion: apps/v1
kind: Deployment
metadata:
  name: swarmgrid-worker
  labels: {app.kubernetes.io/name: swarmgrid, app.kubernetes.io/component: worker}
spec:
  replicas: 4
  selector:
    matchLabels: {app.kubernetes.io/name: swarmgrid, app.kubernetes.io/component: worker}
  template:
    metadata:
      labels: {app.kubernetes.io/name: swarmgrid, app.kubernetes.io/component: worker}
    spec:
      # SIGTERM: the worker finishes and reports its running jobs (a paper-scenario job is
      # about a second); afterwards SIGKILL only costs a lease timeout, never a result.
      terminationGracePeriodSeconds: 120
      securityContext:
        runAsNonRoot: true
        runAsUser: 65532
        runAsGroup: 65532
      containers:
        - name: worker
          image: registry.example.org/swarmgrid:0.1.0
          args:
            - worker
            - --connect
            - tcp://swarmgrid-coordinator:5555
            - --threads
            - "2"
            - --patience
            - 30m
            - --curve-secret
            - /etc/swarmgrid/keys/worker/worker.key_secret
            - --coordinator-key
            - /etc/swarmgrid/keys/worker/coordinator.key
            - --name
            - $(POD_NAME)   # Kubernetes expands it: the pod's name in the coordinator's log
          env:
            - name: POD_NAME
              valueFrom: {fieldRef: {fieldPath: metadata.name}}
          # --threads equals the CPU request: one simulation per requested core.
          resources:
            requests: {cpu: "2", memory: 256Mi}
            limits: {cpu: "2", memory: 512Mi}
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
          volumeMounts:
            - {name: curve, mountPath: /etc/swarmgrid/keys/worker, readOnly: true}
      volumes:
        - name: curve
          secret: {secretName: swarmgrid-worker-curve, defaultMode: 0400}
