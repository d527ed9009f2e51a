# Joins the parts written by render-job.yaml into /parts/final.exr and /parts/final.png. Apply it
# once `kubectl wait --for=condition=complete job/dusk-render` returns (a Job has no
# dependencies of its own). `dusk merge` exits 2, naming the file, for parts of another scene,
# seed, size or version, for overlapping parts, and for missing ones (add --allow-partial to
# merge what is there).
apiVersion: batch/v1
kind: Job
metadata:
  name: dusk-merge
spec:
  backoffLimit: 0
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: dusk
          image: registry.example.org/dusk:0.1.0
          command: ["sh", "-c"]
          args:
            - exec dusk merge /parts/part-*-of-*.exr --out /parts/final
          volumeMounts:
            - name: parts
              mountPath: /parts
      volumes:
        - name: parts
          persistentVolumeClaim:
            claimName: dusk-parts
