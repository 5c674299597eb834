# ikd on Kubernetes: three replicas behind a headless Service, so clients
# resolve every pod's address and balance calls themselves with gRPC's
# round_robin (a ClusterIP Service would pin each long-lived HTTP/2
# connection, and so every call, to one pod):
#   kubectl apply -f docker/k8s/ikd.yaml
#   ik load --server dns:///ikd.default.svc.cluster.local:50051 --lb round_robin
# (docker/k8s/load-job.yaml runs exactly that in the cluster.)
# Each pod runs the edge proxy (docker/edge: HAProxy) as a sidecar: the
# pod's gRPC port 50051 is HAProxy's, and ikd's own gRPC listener is on the
# pod's loopback (127.0.0.1:50052), out of reach of anything but the edge.
# A sidecar rather than a Deployment of proxies in front: the headless
# Service and client-side round_robin stay as they are (no extra hop across
# the network, no second tier to scale), every replica comes with its own
# proxy, and HAProxy sees each client pod's own address for its
# per-client limits (docs/operations.md, "Edge proxy").
# Readiness is the standard gRPC health service asked through the edge
# (Kubernetes' built-in gRPC probe, 1.24+), which ikd flips to NOT_SERVING
# while it drains on SIGTERM; liveness asks ikd directly through `ik health`
# inside its container. The images are docker/Dockerfile's and
# docker/edge/Dockerfile's; push them where the cluster can pull them and
# set `image`.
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
      # ikd drains within --grace-period-seconds (5 s) after SIGTERM, the edge
      # within its preStop (10 s).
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
          # The image's entrypoint with gRPC on the pod's loopback only
          # (the edge container below is the way in); /metrics and the
          # HTTP/JSON gateway and playground on every interface.
          # Descriptors: ikd raises its soft RLIMIT_NOFILE to the hard limit
          # the container runtime gives (containerd and Docker: 1048576) and
          # caps gRPC connections below it (--max-connections, at most 4096;
          # `nofile=` on the startup line shows the limit it got).
          command: ["ikd", "--listen", "127.0.0.1:50052",
                    "--metrics-listen", "0.0.0.0:9464",
                    "--http-listen", "0.0.0.0:8080"]
          # No per-client connection cap: every gRPC connection comes from
          # the edge sidecar, one per client connection; the edge limits
          # each client (docker/edge/haproxy.cfg).
          args: ["--verify-sample", "0.01", "--grace-period-seconds", "5",
                 "--max-connections-per-client", "0"]
          ports:
            - name: metrics
              containerPort: 9464
            - name: http
              containerPort: 8080
          livenessProbe:
            exec:
              command: ["ik", "health", "--server", "127.0.0.1:50052",
                        "--timeout-seconds", "2"]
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
        - name: edge
          image: ikd-edge:latest
          imagePullPolicy: IfNotPresent
          env:
            - name: EDGE_IKD_ADDRESS
              value: "127.0.0.1:50052"
            - name: EDGE_IKD_SERVERS
              value: "1"
          ports:
            - name: grpc
              containerPort: 50051
            - name: edge-metrics
              containerPort: 8404
          # The whole path: the edge answers and ikd behind it is SERVING.
          readinessProbe:
            grpc:
              port: 50051
              service: ik.v1.IkService
            periodSeconds: 5
            failureThreshold: 1
          # HAProxy itself; a down ikd is ikd's own liveness probe's matter.
          livenessProbe:
            tcpSocket:
              port: 8404
            periodSeconds: 10
            failureThreshold: 3
          lifecycle:
            preStop:
              # Kubernetes sends SIGTERM, which stops HAProxy at once; after
              # the same 2 s as ikd, SIGUSR1 instead lets open calls finish
              # while ikd drains (hard-stop-after 8 s in haproxy.cfg).
              exec:
                command: ["bash", "-c", "sleep 2; kill -USR1 1; sleep 8"]
          resources:
            requests:
              cpu: 100m
              memory: 32Mi
            limits:
              memory: 128Mi
          securityContext:
            # The edge image's own UID (docker/edge/Dockerfile).
            runAsUser: 10002
            runAsGroup: 10002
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
