# The volume the parts and the final image live on: every render pod writes to it, so it must
# be ReadWriteMany (NFS, CephFS, a cloud file store).
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: dusk-parts
spec:
  accessModes: ["ReadWriteMany"]
  resources:
    requests:
      storage: 10Gi
