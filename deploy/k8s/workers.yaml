# soilsweep workers: a Deployment; scale with `kubectl scale deployment/soilsweep-worker --replicas=N`
# or the HorizontalPodAutoscaler in hpa.yaml. Each pod runs one worker whose DEM thread count is its
# CPU limit (downward API), so requests, limits and --threads always agree.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: soilsweep-worker
  labels: {app.kubernetes.io/name: soilsweep, app.kubernetes.io/component: worker}
spec:
  replicas: 3
  selector:
    matchLabels: {app.kubernetes.io/name: soilsweep, app.kubernetes.io/component: worker}
  template:
    metadata:
      labels: {app.kubernetes.io/name: soilsweep, app.kubernetes.io/component: worker}
    spec:
      # SIGTERM (scale-down, eviction, rollout) hands the running job back at once, so another worker
      # restarts it; 30 s is ample for that. A worker started with --drain would need a job's length.
      terminationGracePeriodSeconds: 30
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile: {type: RuntimeDefault}
      containers:
        - name: worker
          image: soilsweep:0.1.0
          command: ["/usr/local/bin/soilsweep"]
          args:
            - worker
            - --connect=tcp://soilsweep-scheduler:5555
            - --threads=$(SOILSWEEP_THREADS)
            - --spool=/var/lib/soilsweep-spool
            - --id=$(POD_NAME)
            - --curve-secret=/etc/soilsweep/keys/worker.key_secret
            - --curve-server-key=/etc/soilsweep/keys/scheduler.key
          env:
            - name: SOILSWEEP_THREADS
              valueFrom: {resourceFieldRef: {containerName: worker, resource: limits.cpu, divisor: "1"}}
            - name: POD_NAME
              valueFrom: {fieldRef: {fieldPath: metadata.name}}
            - {name: OMP_NUM_THREADS, value: "$(SOILSWEEP_THREADS)"}
            # Ready = the scheduler answers this pod (the probe uses the worker's own key).
            - {name: SOILSWEEP_SCHEDULER, value: "tcp://soilsweep-scheduler:5556"}
            - {name: SOILSWEEP_CURVE_SECRET, value: /etc/soilsweep/keys/worker.key_secret}
            - {name: SOILSWEEP_CURVE_SERVER_KEY, value: /etc/soilsweep/keys/scheduler.key}
          # No liveness probe on purpose: a worker whose scheduler is away reconnects with back-off by
          # itself, and a restart would only throw away the job it is running.
          readinessProbe:
            exec: {command: ["/usr/local/bin/soilsweep", "health", "--timeout", "3", "--quiet"]}
            periodSeconds: 30
            timeoutSeconds: 5
          resources:
            # One DEM job uses exactly this many cores (--threads); request = limit (Guaranteed QoS).
            requests: {cpu: "4", memory: 2Gi}
            limits: {cpu: "4", memory: 2Gi}
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
          volumeMounts:
            - {name: spool, mountPath: /var/lib/soilsweep-spool}
            - {name: keys, mountPath: /etc/soilsweep/keys, readOnly: true}
            - {name: tmp, mountPath: /tmp}
      volumes:
        # Finished results wait here until the scheduler acknowledges them (survives container restarts).
        - name: spool
          emptyDir: {}
        - name: keys
          secret: {secretName: soilsweep-worker-keys, defaultMode: 0440}
        - name: tmp
          emptyDir: {}
