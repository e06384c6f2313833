# A sharded path-traced render as a Kubernetes Indexed Job, and the Job that merges its parts
# (docs/distributed.md, "Kubernetes"). Each pod renders row band JOB_COMPLETION_INDEX of 16
# into /parts (a ReadWriteMany volume every pod mounts); illum-merge then writes the image one
# machine would have rendered, bit for bit. Start the merge once the shards are done:
#   kubectl apply -f render-indexed-job.yaml            # both Jobs; the merge waits (below)
#   kubectl wait --for=condition=complete job/illum-shards --timeout=24h
# tests/k8s_manifests.rs checks that this file parses and illum accepts its command lines.
apiVersion: batch/v1
kind: Job
metadata:
  name: illum-shards
spec:
  completionMode: Indexed
  completions: 16
  parallelism: 16
  backoffLimitPerIndex: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: registry.example/illum:latest
          command: ["sh", "-c"]
          args:
            - >-
              illum render /scenes/cbox-area.toml --mode global --width 3840 --height 2160
              --spp 4096 --tile "$JOB_COMPLETION_INDEX/16" -q
              -o "/parts/part-$JOB_COMPLETION_INDEX.exr"
          resources:
            requests: { cpu: "16", memory: 4Gi }
          volumeMounts:
            - { name: parts, mountPath: /parts }
            - { name: scenes, mountPath: /scenes, readOnly: true }
      volumes:
        - name: parts
          persistentVolumeClaim: { claimName: illum-parts }
        - name: scenes
          configMap: { name: illum-scenes }
---
# Merges once all 16 parts exist: an init container waits for them (the Job itself may be
# applied at the same time as illum-shards), then illum merge checks they belong together.
apiVersion: batch/v1
kind: Job
metadata:
  name: illum-merge
spec:
  backoffLimit: 2
  template:
    spec:
      restartPolicy: Never
      initContainers:
        - name: wait-for-parts
          image: registry.example/illum:latest
          command: ["sh", "-c"]
          args:
            - >-
              until [ "$(ls /parts/part-*.exr 2>/dev/null | wc -l)" -ge 16 ]; do sleep 10; done
          volumeMounts:
            - { name: parts, mountPath: /parts }
      containers:
        - name: merge
          image: registry.example/illum:latest
          command: ["sh", "-c"]
          args:
            - illum merge /parts/part-*.exr -o /parts/cbox-4k.exr
          volumeMounts:
            - { name: parts, mountPath: /parts }
      volumes:
        - name: parts
          persistentVolumeClaim: { claimName: illum-parts }
