# Labelling at cluster scale on Kubernetes: an Indexed Job, one `clamber data` shard per completion index.
#
#   kubectl apply -f deploy/k8s/label-job.yaml
#   kubectl wait --for=condition=complete job/clamber-label --timeout=24h
#   # then, with the volume mounted (e.g. by a pod or a copy): clamber merge shard-*.jsonl --out labels.jsonl
#
# `completions` is the number of shards N; `parallelism` how many run at once. Each pod labels shard
# JOB_COMPLETION_INDEX/N. A pod that is evicted or fails is retried (backoffLimitPerIndex) and resumes from
# its partial file, which lives on the shared volume. Edit COUNT, SEED, BUDGET, the image and the volume.
apiVersion: batch/v1
kind: Job
metadata:
  name: clamber-label
spec:
  completionMode: Indexed
  completions: 64
  parallelism: 16
  backoffLimitPerIndex: 3
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: label
          image: clamber:0.1.0
          env:
            - name: SHARDS
              value: "64"          # must equal .spec.completions
            - name: COUNT
              value: "600000"
            - name: SEED
              value: "3"
            - name: BUDGET
              value: "50000"
            - name: RAYON_NUM_THREADS
              value: "2"
          command: ["/bin/sh", "-c"]
          args:
            - |
              set -eu
              out=/labels/shard-$JOB_COMPLETION_INDEX.jsonl
              [ -f "$out" ] && exit 0
              resume=""
              [ -f "$out.partial" ] && resume=--resume
              exec clamber data --count "$COUNT" --seed "$SEED" --budget "$BUDGET" \
                --shard "$JOB_COMPLETION_INDEX/$SHARDS" --out "$out" $resume
          resources:
            requests: { cpu: "2", memory: 1Gi }
            limits: { memory: 2Gi }
          volumeMounts:
            - { name: labels, mountPath: /labels }
      volumes:
        - name: labels
          persistentVolumeClaim:
            claimName: clamber-labels   # a ReadWriteMany claim shared by all pods
