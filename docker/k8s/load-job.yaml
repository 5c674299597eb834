# A bounded load run from inside the cluster, spread over every ikd pod:
# dns:/// makes gRPC resolve the headless Service to all pod addresses, and
# --lb round_robin sends each call to the next ready one.
#   kubectl apply -f docker/k8s/load-job.yaml && kubectl logs -f job/ikd-load
apiVersion: batch/v1
kind: Job
metadata:
  name: ikd-load
spec:
  backoffLimit: 0
  ttlSecondsAfterFinished: 3600
  template:
    spec:
      restartPolicy: Never
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
      containers:
        - name: load
          image: ikd:latest
          command: ["ik"]
          args: ["load", "--server", "dns:///ikd.default.svc.cluster.local:50051",
                 "--lb", "round_robin", "--rpc", "batch", "--batch-size",
                 "1000", "--concurrency", "4", "--duration", "60s"]
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
