# An animation as a Kubernetes Indexed Job: pod JOB_COMPLETION_INDEX renders that frame of
# scenes/turntable.toml (36 frames, one turn) into /frames with the path tracer (docs/distributed.md,
# "Kubernetes"). Frames are independent: no merge; a failed frame is retried on its own.
# tests/k8s_manifests.rs checks that this file parses and illum accepts its command line.
apiVersion: batch/v1
kind: Job
metadata:
  name: illum-frames
spec:
  completionMode: Indexed
  completions: 36
  parallelism: 12
  backoffLimitPerIndex: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: frame
          image: registry.example/illum:latest
          command: ["sh", "-c"]
          args:
            - >-
              illum render /scenes/turntable.toml --mode global --spp 256 -q
              --frames "$JOB_COMPLETION_INDEX..$((JOB_COMPLETION_INDEX + 1))"
              -o /frames/turntable-####.png
          resources:
            requests: { cpu: "4", memory: 2Gi }
          volumeMounts:
            - { name: frames, mountPath: /frames }
            - { name: scenes, mountPath: /scenes, readOnly: true }
      volumes:
        - name: frames
          persistentVolumeClaim: { claimName: illum-frames }
        - name: scenes
          configMap: { name: illum-scenes }
