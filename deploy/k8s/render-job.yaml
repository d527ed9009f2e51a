# dusk render split by sample indices as a Kubernetes Indexed Job: pod k (k = 0 … N−1, in
# $JOB_COMPLETION_INDEX) renders `--part k/N` into the shared volume; merge-job.yaml then joins
# the parts into the final EXR and PNG, bit-identical to a single-process render. Not tested
# here (tests/slurm.sh tests the same --part contract under Slurm). See README.md beside it.
#
#   kubectl apply -f parts-pvc.yaml -f render-job.yaml
#   kubectl wait --for=condition=complete --timeout=24h job/dusk-render
#   kubectl apply -f merge-job.yaml
apiVersion: batch/v1
kind: Job
metadata:
  name: dusk-render
spec:
  completionMode: Indexed
  completions: 8          # N: the number of parts; keep PARTS below equal to it
  parallelism: 8
  backoffLimit: 8
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: dusk
          image: registry.example.org/dusk:0.1.0   # an image with /usr/local/bin/dusk and /dusk/scenes
          env:
            - name: PARTS
              value: "8"
          command: ["sh", "-c"]
          args:
            - >-
              exec dusk render /dusk/scenes/deep-twilight.toml --spp 4096
              --part "$JOB_COMPLETION_INDEX/$PARTS"
              --out "/parts/part-$JOB_COMPLETION_INDEX-of-$PARTS"
          resources:
            requests:
              cpu: "4"
              memory: 2Gi
          volumeMounts:
            - name: parts
              mountPath: /parts
      volumes:
        - name: parts
          persistentVolumeClaim:
            claimName: dusk-parts
