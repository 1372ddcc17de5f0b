# followbot sweep as a Kubernetes Indexed Job: COMPLETIONS pods, each runs its shard
# (JOB_COMPLETION_INDEX of --shard-count), all writing into one shared volume; then a merge
# Job. Set the image (one with the followbot binary and Mesa's llvmpipe/lavapipe, or a GPU
# and its driver), the sweep file (here from a ConfigMap, with its base scene beside it) and
# a ReadWriteMany claim. Keep --shard-count equal to completions.
#
#   kubectl create configmap followbot-sweep --from-file=sweeps/lost_corner_speed.ron \
#       --from-file=scenes/lost_corner.ron
#   kubectl apply -f deploy/k8s/sweep-job.yaml
#   kubectl wait --for=condition=complete job/followbot-sweep --timeout=2h
#   kubectl patch job followbot-sweep-merge -p '{"spec":{"suspend":false}}'
#
# A pod that fails is retried (backoffLimitPerIndex); the retry skips the runs its shard had
# finished. The ConfigMap flattens folders, so the sweep file there names its scene
# "lost_corner.ron" (the sweep's `scene:` is relative to the sweep file): edit the copy.
apiVersion: batch/v1
kind: Job
metadata:
  name: followbot-sweep
  labels:
    app: followbot
    step: sweep
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimitPerIndex: 2
  template:
    metadata:
      labels:
        app: followbot
    spec:
      restartPolicy: Never
      containers:
        - name: sweep
          image: followbot:latest
          command: ["followbot", "sweep", "/sweep/lost_corner_speed.ron",
                    "--out", "/results/lost_corner_speed", "--shard-count", "8",
                    "-j", "2", "--quiet"]
          resources:
            requests: { cpu: "2", memory: 1Gi }
            limits: { memory: 2Gi }
          volumeMounts:
            - { name: sweep, mountPath: /sweep, readOnly: true }
            - { name: results, mountPath: /results }
      volumes:
        - name: sweep
          configMap: { name: followbot-sweep }
        - name: results
          persistentVolumeClaim: { claimName: followbot-results }
---
apiVersion: batch/v1
kind: Job
metadata:
  name: followbot-sweep-merge
  labels:
    app: followbot
    step: merge
spec:
  # Created suspended: Kubernetes has no dependency between Jobs, so it is released by hand
  # (the patch above) once followbot-sweep has completed. Merging early only reports the
  # unfinished runs as missing.
  suspend: true
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: followbot:latest
          command: ["followbot", "sweep", "merge", "/results/lost_corner_speed"]
          volumeMounts:
            - { name: results, mountPath: /results }
      volumes:
        - name: results
          persistentVolumeClaim: { claimName: followbot-results }
