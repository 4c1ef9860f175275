# soilsweep scheduler: a StatefulSet of one (the SQLite database is a single writer) with a persistent
# volume for the database, and a Service for the worker (5555) and client (5556) sockets.
# Keys: Secrets soilsweep-scheduler-keys and soilsweep-allow (deploy/k8s/make-secrets.sh).
apiVersion: v1
kind: Service
metadata:
  name: soilsweep-scheduler
  labels: {app.kubernetes.io/name: soilsweep, app.kubernetes.io/component: scheduler}
spec:
  selector: {app.kubernetes.io/name: soilsweep, app.kubernetes.io/component: scheduler}
  ports:
    - {name: workers, port: 5555, targetPort: workers}
    - {name: clients, port: 5556, targetPort: clients}
---
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: soilsweep-scheduler
  labels: {app.kubernetes.io/name: soilsweep, app.kubernetes.io/component: scheduler}
spec:
  serviceName: soilsweep-scheduler
  replicas: 1  # never more: one scheduler owns the database
  selector:
    matchLabels: {app.kubernetes.io/name: soilsweep, app.kubernetes.io/component: scheduler}
  template:
    metadata:
      labels: {app.kubernetes.io/name: soilsweep, app.kubernetes.io/component: scheduler}
    spec:
      # SIGTERM: stop leasing, wait up to --stop-wait (10 s) for in-flight results, close the database.
      terminationGracePeriodSeconds: 60
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile: {type: RuntimeDefault}
      containers:
        - name: scheduler
          image: soilsweep:0.1.0
          command: ["/usr/local/bin/soilsweep"]
          args:
            - scheduler
            - --db=/var/lib/soilsweep/soils.db
            - --bind=tcp://*:5555
            - --client-bind=tcp://*:5556
            - --curve-secret=/etc/soilsweep/keys/scheduler.key_secret
            - --curve-allow=/etc/soilsweep/allow
          ports:
            - {name: workers, containerPort: 5555}
            - {name: clients, containerPort: 5556}
          env:
            # for `kubectl exec ... soilsweep status --watch` and the probes below
            - {name: SOILSWEEP_SCHEDULER, value: "tcp://127.0.0.1:5556"}
            - {name: SOILSWEEP_CURVE_SECRET, value: /etc/soilsweep/keys/client.key_secret}
            - {name: SOILSWEEP_CURVE_SERVER_KEY, value: /etc/soilsweep/keys/scheduler.key}
          # Both probes are a real round trip through the scheduler's event loop and database.
          readinessProbe:
            exec: {command: ["/usr/local/bin/soilsweep", "health", "--timeout", "3", "--quiet"]}
            periodSeconds: 10
            timeoutSeconds: 5
          livenessProbe:
            exec: {command: ["/usr/local/bin/soilsweep", "health", "--timeout", "10", "--quiet"]}
            initialDelaySeconds: 30
            periodSeconds: 30
            timeoutSeconds: 15
            failureThreshold: 4
          resources:
            requests: {cpu: 500m, memory: 256Mi}
            limits: {cpu: "2", memory: 2Gi}
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
          volumeMounts:
            - {name: data, mountPath: /var/lib/soilsweep}
            - {name: keys, mountPath: /etc/soilsweep/keys, readOnly: true}
            - {name: allow, mountPath: /etc/soilsweep/allow, readOnly: true}
            - {name: tmp, mountPath: /tmp}
      volumes:
        - name: keys
          secret: {secretName: soilsweep-scheduler-keys, defaultMode: 0440}
        # Public keys admitted; re-read per connection, so `kubectl apply` of a new allow-list takes
        # effect without a restart (after the kubelet syncs the volume, about a minute).
        - name: allow
          secret: {secretName: soilsweep-allow, defaultMode: 0444}
        - name: tmp
          emptyDir: {}
  volumeClaimTemplates:
    - metadata: {name: data}
      spec:
        accessModes: [ReadWriteOnce]  # SQLite in WAL mode needs a local (not NFS) filesystem
        resources: {requests: {storage: 10Gi}}
