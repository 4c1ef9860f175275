# Example: scale the workers on CPU use between 1 and 32 pods. A busy worker runs its DEM job at
# --threads cores (= its limit), so utilisation near 100 % means every worker is busy and more would
# help; when the queue drains, idle workers fall to ~0 % and are scaled down (each hands back nothing,
# it holds no job). Needs metrics-server.
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: soilsweep-worker
  labels: {app.kubernetes.io/name: soilsweep, app.kubernetes.io/component: worker}
spec:
  scaleTargetRef: {apiVersion: apps/v1, kind: Deployment, name: soilsweep-worker}
  minReplicas: 1
  maxReplicas: 32
  metrics:
    - type: Resource
      resource: {name: cpu, target: {type: Utilization, averageUtilization: 80}}
  behavior:
    # Scale down slowly: a pod removed while running a job hands it back, and its work so far is lost.
    scaleDown:
      stabilizationWindowSeconds: 600
      policies: [{type: Pods, value: 1, periodSeconds: 120}]
