# luxpose on Kubernetes: 3 replicas sharing one PostgreSQL (an external dependency,
# given by URL in the Secret luxpose-db), behind a headless Service so that clients
# balance over the pods themselves (target dns:///luxpose.<namespace>.svc:50051).
#   kubectl create secret generic luxpose-db --from-literal=url=postgresql://...
#   kubectl create secret generic luxpose-tokens --from-file=tokens.json
#   kubectl apply -f deploy/k8s/luxpose.yaml
#
# Shutdown: preStop waits 3 s (endpoints drop the pod), then SIGTERM: health reports
# NOT_SERVING for --drain-ms 5000, then calls in flight get --shutdown-grace-ms 10000.
# terminationGracePeriodSeconds (30) exceeds 3 + 5 + 10 s.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: luxpose
  labels:
    app: luxpose
spec:
  replicas: 3
  selector:
    matchLabels:
      app: luxpose
  template:
    metadata:
      labels:
        app: luxpose
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "9464"
    spec:
      terminationGracePeriodSeconds: 30
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
      containers:
        - name: luxpose
          image: luxpose:latest
          args:
            - --listen
            - 0.0.0.0:50051
            - --metrics-listen
            - 0.0.0.0:9464
            - --db
            - $(LUXPOSE_DB_URL)
            - --tokens
            - /etc/luxpose/tokens.json
            - --drain-ms
            - "5000"
            - --shutdown-grace-ms
            - "10000"
            - --max-connection-age-ms
            - "300000"
          env:
            - name: LUXPOSE_DB_URL
              valueFrom:
                secretKeyRef:
                  name: luxpose-db
                  key: url
          ports:
            - name: grpc
              containerPort: 50051
            - name: metrics
              containerPort: 9464
          readinessProbe:
            grpc:
              port: 50051
            periodSeconds: 2
            failureThreshold: 1
          livenessProbe:
            grpc:
              port: 50051
            initialDelaySeconds: 5
            periodSeconds: 10
            failureThreshold: 3
          lifecycle:
            preStop:
              exec:
                command: ["sleep", "3"]
          resources:
            requests:
              cpu: 500m
              memory: 128Mi
            limits:
              memory: 512Mi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: tokens
              mountPath: /etc/luxpose
              readOnly: true
      volumes:
        - name: tokens
          secret:
            secretName: luxpose-tokens
---
apiVersion: v1
kind: Service
metadata:
  name: luxpose
  labels:
    app: luxpose
spec:
  clusterIP: None
  selector:
    app: luxpose
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
    - name: metrics
      port: 9464
      targetPort: metrics
---
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: luxpose
spec:
  minAvailable: 2
  selector:
    matchLabels:
      app: luxpose
