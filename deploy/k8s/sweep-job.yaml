# The labels of a wall- or robot-conditioned classifier on Kubernetes: an Indexed Job, one item of a
# `clamber data --walls N` (or `--robots N`) sweep per completion index.
#
#   kubectl apply -f deploy/k8s/sweep-job.yaml
#   kubectl wait --for=condition=complete job/clamber-sweep --timeout=24h
#   # then, with the volume mounted: clamber train --labels /labels/walls --model nn-wall \
#   #   --incline-range 30,90 --friction-range 0.3,1.0 --folds 3 --out nn-wall.json
#
# `completions` is the sweep's size N; each pod labels item JOB_COMPLETION_INDEX (`--index`). Items are
# deterministic; a pod that is evicted or fails is retried (backoffLimitPerIndex) and resumes from its
# partial file on the shared volume, and an item whose file is complete is skipped. Edit KIND (walls or
# robots), COUNT, SEED, the image and the volume.
apiVersion: batch/v1
kind: Job
metadata:
  name: clamber-sweep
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
            - name: KIND
              value: "walls"       # or "robots"
            - name: N
              value: "64"          # must equal .spec.completions
            - name: COUNT
              value: "8000"
            - name: SEED
              value: "100"
            - name: RAYON_NUM_THREADS
              value: "2"
          command: ["/bin/sh", "-c"]
          args:
            - |
              set -eu
              exec clamber data --"$KIND" "$N" --index "$JOB_COMPLETION_INDEX" --count "$COUNT" \
                --seed "$SEED" --block-size 1000 --out "/labels/$KIND" --resume
          resources:
            requests: { cpu: "2", memory: 1Gi }
            limits: { memory: 2Gi }
          volumeMounts:
            - { name: labels, mountPath: /labels }
      volumes:
        - name: labels
          persistentVolumeClaim:
            claimName: clamber-labels   # a ReadWriteMany claim shared by all pods
