# Merges the shards of deploy/kubernetes/disperse-job.yaml into
# /campaign/merged (table, statistics.json, figures). Apply it once the
# indexed Job is complete (kubectl wait, see disperse-job.yaml): Kubernetes
# Jobs have no dependency between them. eom merge refuses shards of another
# campaign and names any run missing or repeated.
apiVersion: batch/v1
kind: Job
metadata:
  name: eom-merge
spec:
  backoffLimit: 1
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: eom
          image: registry.example.org/eom:0.1.0
          command: ["/bin/sh", "-c"]
          args: ["exec eom merge /campaign/shard-* --out /campaign/merged"]
          resources:
            requests: { cpu: "1", memory: 1Gi }
          volumeMounts:
            - { name: campaign, mountPath: /campaign }
      volumes:
        - name: campaign
          persistentVolumeClaim: { claimName: eom-campaign }
