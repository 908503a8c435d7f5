# The shards of an eom dispersion campaign as a Kubernetes indexed Job:
# completion index K flies shard K of `completions` (eom reads
# JOB_COMPLETION_INDEX; --shards states the count, which Kubernetes does not
# export). Every pod writes /campaign/shard-K on a shared volume; a pod that
# is retried resumes its shard. Merge afterwards with merge-job.yaml.
#
#   kubectl apply -f deploy/kubernetes/disperse-job.yaml
#   kubectl wait --for=condition=complete --timeout=24h job/eom-disperse
#   kubectl apply -f deploy/kubernetes/merge-job.yaml
#
# Edit the image (built from deploy/kubernetes/Dockerfile), the run count,
# the seed, `completions`/`--shards` (keep them equal) and the claim.
apiVersion: batch/v1
kind: Job
metadata:
  name: eom-disperse
spec:
  completionMode: Indexed
  completions: 100
  parallelism: 100
  backoffLimitPerIndex: 3
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: eom
          image: registry.example.org/eom:0.1.0
          command: ["/bin/sh", "-c"]
          args:
            - exec eom disperse --runs 1000000 --seed 1 --shards 100 --threads 2 --quiet
              --out /campaign/shard-$JOB_COMPLETION_INDEX
          resources:
            requests: { cpu: "2", memory: 256Mi }
            limits: { cpu: "2", memory: 512Mi }
          volumeMounts:
            - { name: campaign, mountPath: /campaign }
      volumes:
        - name: campaign
          persistentVolumeClaim: { claimName: eom-campaign }
