# The coordinator: a Job that exits 0 when every job of the search is done (the Job then
# completes), with its database on a PersistentVolumeClaim (a restarted pod resumes the same
# search) and a Service the workers connect to.
#   (first create the Secrets and the ConfigMap as secrets.example.yaml shows)
#   kubectl apply -f coordinator.yaml -f workers.yaml
#   kubectl logs -f job/swarmgrid-coordinator
#   kubectl exec job/swarmgrid-coordinator -- swarmgrid status --db /var/lib/swarmgrid/search.db
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: swarmgrid-db
  labels: {app.kubernetes.io/name: swarmgrid}
spec:
  # ReadWriteOnce: one node mounts it. SQLite WAL keeps its locks in a shared-memory file,
  # which only works for processes on one host; never use a ReadWriteMany volume shared by pods.
  accessModes: [ReadWriteOnce]
  resources:
    requests:
      storage: 2Gi   # the paper grid (13,230 jobs) takes about 30 MB; time series take more
---
apiVersion: v1
kind: Service
metadata:
  name: swarmgrid-coordinator
  labels: {app.kubernetes.io/name: swarmgrid, app.kubernetes.io/component: coordinator}
spec:
  selector: {app.kubernetes.io/name: swarmgrid, app.kubernetes.io/component: coordinator}
  ports:
    - name: zmq
      port: 5555
      targetPort: zmq
      protocol: TCP
---
apiVersion: batch/v1
kind: Job
metadata:
  name: swarmgrid-coordinator
  labels: {app.kubernetes.io/name: swarmgrid, app.kubernetes.io/component: coordinator}
spec:
  completions: 1
  parallelism: 1
  backoffLimit: 10   # crashes and node losses: each new pod resumes from the database
  # Bad input (2) or jobs failed for good (4) will not get better by retrying.
  podFailurePolicy:
    rules:
      - action: FailJob
        onExitCodes: {containerName: coordinator, operator: In, values: [2, 4]}
  template:
    metadata:
      labels: {app.kubernetes.io/name: swarmgrid, app.kubernetes.io/component: coordinator}
    spec:
      restartPolicy: Never
      terminationGracePeriodSeconds: 60
      securityContext:
        runAsNonRoot: true
        runAsUser: 65532
        runAsGroup: 65532
        fsGroup: 65532
      containers:
        - name: coordinator
          image: registry.example.org/swarmgrid:0.1.0   # built from Containerfile
          args:
            - coordinator
            - --spec
            - /etc/swarmgrid/spec/search.json
            - --db
            - /var/lib/swarmgrid/search.db
            - --bind
            - tcp://0.0.0.0:5555
            - --curve-secret
            - /etc/swarmgrid/keys/coordinator/coordinator.key_secret
            - --allow
            - /etc/swarmgrid/allow
            - --progress
            - lines
          ports:
            - name: zmq
              containerPort: 5555
              protocol: TCP
          resources:
            requests: {cpu: 500m, memory: 256Mi}
            limits: {memory: 1Gi}
          # Fails when the database cannot be opened or read (a lost volume, a corrupt file):
          # a restart on the same volume then resumes or reports the damage.
          livenessProbe:
            exec:
              command: [swarmgrid, status, --db, /var/lib/swarmgrid/search.db]
            initialDelaySeconds: 30
            periodSeconds: 60
            timeoutSeconds: 20
            failureThreshold: 3
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
          volumeMounts:
            - {name: db, mountPath: /var/lib/swarmgrid}
            - {name: spec, mountPath: /etc/swarmgrid/spec, readOnly: true}
            - {name: curve, mountPath: /etc/swarmgrid/keys/coordinator, readOnly: true}
            - {name: allow, mountPath: /etc/swarmgrid/allow, readOnly: true}
            - {name: tmp, mountPath: /tmp}
      volumes:
        - name: db
          persistentVolumeClaim: {claimName: swarmgrid-db}
        - name: spec
          configMap: {name: swarmgrid-spec}
        - name: curve
          secret: {secretName: swarmgrid-coordinator-curve, defaultMode: 0400}
        - name: allow
          secret: {secretName: swarmgrid-allow, defaultMode: 0444}
        - name: tmp
          emptyDir: {}
