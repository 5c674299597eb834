# ikd on Kubernetes: three replicas behind a headless Service, so clients
# resolve every pod's address and balance calls themselves with gRPC's
# round_robin (a ClusterIP Service would pin each long-lived HTTP/2
# connection, and so every call, to one pod):
#   kubectl apply -f docker/k8s/ikd.yaml
#   ik load --server dns:///ikd.default.svc.cluster.local:50051 --lb round_robin
# (docker/k8s/load-job.yaml runs exactly that in the cluster.) Readiness is
# the standard gRPC health service (Kubernetes' built-in gRPC probe, 1.24+),
# which ikd flips to NOT_SERVING while it drains on SIGTERM; liveness asks
# the same service through `ik health` inside the container. The image is
# docker/Dockerfile's; push it where the cluster can pull it and set `image`.
apiVersion: v1
kind: Service
metadata:
  name: ikd
  labels:
    app.kubernetes.io/name: ikd
spec:
  clusterIP: None  # headless: DNS answers with every ready pod's IP
  selector:
    app.kubernetes.io/name: ikd
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      appProtocol: grpc
    - name: metrics
      port: 9464
      targetPort: metrics
    - name: http
      port: 8080
      targetPort: http
      appProtocol: http
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: ikd
  labels:
    app.kubernetes.io/name: ikd
spec:
  replicas: 3
  selector:
    matchLabels:
      app.kubernetes.io/name: ikd
  strategy:
    type: RollingUpdate
    rollingUpdate:
      maxUnavailable: 0
      maxSurge: 1
  template:
    metadata:
      labels:
        app.kubernetes.io/name: ikd
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "9464"
        prometheus.io/path: /metrics
    spec:
      # ikd drains within --grace-period (5 s) after SIGTERM.
      terminationGracePeriodSeconds: 15
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: ikd
          image: ikd:latest
          imagePullPolicy: IfNotPresent
          # The image's entrypoint listens on 0.0.0.0:50051, :9464 and :8080
          # (the HTTP/JSON gateway and playground).
          # Descriptors: ikd raises its soft RLIMIT_NOFILE to the hard limit
          # the container runtime gives (containerd and Docker: 1048576) and
          # caps gRPC connections below it (--max-connections, at most 4096;
          # `nofile=` on the startup line shows the limit it got).
          args: ["--verify-sample", "0.01", "--grace-period", "5"]
          ports:
            - name: grpc
              containerPort: 50051
            - name: metrics
              containerPort: 9464
            - name: http
              containerPort: 8080
          readinessProbe:
            grpc:
              port: 50051
              service: ik.v1.IkService
            periodSeconds: 5
            failureThreshold: 1
          livenessProbe:
            exec:
              command: ["ik", "health", "--server", "127.0.0.1:50051",
                        "--timeout", "2"]
            initialDelaySeconds: 5
            periodSeconds: 10
            timeoutSeconds: 3
            failureThreshold: 3
          lifecycle:
            preStop:
              # Let endpoint removal reach the clients' resolvers before
              # SIGTERM starts the drain.
              exec:
                command: ["sleep", "2"]
          resources:
            requests:
              cpu: 250m
              memory: 64Mi
            limits:
              memory: 512Mi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
---
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: ikd
spec:
  minAvailable: 2
  selector:
    matchLabels:
      app.kubernetes.io/name: ikd
